# bc_delivery: an MLP (9-64-64-2, Tanh) cloned from the PID cascade by examples/train_bc.py; it
# gives T_tot and tau (the x, z, theta and phi loops), the cascade's l loop keeps the winch.
# Lay it over the delivery scenario:
#   quadtether run --scenario delivery --scenario controllers/bc_delivery.yaml
#   quadtether --scenario delivery --scenario controllers/bc_delivery.yaml      (live)
controller:
  type: nn
  nn:
    model: bc_delivery.onnx                    # relative to this file
    inputs: [e_x, e_z, theta, xdot_q, zdot_q, thetadot, phi, phidot, Q]
    input_offset: [0, 0, 0, 0, 0, 0, 0, 0, 5.0]
    input_scale: [1.0, 0.5, 0.1, 1.0, 0.5, 0.5, 0.1, 0.5, 3.0]
    outputs: [T_tot, tau]
    output_offset: [19.62, 0.0]                # hover of the shipped masses, (m_q + m_p) g [N]
    output_scale: [5.0, 0.5]
    period: 0.0                                # every controller update (sim.control_dt)
