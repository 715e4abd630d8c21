# slack: the winch pays out far faster than the package can fall, so the rope goes slack,
# the package flies free under gravity, and the rope snaps taut again with a jerk. Then the
# same from a swing, so the package flies a sideways arc before the rope catches it.
#   quadtether run --scenario slack
scenario:
  name: slack
  description: fast pay-outs make the rope go slack, the package fly free and the rope snap taut
  steps:
    - {wait: 1}
    - {move: 0.4, l: 3.0}                    # pay out 2 m in 0.4 s: faster than a fall
    - {wait: 4}
    - {move: 3, l: 1.5}                      # reel in
    - {move: 1.5, x: 2}                      # a quick step sets the package swinging
    - {move: 0.4, l: 3.5}                    # and pay out fast again mid-swing
    - {wait: 6}

winch:
  omega: 40.0              # a fast winch [1/s]
  rate_max: 8.0            # [m/s]

controller:
  pid:
    l:
      kp: 20.0             # the rope loop follows the fast schedule [1/s]
      out_min: -8.0
      out_max: 8.0

initial:
  x_q: 0.0
  z_q: 8.0
  l: 1.0

reference:
  x: 0.0
  z: 8.0
  l: 1.0

sim:
  duration: 16.4
