render:
  width: 641
  antialias: 3
sim:
  dt: .inf
  seed: -1
model:
  tension_iterations: 99999999999999999999
