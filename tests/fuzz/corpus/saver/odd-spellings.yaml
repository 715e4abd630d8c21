controller:
  pid:
    x: {kp: 0x1p-3, ki: 0.20000000000000001, kd: +.35e0}
    z: {kp: 25, ki: 1, kd: 12}
    theta: {kp: 18, ki: 0, kd: 1.2}
    phi: {kp: 1, ki: 0, kd: 0.4}
    l: {kp: 3, ki: 0, kd: 0}
