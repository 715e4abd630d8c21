# delivery: take off from the pad with the package reeled in, fly 10 m at 8 m altitude,
# stop the swing, lower the package to the ground, see the touchdown in the tension drop,
# hold, release, reel in, fly back and land.
#   quadtether run --scenario delivery
# Laid over config.yaml: only what differs is here.

scenario:
  name: delivery
  description: fly 10 m, lower the package 8 m, set it down, release, reel in, fly back, land
  steps:
    - {wait: 1}                              # on the pad, rotors at hover
    - {move: 4, z: 8}                        # take off
    - {move: 6, x: 10}                       # fly to the target
    - {wait: 3}                              # let the swing die out
    - {move: 16, l: 8.3, until: touchdown}   # lower; stops when the tension drops
    - {wait: 2}                              # package down: hold
    - {release: true, wait: 1}               # release it
    - {move: 10, l: 0.2}                     # reel the hook in
    - {move: 8, x: 0}                        # fly back
    - {move: 5, z: 1.5}                      # descend
    - {move: 4, z: 0.2}                      # land (the reference goes just below the gear)
    - {wait: 3}

world:
  ground: 0.0
  pad_x: 0.0
  target_x: 10.0

winch:
  rate_max: 1.0            # a delivery winch pays out faster [m/s]

initial:                   # on the pad: gear on the ground, package reeled in
  x_q: 0.0
  z_q: 0.3
  l: 0.2

reference:
  x: 0.0
  z: 0.3
  l: 0.2

sim:
  duration: 64.0

render:
  camera: fixed
