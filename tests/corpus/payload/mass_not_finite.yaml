format: ident-payload/1
frame: tip
mass: .inf
com: [0.01, -0.02, 0.08]
fit: {method: static, samples: 12, rms: 0.5}
