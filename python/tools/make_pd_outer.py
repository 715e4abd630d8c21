#!/usr/bin/python3
"""Write controllers/pd_outer.onnx: the PID cascade's x and phi loops (ki = 0, tf = 0) as one
ONNX network, from the gains in config.yaml.

    /usr/bin/python3 python/tools/make_pd_outer.py [--config config.yaml] [--out FILE]

Network: input [1, 4] = [e_x, xdot_q, phi, phidot], output [1, 1] = [theta_ref];
    theta_ref = Clip(w . input, -x.out_max, -x.out_min)
one Gemm (float64 weights, so the gains are used exactly as config.yaml gives them) and one
Clip at the tilt limit. Fly it with
    controller: {type: nn, nn: {model: controllers/pd_outer.onnx,
                 inputs: [e_x, xdot_q, phi, phidot], outputs: [theta_ref]}}
and the cascade keeps its z, theta and l loops.

How the weights follow from src/core/control.c (cascade_update) and src/core/pid.c
(pid_update). With ki = 0 and tf = 0, pid_update(ref, meas, rate) returns
    clamp(kp * (ref - meas) - kd * rate, out_min, out_max)
(the derivative acts on the measured rate, not on the error, so a moving reference adds no kick;
the integral term stays 0). The cascade computes
    tilt_x   = pid_x(ref x_ref, meas x_q, rate xdot_q)  = kp_x * e_x - kd_x * xdot_q
    tilt_phi = pid_phi(ref 0, meas phi, rate phidot)    = -kp_phi * phi - kd_phi * phidot
    tilt     = clamp(tilt_x - tilt_phi, x.out_min, x.out_max)
    theta_ref = -tilt
so, while the x and phi loops' own output clamps are idle,
    theta_ref = -clamp(kp_x e_x - kd_x xdot_q + kp_phi phi + kd_phi phidot, x.out_min, x.out_max)
              = clamp(-kp_x e_x + kd_x xdot_q - kp_phi phi - kd_phi phidot,
                      -x.out_max, -x.out_min)
(negation is exact in floating point, and -clamp(t, lo, hi) = clamp(-t, -hi, -lo)). Weights:
    e_x     -kp_x    a position error toward +x (x_ref > x_q) tilts toward +x, a negative pitch
    xdot_q  +kd_x    damping: moving toward +x pitches back (the derivative of -x_q)
    phi     -kp_phi  the payload swung toward +x: tilt toward it (toward +x, negative pitch)
    phidot  -kd_phi  the same for the swing rate
The single Clip is the cascade's clamp after the subtraction; the cascade also clamps tilt_x to
[x.out_min, x.out_max] and tilt_phi to [phi.out_min, phi.out_max] before subtracting, which a
network of one Gemm and one Clip cannot do: the two agree exactly on a flight where those
first clamps never act.

The script checks the file with onnx.checker and compares the network, evaluated by the numpy
reference (python/tools/onnx_ref.py), with a transcription of cascade_update on random inputs.

    /usr/bin/python3 python/tools/make_pd_outer.py --unsafe [--out FILE]

writes controllers/pd_outer_unsafe.onnx instead: the same network with the phi gain's sign
flipped (weight +kp_phi on phi), so the quad tilts away from the swing and pumps it up: a
deliberately unsafe controller, the test data of the runtime shield (README "Safety
assurance"). It is checked against the cascade with kp_phi negated.

    /usr/bin/python3 python/tools/make_pd_outer.py --config controllers/reach_c.yaml \
        --flip-phi --out controllers/reach_c.onnx

flips the signs of both phi gains (weights +kp_phi on phi and +kd_phi on phidot): the swing
is pumped by the angle and by its rate. It is checked against the cascade with kp_phi and
kd_phi negated. Issue 14's case C (controllers/README.md, "reach_*.onnx").
"""

import argparse
import os
import sys

import numpy as np
import onnx
import yaml
from onnx import TensorProto, helper, numpy_helper

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import onnx_ref  # noqa: E402

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def gains(path):
    with open(path) as f:
        cfg = yaml.safe_load(f)
    pid = cfg["controller"]["pid"]
    x, phi = pid["x"], pid["phi"]
    for name, g in (("x", x), ("phi", phi)):
        if g.get("ki", 0.0) != 0.0 or g.get("tf", 0.0) != 0.0:
            sys.exit("%s: controller.pid.%s: ki and tf must be 0 for a PD network" % (path, name))
    return x, phi


FLIPS = {  # graph name and doc string tail of each variant
    None: ("pd_outer", ""),
    "unsafe": ("pd_outer_unsafe", ", the phi gain's sign flipped (unsafe on purpose)"),
    "flip_phi": ("pd_outer_flip_phi", ", both phi gains' signs flipped (unsafe on purpose)"),
}


