# mlp_bench: the untrained 10-64-64-5 Tanh network of mlp_bench.onnx wired to the rotors and
# the winch, each command the hover value plus a millinewton-sized nudge: a benchmark of the
# network in the loop, not a flight to watch.
#   quadtether bench --scenario controllers/mlp_bench.yaml
controller:
  type: nn
  nn:
    model: mlp_bench.onnx                      # relative to this file
    inputs: [e_x, e_z, theta, xdot_q, zdot_q, thetadot, e_l, phi, ldot, phidot]
    outputs: [T1, T2, T3, T4, u_l]
    output_offset: [4.905, 4.905, 4.905, 4.905, 0]   # hover: (m_q + m_p) g / 4 per rotor [N]
    output_scale: [0.01, 0.01, 0.01, 0.01, 0.01]

scenario:
  name: mlp_bench
  description: an untrained 10-64-64-5 Tanh network on the rotors (a benchmark, not a flight)
