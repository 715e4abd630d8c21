# relu_act: the untrained 10-16-16-5 ReLU network of relu_act.onnx wired to the rotors and the
# winch, each command the hover value plus a millinewton-sized nudge, sampled at 20 Hz: the
# example of `quadtether export --format arch` (the network drives the actuators directly, so
# the closed loop is one ODE sampled every controller.nn.period), not a flight to watch.
#   quadtether export --format arch --scenario controllers/relu_act.yaml --out relu_act_arch
controller:
  type: nn
  nn:
    model: relu_act.onnx                       # relative to this file
    inputs: [e_x, e_z, theta, xdot_q, zdot_q, thetadot, e_l, phi, ldot, phidot]
    outputs: [T1, T2, T3, T4, u_l]
    output_offset: [4.905, 4.905, 4.905, 4.905, 0]   # hover: (m_q + m_p) g / 4 per rotor [N]
    output_scale: [0.01, 0.01, 0.01, 0.01, 0.01]
    period: 0.05                               # 20 Hz

scenario:
  name: relu_act
  description: an untrained 10-16-16-5 ReLU network on the rotors and winch (an export example)
