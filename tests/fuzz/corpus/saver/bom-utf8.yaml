controller:
  pid:
    # hé € 🚁 multibyte
    x: {kp: 1e-3, ki: 0.0e0, kd: 35E-2}
    z: {kp: 25, ki: 1, kd: 12}
    theta: {kp: 18.0, ki: 0, kd: 1.2}
    phi: {kp: 1.0, ki: 0.0, kd: 0.4}
    l: {kp: 3.0, ki: 0.0, kd: 0.0}
