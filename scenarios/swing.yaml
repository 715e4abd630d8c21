# swing: the same aggressive 4 m step twice, first with the swing-damping loop (phi) off,
# then with it on, so the difference shows side by side in time.
#   quadtether run --scenario swing
scenario:
  name: swing
  description: a fast 4 m step without swing damping (0-11 s), then the same with it (11-22 s)
  steps:
    - {set: {phi.kp: 0, phi.kd: 0}, wait: 1}     # swing damping off
    - {move: 1, x: 4}                            # aggressive step
    - {wait: 9}
    - {set: {phi.kp: 1.0, phi.kd: 0.4}}         # damping back on, the shipped gains
    - {move: 1, x: 8}                            # the same step
    - {wait: 9}

initial:
  x_q: 0.0
  z_q: 5.0
  l: 1.5

reference:
  x: 0.0
  z: 5.0
  l: 1.5

sim:
  duration: 21.0
