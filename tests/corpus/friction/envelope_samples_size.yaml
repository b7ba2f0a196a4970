format: ident-friction/1
robot: robot.yaml
model: odd
velocity_deadband: [0.001, 0.001]
observer_gain: [25, 25]
joints:
  - name: joint1
    coulomb: 2.2
    static: 3.0
    viscous: [0.03, 0.1, 0.98]
    fit: {method: ls, samples: 11360, rms: 0.16, condition: 28.3, identifiable: true}
    envelope:
      quantile: 0.999
      rest: 0.5
      rest_samples: 2000
      speed: [0.05, 0.4, 1.2]
      moving: [1.5, 2.0, 2.5]
      moving_samples: [5000, 5100]
  - name: joint2
    coulomb: 0.54
    static: 0.79
    viscous: [0.02, 0.002, 0.31]
    fit: {method: ls, samples: 11360, rms: 0.04, condition: 27.9, identifiable: true}
