format: ident-payload/1
frame: tip
mass: 2.5
com: [0.01, null, 0.08]
not_identifiable: {com.w: "no motion"}
fit: {method: static, samples: 12, rms: 0.5}
