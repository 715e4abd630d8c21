controller:
  pid:
    x: {kp: 0.2, ki: 0.0, kd: 0.35}
