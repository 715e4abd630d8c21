# relu_bench: the untrained 10-64-64-5 ReLU network of relu_bench.onnx wired to the rotors and
# the winch, each thrust the hover value plus the network's output in newtons: verify-net's
# benchmark (BENCHMARKS.md), not a flight to watch.
#   quadtether verify-net --config controllers/relu_bench.yaml --box e_x=[-0.5,0.5] ... \
#       --require 'T1 in [0,9.81]'
controller:
  type: nn
  nn:
    model: relu_bench.onnx                     # relative to this file
    inputs: [e_x, e_z, theta, xdot_q, zdot_q, thetadot, e_l, phi, ldot, phidot]
    outputs: [T1, T2, T3, T4, u_l]
    output_offset: [4.905, 4.905, 4.905, 4.905, 0]   # hover: (m_q + m_p) g / 4 per rotor [N]
    output_scale: [1, 1, 1, 1, 0.1]

scenario:
  name: relu_bench
  description: an untrained 10-64-64-5 ReLU network on the rotors (verify-net's benchmark)
