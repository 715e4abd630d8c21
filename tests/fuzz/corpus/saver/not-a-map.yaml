controller:
  pid:
    x: [1, 2]
