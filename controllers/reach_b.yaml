# reach_b: issue 14's case B of `quadtether verify`: case A (controllers/reach_a.yaml) with its
# outer loop flown by controllers/reach_b.onnx, a 4-32-32-1 tanh MLP trained by
# examples/train_reach_b.py to imitate case A's network, at 10 Hz (controller.nn.period 0.1)
# over the cascade's 1 kHz z, theta and l loops. The network sees each signal divided by
# input_scale (the region it was trained on, every input in [-1, 1]). From every initial swing
# phi in [-0.1, 0.1] rad and drone speed xdot_q in [-0.3, 0.3] m/s, does the swing stay under
# 15 deg and the rope taut for 5 s?
#   quadtether verify --scenario controllers/reach_b.yaml --box initial.phi=[-0.1,0.1]
#     --box initial.xdot_q=[-0.3,0.3] --horizon 5 --rule swing_limit --rule taut
#   quadtether run --scenario controllers/reach_b.yaml --set initial.phi=0.1 --set initial.xdot_q=0.3
# Regenerate the network: /usr/bin/python3 examples/train_reach_b.py
controller:
  type: nn
  nn:
    model: reach_b.onnx                        # relative to this file
    inputs: [e_x, xdot_q, phi, phidot]
    input_scale: [0.6, 0.6, 0.3, 1.5]          # the training region, examples/train_reach_b.py
    outputs: [theta_ref]
    period: 0.1                                # 10 Hz over the 1 kHz inner loops
  pid:                                         # the teacher's gains, so the cascade matches
    x: {kp: 0.25, ki: 0.0, kd: 0.375, out_min: -0.375, out_max: 0.375, tf: 0.0}
    phi: {kp: 1.0, ki: 0.0, kd: 0.5, out_min: -0.3, out_max: 0.3, tf: 0.0}

scenario:
  name: reach_b
  description: case A with a 2x32 tanh network imitating its outer loop, flying at 10 Hz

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