def build(x, phi, source, flip=None):
    w = np.array([[-x["kp"], x["kd"], -phi["kp"], -phi["kd"]]], dtype=np.float64)
    name, tail = FLIPS[flip]
    b = np.zeros(1, dtype=np.float64)
    lo = np.array(-float(x["out_max"]), dtype=np.float64)
    hi = np.array(-float(x["out_min"]), dtype=np.float64)
    inits = [
        numpy_helper.from_array(w, "W"),
        numpy_helper.from_array(b, "B"),
        numpy_helper.from_array(lo, "tilt_min"),
        numpy_helper.from_array(hi, "tilt_max"),
    ]
    nodes = [
        helper.make_node("Gemm", ["x", "W", "B"], ["theta_ref_free"], name=name,
                         alpha=1.0, beta=1.0, transB=1),
        helper.make_node("Clip", ["theta_ref_free", "tilt_min", "tilt_max"], ["theta_ref"],
                         name="tilt_limit"),
    ]
    graph = helper.make_graph(
        nodes, name,
        [helper.make_tensor_value_info("x", TensorProto.DOUBLE, [1, 4])],
        [helper.make_tensor_value_info("theta_ref", TensorProto.DOUBLE, [1, 1])],
        initializer=inits,
        doc_string="the cascade's x and phi loops as one Gemm and a Clip: input [e_x, xdot_q, "
                   "phi, phidot], output [theta_ref]; gains from %s%s" % (source, tail))
    model = helper.make_model(graph, producer_name="quadtether make_pd_outer.py",
                              producer_version="1",
                              opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 7
    model.doc_string = ("theta_ref = Clip(-kp_x e_x + kd_x xdot_q - kp_phi phi - kd_phi phidot, "
                        "-x.out_max, -x.out_min) with kp_x %r, kd_x %r, kp_phi %r, kd_phi %r, "
                        "x.out_min %r, x.out_max %r" % (
                            x["kp"], x["kd"], phi["kp"], phi["kd"], x["out_min"], x["out_max"]))
    return model


def pid(g, ref, meas, rate):
    """pid_update of src/core/pid.c with ki = 0 and tf = 0."""
    u = g["kp"] * (ref - meas) + 0.0 + (-g["kd"] * rate)
    return g["out_min"] if u < g["out_min"] else (g["out_max"] if u > g["out_max"] else u)


def cascade_theta_ref(x, phi, e_x, xdot, ph, phd):
    """The theta_ref of cascade_update in src/core/control.c (x_ref - x_q = e_x)."""
    tilt_x = pid(x, e_x, 0.0, xdot)
    tilt_phi = pid(phi, 0.0, ph, phd)
    t = tilt_x - tilt_phi
    t = x["out_min"] if t < x["out_min"] else (x["out_max"] if t > x["out_max"] else t)
    return -t


def check(model, x, phi):
    rng = np.random.default_rng(9)
    worst, n = 0.0, 0
    for _ in range(2000):
        s = rng.uniform([-1.5, -1.0, -0.3, -1.0], [1.5, 1.0, 0.3, 1.0])
        tilt_x = x["kp"] * s[0] - x["kd"] * s[1]
        tilt_phi = -phi["kp"] * s[2] - phi["kd"] * s[3]
        if not (x["out_min"] <= tilt_x <= x["out_max"]
                and phi["out_min"] <= tilt_phi <= phi["out_max"]):
            continue  # a first clamp acts: the network is not meant to match there
        n += 1
        got = float(onnx_ref.run(model, s.reshape(1, 4))[0, 0])
        want = cascade_theta_ref(x, phi, *s)
        worst = max(worst, abs(got - want))
    if not worst <= 1e-15:
        sys.exit("the network differs from the cascade by %g" % worst)
    return n, worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default=os.path.join(ROOT, "config.yaml"))
    ap.add_argument("--out")
    ap.add_argument("--unsafe", action="store_true",
                    help="flip the sign of the phi gain (the shield's unsafe test network)")
    ap.add_argument("--flip-phi", action="store_true",
                    help="flip the signs of both phi gains, kp_phi and kd_phi (needs --out)")
    a = ap.parse_args()
    if a.unsafe and a.flip_phi:
        ap.error("--unsafe and --flip-phi exclude each other")
    if a.flip_phi and a.out is None:
        ap.error("--flip-phi needs --out")
    if a.out is None:
        a.out = os.path.join(ROOT, "controllers",
                             "pd_outer_unsafe.onnx" if a.unsafe else "pd_outer.onnx")
    x, phi = gains(a.config)
    flip = None
    if a.unsafe:
        phi = dict(phi, kp=-phi["kp"])  # the weight on phi becomes +kp_phi
        flip = "unsafe"
    if a.flip_phi:
        phi = dict(phi, kp=-phi["kp"], kd=-phi["kd"])  # +kp_phi on phi, +kd_phi on phidot
        flip = "flip_phi"
    model = build(x, phi, os.path.basename(a.config), flip)
    onnx.checker.check_model(model)
    n, worst = check(model, x, phi)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    onnx.save(model, a.out)
    print("%s: W = %s, Clip [%r, %r]; matches the cascade on %d random states to %.3g" % (
        a.out, [-x["kp"], x["kd"], -phi["kp"], -phi["kd"]], -x["out_max"], -x["out_min"], n,
        worst))


if __name__ == "__main__":
    main()
