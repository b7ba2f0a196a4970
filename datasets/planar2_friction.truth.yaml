format: ident-truth/1
robot: "models/planar2/robot.yaml"
command: "ident simulate --robot models/planar2/robot.yaml --excitation friction --duration 20 --log-every 5 --seed 15 --out datasets/planar2_friction.csv"
seed: 15
friction:               # the keys of friction.yaml (docs/formats.md), plus stribeck_velocity
  format: ident-friction/1
  model: odd
  joints:
    - name: joint1
      coulomb: 2.204442969130379
      static: 2.8315774505886475
      viscous: [0.04791507491973328, 0.04500733769131847, 1.061610546845634]
      stribeck_velocity: 0
    - name: joint2
      coulomb: 0.5402366214708245
      static: 0.8016479308764929
      viscous: [0.01004545912573173, 0.016563218087503644, 0.300061022352294]
      stribeck_velocity: 0
payload: null
contacts: []
rest_intervals:         # commanded velocity exactly zero
  - [0, 1]
  - [2.1688496498672354, 2.6688496498672354]
  - [5.818849649867236, 6.390525882598591]
  - [9.54052588259859, 9.968194525268503]
  - [13.118194525268503, 13.6238579703231]
  - [16.7738579703231, 17.182716531963553]
  - [20.332716531963555, 20.748870704308455]
  - [23.898870704308457, 24.296851561248754]
  - [25.946851561248753, 26.518995561295647]
  - [28.168995561295645, 28.70459867768872]
  - [29.497455820545863, 29.977986535263963]
  - [30.770843678121107, 31.342937860888252]
  - [31.95793786088825, 32.470563241111506]
  - [33.08556324111151, 33.550982639871634]
  - [34.175982639871634, 34.71748932510116]
  - [35.34248932510116, 35.79838523018409]
  - [55.79838523018409, 56.29838523018409]
  - [56.29838523018409, 56.79838523018409]
simulation:
  excitation: friction
  rate: 1000
  log_every: 5
  substeps: 4
  samples: 11360
  dropped_samples: 0
  breakaway_events: 70
  stick_events: 70
  controller: {bandwidth_hz: 10, damping: 0.9, model_error: 0.05, friction_feedforward: false}
  sensors: {encoder_counts_per_rev: 1048576, velocity_filter_hz: 200, current_noise: 0.002, current_resolution: 0.001, timing_jitter: 0, drop_probability: 0, log_current: true}
