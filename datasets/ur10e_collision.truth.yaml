format: ident-truth/1
robot: "models/ur10e/robot.yaml"
command: "ident simulate --robot models/ur10e/robot.yaml --excitation collision --duration 20 --log-every 4 --seed 13 --pulses 5 --out datasets/ur10e_collision.csv"
seed: 13
friction:               # the keys of friction.yaml (docs/formats.md), plus stribeck_velocity
  format: ident-friction/1
  model: odd
  joints:
    - name: shoulder_pan_joint
      coulomb: 11.270911931190808
      static: 15.682748630404676
      viscous: [0.1368957919420415, 0.12260066614945446, 4.335591616566404]
      stribeck_velocity: 0
    - name: shoulder_lift_joint
      coulomb: 10.968623967878663
      static: 17.431120966526695
      viscous: [0.1631857145668759, 0.17308681478746377, 5.838299009004464]
      stribeck_velocity: 0
    - name: elbow_joint
      coulomb: 5.167975296672456
      static: 7.7818866579107135
      viscous: [0.060289075693069495, 0.12033190174290664, 2.6181825606846814]
      stribeck_velocity: 0
    - name: wrist_1_joint
      coulomb: 2.1059415182121275
      static: 2.9467557401526494
      viscous: [0.05350182284609894, 0.020120211401040942, 0.7363948905481942]
      stribeck_velocity: 0
    - name: wrist_2_joint
      coulomb: 2.0283203586442817
      static: 3.0318241178754484
      viscous: [0.021799522273393327, 0.018934592471744536, 0.7326456921705418]
      stribeck_velocity: 0
    - name: wrist_3_joint
      coulomb: 1.9171044485886402
      static: 2.9708578617501527
      viscous: [0.02479923998661223, 0.04979359524230667, 0.8315510056402673]
      stribeck_velocity: 0
payload: null
contacts:
  - {kind: pulse, onset: 3.5336721334161743, end: 3.756339248961935, body: 4, link: wrist_1_link, peak_force: 69.08027796758859}
  - {kind: pulse, onset: 9.697417034824, end: 9.90342214017057, body: 4, link: wrist_1_link, peak_force: 57.874980028465174}
  - {kind: pulse, onset: 14.278923457475496, end: 14.338319575073518, body: 3, link: forearm_link, peak_force: 71.58964911492134}
  - {kind: pulse, onset: 16.317484551286697, end: 16.448246510366, body: 5, link: wrist_2_link, peak_force: 65.03392919510965}
  - {kind: pulse, onset: 22.519187734070524, end: 22.803291389983443, body: 4, link: wrist_1_link, peak_force: 54.29517684819077}
rest_intervals:         # commanded velocity exactly zero
  - [0, 1]
  - [6.8438067776185525, 7.957622999169124]
  - [15.958750460253032, 16.671226629710226]
  - [23.94421573841134, 24.678007224259353]
  - [24.678007224259353, 25.178007224259353]
simulation:
  excitation: collision
  rate: 1000
  log_every: 4
  substeps: 4
  samples: 6295
  dropped_samples: 0
  breakaway_events: 24
  stick_events: 24
  controller: {bandwidth_hz: 10, damping: 0.9, model_error: 0.05, friction_feedforward: false}
  sensors: {encoder_counts_per_rev: 1048576, velocity_filter_hz: 200, current_noise: 0.002, current_resolution: 0.001, timing_jitter: 0, drop_probability: 0, log_current: true}
