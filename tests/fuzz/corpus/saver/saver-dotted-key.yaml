controller:
  pid:
    x: {kp: 0.2, ki: 0, kd: 0.35}
    z: {kp: 25, ki: 1, kd: 12}
    theta: {kp: 18, ki: 0, kd: 1.2}
    phi: {kp: 1, ki: 0, kd: 0.4}
    l: {kp: 3, ki: 0, kd: 0}
  pid.x.kp: 0.5
