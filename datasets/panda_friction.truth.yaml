format: ident-truth/1
robot: "models/panda/robot.yaml"
command: "ident simulate --robot models/panda/robot.yaml --excitation friction --duration 60 --log-every 10 --seed 14 --log-torque --out datasets/panda_friction.csv"
seed: 14
friction:               # the keys of friction.yaml (docs/formats.md), plus stribeck_velocity
  format: ident-friction/1
  model: odd
  joints:
    - name: panda_joint1
      coulomb: 3.0520883336551217
      static: 3.896458674823989
      viscous: [0.03769613771326423, 0.04050015681785866, 1.299956187065114]
      stribeck_velocity: 0
    - name: panda_joint2
      coulomb: 3.322489478549196
      static: 5.123289676223347
      viscous: [0.04522714183433733, 0.04798635943612091, 1.2890530796641688]
      stribeck_velocity: 0
    - name: panda_joint3
      coulomb: 3.1418431864941034
      static: 4.594420171767932
      viscous: [0.05977460332406965, 0.036031500348324995, 1.1756336830498664]
      stribeck_velocity: 0
    - name: panda_joint4
      coulomb: 2.8101730884406706
      static: 4.120025691681153
      viscous: [0.08969853404891405, 0.06959196538089875, 1.1061419609371665]
      stribeck_velocity: 0
    - name: panda_joint5
      coulomb: 0.39360065721673754
      static: 0.617074889186189
      viscous: [0.013754934847210538, 0.006251658413533493, 0.1522325119806958]
      stribeck_velocity: 0
    - name: panda_joint6
      coulomb: 0.4760716510895405
      static: 0.6550641542670156
      viscous: [0.014104646542929929, 0.001973026325194888, 0.20469077917044184]
      stribeck_velocity: 0
    - name: panda_joint7
      coulomb: 0.34769070514029415
      static: 0.5023072033478291
      viscous: [0.012071243475663209, 0.006840765977857123, 0.1363674411694304]
      stribeck_velocity: 0
payload: null
contacts: []
rest_intervals:         # commanded velocity exactly zero
  - [0, 1]
  - [2.200056789935141, 2.700056789935141]
  - [5.850056789935141, 6.278866293249626]
  - [9.428866293249627, 9.779074306617845]
  - [12.929074306617846, 13.310973762846626]
  - [16.460973762846624, 16.892822002078347]
  - [20.042822002078346, 20.522689130420293]
  - [23.672689130420295, 24.080361355929007]
  - [25.730361355929006, 26.086777754296573]
  - [27.736777754296572, 28.325271771040065]
  - [29.11812891389721, 29.44882924740789]
  - [30.241686390265034, 30.59443030272453]
  - [31.209430302724527, 31.734000250719188]
  - [32.349000250719186, 32.738063924360524]
  - [33.363063924360524, 33.81459027659943]
  - [34.43959027659943, 34.959042692474085]
  - [54.959042692474085, 55.459042692474085]
  - [57.908624475388415, 59.09699332186504]
  - [62.35775920299035, 63.03854693970994]
  - [63.03854693970994, 63.53854693970994]
simulation:
  excitation: friction
  rate: 1000
  log_every: 10
  substeps: 4
  samples: 6354
  dropped_samples: 0
  breakaway_events: 235
  stick_events: 235
  controller: {bandwidth_hz: 10, damping: 0.9, model_error: 0.05, friction_feedforward: false}
  sensors: {encoder_counts_per_rev: 1048576, velocity_filter_hz: 200, current_noise: 0.002, current_resolution: 0.001, timing_jitter: 0, drop_probability: 0, log_current: false}
