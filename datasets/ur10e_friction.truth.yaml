format: ident-truth/1
robot: "models/ur10e/robot.yaml"
command: "ident simulate --robot models/ur10e/robot.yaml --excitation friction --duration 60 --log-every 10 --seed 11 --out datasets/ur10e_friction.csv"
seed: 11
friction:               # the keys of friction.yaml (docs/formats.md), plus stribeck_velocity
  format: ident-friction/1
  model: odd
  joints:
    - name: shoulder_pan_joint
      coulomb: 9.07027990739206
      static: 13.79316603526419
      viscous: [0.23179865260665986, 0.23054726854372934, 3.6393653837607958]
      stribeck_velocity: 0
    - name: shoulder_lift_joint
      coulomb: 9.65572541448737
      static: 15.091326370716311
      viscous: [0.30898262841315244, 0.17492829643680846, 6.054623635458639]
      stribeck_velocity: 0
    - name: elbow_joint
      coulomb: 4.361209237647685
      static: 5.602024833651307
      viscous: [0.16618740034507695, 0.05915226788400807, 1.922543556920141]
      stribeck_velocity: 0
    - name: wrist_1_joint
      coulomb: 1.605907335389897
      static: 2.217971253883995
      viscous: [0.021745151332819644, 0.04571086658303617, 1.0249885341966556]
      stribeck_velocity: 0
    - name: wrist_2_joint
      coulomb: 1.593304359312619
      static: 2.512822866163242
      viscous: [0.054462659748845926, 0.04651741150794028, 0.7306796080719562]
      stribeck_velocity: 0
    - name: wrist_3_joint
      coulomb: 1.7503159276882658
      static: 2.452663435053617
      viscous: [0.02197820086005038, 0.004744538325016447, 0.8626542927288177]
      stribeck_velocity: 0
payload: null
contacts: []
rest_intervals:         # commanded velocity exactly zero
  - [0, 1]
  - [2.45781397753799, 2.95781397753799]
  - [6.10781397753799, 6.480065334592085]
  - [9.630065334592086, 10.078130561393268]
  - [13.228130561393268, 13.82798848869919]
  - [16.97798848869919, 17.292158306379132]
  - [20.442158306379135, 21.034083789315115]
  - [24.184083789315117, 24.682003495022688]
  - [26.332003495022686, 26.755586376884818]
  - [28.405586376884816, 28.814165236794167]
  - [29.607022379651312, 30.094231333094566]
  - [30.88708847595171, 31.286782751488026]
  - [31.901782751488025, 32.22428580218673]
  - [32.83928580218673, 33.24710236441848]
  - [33.87210236441848, 34.254277467859694]
  - [34.879277467859694, 35.199618423128534]
  - [55.199618423128534, 55.699618423128534]
  - [58.116107095331614, 58.95540540997899]
  - [61.587217869459415, 62.36438844201101]
  - [62.36438844201101, 62.86438844201101]
simulation:
  excitation: friction
  rate: 1000
  log_every: 10
  substeps: 4
  samples: 6287
  dropped_samples: 0
  breakaway_events: 186
  stick_events: 186
  controller: {bandwidth_hz: 10, damping: 0.9, model_error: 0.05, friction_feedforward: false}
  sensors: {encoder_counts_per_rev: 1048576, velocity_filter_hz: 200, current_noise: 0.002, current_resolution: 0.001, timing_jitter: 0, drop_probability: 0, log_current: true}
