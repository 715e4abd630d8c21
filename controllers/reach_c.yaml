# reach_c: issue 14's case C of `quadtether verify`, the sanity check: case A
# (controllers/reach_a.yaml) with controllers/reach_c.onnx, case A's network with the signs of
# both phi gains flipped (weights +kp_phi on phi and +kd_phi on phidot). It tilts away from the
# swing and pumps it up, so it breaks swing_limit from the box within 5 s: verify must say
# falsified. The cascade's gains below are case A's (the cascade cannot fly negative gains).
#   quadtether verify --scenario controllers/reach_c.yaml --box initial.phi=[-0.1,0.1]
#     --box initial.xdot_q=[-0.3,0.3] --horizon 5 --rule swing_limit --rule taut
#   quadtether run --scenario controllers/reach_c.yaml --set initial.phi=0.1 --set initial.xdot_q=0.3
# Regenerate the network: /usr/bin/python3 python/tools/make_pd_outer.py
#   --config controllers/reach_c.yaml --flip-phi --out controllers/reach_c.onnx
controller:
  type: nn
  nn:
    model: reach_c.onnx                        # relative to this file
    inputs: [e_x, xdot_q, phi, phidot]
    outputs: [theta_ref]
  pid:                                         # case A's gains (the network flips phi's)
    x: {kp: 0.25, ki: 0.0, kd: 0.375, out_min: -0.375, out_max: 0.375, tf: 0.0}
    phi: {kp: 1.0, ki: 0.0, kd: 0.5, out_min: -0.3, out_max: 0.3, tf: 0.0}

scenario:
  name: reach_c
  description: case A with both phi gains' signs flipped in the network, which pumps the swing up

initial:
  x_q: 0.0
  z_q: 5.0
  theta: 0.0
  xdot_q: 0.0
  zdot_q: 0.0
  thetadot: 0.0
  l: 1.0
  phi: 0.0
  ldot: 0.0
  phidot: 0.0

reference:
  x: 0.0
  z: 5.0
  l: 1.0

sim:
  duration: 5.0
