controller:
  pid:
    x: &m {kp: 0.2, ki: 0, kd: 0.35}
    z: *m
    theta: {kp: 18, ki: 0, kd: 1.2}
    phi: {kp: 1, ki: 0, kd: 0.4}
    l: {kp: 3, ki: 0, kd: 0}
