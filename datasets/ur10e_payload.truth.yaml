format: ident-truth/1
robot: "models/ur10e/robot.yaml"
command: "ident simulate --robot models/ur10e/robot.yaml --excitation payload --duration 30 --log-every 10 --seed 12 --payload-mass 2.5 --payload-com 0.01,-0.02,0.08 --payload-inertia 0.006,0.006,0.004 --out datasets/ur10e_payload.csv"
seed: 12
friction:               # the keys of friction.yaml (docs/formats.md), plus stribeck_velocity
  format: ident-friction/1
  model: odd
  joints:
    - name: shoulder_pan_joint
      coulomb: 9.176744875875546
      static: 13.267548401881886
      viscous: [0.18138043983534585, 0.22161050112500616, 5.844224234524438]
      stribeck_velocity: 0
    - name: shoulder_lift_joint
      coulomb: 11.23890854494535
      static: 15.180531392763864
      viscous: [0.17590140793550138, 0.26733959730653795, 4.00921211237278]
      stribeck_velocity: 0
    - name: elbow_joint
      coulomb: 4.964555977701213
      static: 7.652383204378443
      viscous: [0.10014872940721783, 0.09401669320245176, 2.101261100119863]
      stribeck_velocity: 0
    - name: wrist_1_joint
      coulomb: 1.9211447885308952
      static: 2.9327197208986977
      viscous: [0.03853762694392338, 0.01237095728583396, 0.9800845147767305]
      stribeck_velocity: 0
    - name: wrist_2_joint
      coulomb: 1.7238583808041394
      static: 2.65713619115391
      viscous: [0.040499993947941695, 0.030832156932201225, 0.6266243275524828]
      stribeck_velocity: 0
    - name: wrist_3_joint
      coulomb: 1.7594208630795038
      static: 2.232013304654045
      viscous: [0.03577657790387518, 0.05273223081492144, 0.9428999617041025]
      stribeck_velocity: 0
payload:                # the keys of payload.yaml (docs/formats.md)
  format: ident-payload/1
  frame: flange
  mass: 2.5
  com: [0.01, -0.02, 0.08]
  inertia: [0.006, 0.006, 0.004, 0, 0, 0]
contacts: []
rest_intervals:         # commanded velocity exactly zero
  - [0, 1]
  - [9.576062232855785, 11.576062232855785]
  - [25.233040572238618, 27.233040572238618]
  - [37.581006052162714, 39.581006052162714]
  - [39.581006052162714, 40.081006052162714]
simulation:
  excitation: payload
  rate: 1000
  log_every: 10
  substeps: 4
  samples: 4009
  dropped_samples: 0
  breakaway_events: 21
  stick_events: 21
  controller: {bandwidth_hz: 10, damping: 0.9, model_error: 0.05, friction_feedforward: false}
  sensors: {encoder_counts_per_rev: 1048576, velocity_filter_hz: 200, current_noise: 0.002, current_resolution: 0.001, timing_jitter: 0, drop_probability: 0, log_current: true}
