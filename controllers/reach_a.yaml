# reach_a: issue 14's case A of `quadtether verify` (closed-loop reachability). The hover at
# x 0, z 5 on 1 m of rope, the outer loop flown by controllers/reach_a.onnx, one Gemm and a
# Clip that are the cascade's x and phi loops with the gains below (kp_x 0.25, kd_x 0.375,
# kp_phi 1, kd_phi 0.5, tilt limit 0.375 rad), evaluated at the cascade's 1 kHz over its z,
# theta and l loops. The question: from every initial swing phi in [-0.1, 0.1] rad and drone
# speed xdot_q in [-0.3, 0.3] m/s, does the swing stay under 15 deg and the rope taut for 5 s?
#   quadtether verify --scenario controllers/reach_a.yaml --box initial.phi=[-0.1,0.1]
#     --box initial.xdot_q=[-0.3,0.3] --horizon 5 --rule swing_limit --rule taut
#   quadtether run --scenario controllers/reach_a.yaml --set initial.phi=0.1 --set initial.xdot_q=0.3
# Regenerate the network: /usr/bin/python3 python/tools/make_pd_outer.py
#   --config controllers/reach_a.yaml --out controllers/reach_a.onnx
controller:
  type: nn
  nn:
    model: reach_a.onnx                        # relative to this file
    inputs: [e_x, xdot_q, phi, phidot]
    outputs: [theta_ref]
  pid:                                         # the network's gains, so the cascade matches
    x: {kp: 0.25, ki: 0.0, kd: 0.375, out_min: -0.375, out_max: 0.375, tf: 0.0}
    phi: {kp: 1.0, ki: 0.0, kd: 0.5, out_min: -0.3, out_max: 0.3, tf: 0.0}

scenario:
  name: reach_a
  description: hover at x 0, z 5, l 1 from a swing and a drift, the PD outer loop as a network at 1 kHz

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
