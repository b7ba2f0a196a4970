format: ident-detector/1
mode: motor_torque
discretization: tustin
observer_gain: [25, 25]
thresholds:
  rest: [6.6, 3]
  moving: [6.6, 3]
  slope: [0, 0]
max_step: 0.05
quiet_time: 0.2
calibration:
  logs: [log.csv]
  margin: 1.5
  max_rest: [2.5, 1.1]
  max_moving: [3.0, 1.4]
