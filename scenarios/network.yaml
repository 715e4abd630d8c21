# network: the shipped network controllers/pd_outer.onnx flies the outer loop (x and swing)
# over the PID cascade's z, theta and l loops, then hands every loop back to the cascade for
# the same step, so the two can be compared on one flight (they fly alike: the network is the
# cascade's own x and phi loops written as one Gemm and a Clip).
#   quadtether run --scenario network
#   quadtether --scenario network          (n switches by hand)
controller:
  type: nn
  nn:
    model: ../controllers/pd_outer.onnx     # relative to this file
    inputs: [e_x, xdot_q, phi, phidot]
    outputs: [theta_ref]

scenario:
  name: network
  description: a 2 m step flown by the network (0-8 s), then back by the PID cascade (8-16 s)
  steps:
    - {wait: 1}
    - {move: 2, x: 2}                            # the network flies the step
    - {wait: 5}
    - {controller: pid}                          # the cascade takes every loop
    - {move: 2, x: 0}                            # and flies the step back
    - {wait: 6}

initial:
  x_q: 0.0
  z_q: 5.0
  l: 1.5

reference:
  x: 0.0
  z: 5.0
  l: 1.5

sim:
  duration: 16.0
