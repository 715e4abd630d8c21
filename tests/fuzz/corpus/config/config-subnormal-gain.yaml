controller:
  pid:
    x:
      kp: 5e-324
