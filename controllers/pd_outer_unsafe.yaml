# pd_outer_unsafe: controllers/pd_outer_unsafe.onnx, the outer loop of pd_outer.onnx with the
# phi gain's sign flipped, flies x and the swing over the cascade's z, theta and l loops. It
# tilts away from the swing and pumps it up: on the default 2 m step the swing breaks
# safety.swing_max. A deliberately unsafe network, the test of the runtime shield:
#   quadtether run --scenario controllers/pd_outer_unsafe.yaml                     (breaks)
#   quadtether run --scenario controllers/pd_outer_unsafe.yaml --set controller.shield.enabled=true
controller:
  type: nn
  nn:
    model: pd_outer_unsafe.onnx                # relative to this file
    inputs: [e_x, xdot_q, phi, phidot]
    outputs: [theta_ref]
