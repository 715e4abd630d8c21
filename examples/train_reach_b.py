#!/usr/bin/python3
"""Train issue 14's case B network: a 4-32-32-1 tanh MLP that imitates case A's PD outer loop,
exported as ONNX and flown at 10 Hz over the cascade's 1 kHz z, theta and l loops.

    /usr/bin/python3 examples/train_reach_b.py [--out FILE] [--no-fly]

The teacher is the outer loop of controllers/reach_a.onnx (the cascade's x and phi loops with
kp_x 0.25, kd_x 0.375, kp_phi 1, kd_phi 0.5 and the tilt limit 0.375 rad):

    theta_ref = clip(-0.25 e_x + 0.375 xdot_q - phi - 0.5 phidot, -0.375, 0.375)

Inputs are drawn uniformly over REGION, which covers where case B flies from the corners of its
box (initial.phi in [-0.1, 0.1], initial.xdot_q in [-0.3, 0.3]: e_x within 0.26 m, xdot_q
within 0.52 m/s, phi within 0.1 rad, phidot within 0.55 rad/s) with room to spare, and seen by
the network divided by INPUT_SCALE (controller.nn.input_scale in controllers/reach_b.yaml), so
every network input lies in [-1, 1]. Each sample comes with its mirror image (-x, -theta_ref):
the teacher is odd, and so the fit nearly is. After the fit the output bias is moved so that
the network gives exactly 0 at the hover (x = 0), which keeps the hover an equilibrium.

Training: Adam on minibatches, then full-batch L-BFGS, all in float64 on one CPU thread with
deterministic algorithms and fixed seeds, so a run on one machine writes the same bytes each
time (well under two minutes on one core). It prints the fit error (max and RMS) on a held-out
set drawn with another seed, exports ONNX opset 13 (float64 weights), checks the file with
onnx.checker and compares it with the torch module through the numpy reference
python/tools/onnx_ref.py; then, unless --no-fly, it flies the overlay from the box's four
corners with build/quadtether (or $QUADTETHER) and prints the peak swing and least tension.
Needs torch, onnx and numpy only.
"""

import argparse
import os
import subprocess
import sys
import time

import numpy as np
import onnx
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(SRC, "python", "tools"))
import onnx_ref  # noqa: E402

INPUTS = ["e_x", "xdot_q", "phi", "phidot"]
REGION = [0.6, 0.6, 0.3, 1.5]       # the samples: |signal_i| <= REGION[i]
INPUT_SCALE = REGION                # network input i = signal_i / INPUT_SCALE[i], in [-1, 1]
GAINS = [-0.25, 0.375, -1.0, -0.5]  # the teacher's weights on [e_x, xdot_q, phi, phidot]
TILT = 0.375                        # its tilt limit [rad]
HIDDEN = 32
SEED = 20261220
DECAY = 1e-3  # the weight decay of the shipped network (see --decay): small weights for the
#                verifier; 1e-4 fits 1.4x closer but leaves the box unverifiable at depth 8


def teacher(s):
    """theta_ref of case A's outer loop for signals s (n x 4, float64)."""
    return np.clip(s @ np.array(GAINS), -TILT, TILT)[:, None]


def samples(rng, n):
    """n network inputs (n/2 uniform draws in [-1, 1]^4 and their mirror images) and the
    teacher's outputs for the signals they stand for."""
    u = rng.uniform(-1.0, 1.0, size=(n // 2, len(INPUTS)))
    u = np.concatenate([u, -u])
    return u, teacher(u * np.array(INPUT_SCALE))


def mlp():
    return torch.nn.Sequential(
        torch.nn.Linear(len(INPUTS), HIDDEN), torch.nn.Tanh(),
        torch.nn.Linear(HIDDEN, HIDDEN), torch.nn.Tanh(),
        torch.nn.Linear(HIDDEN, 1)).double()


def penalty(net, decay):
    """decay times the squared weights (not the biases): small weights keep the network near
    the linear part of its tanh units, which is what a verifier's bounds need"""
    return decay * sum(torch.sum(m.weight ** 2) for m in net if isinstance(m, torch.nn.Linear))


def fit(net, X, Y, epochs=60, lr=3e-3, batch=256, lbfgs_steps=3000, decay=0.0):
    X, Y = torch.from_numpy(X), torch.from_numpy(Y)
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    n = len(X)
    for ep in range(epochs):
        for g in opt.param_groups:
            g["lr"] = lr * (0.05 ** (ep / max(1, epochs - 1)))
        perm = torch.randperm(n)
        for i in range(0, n, batch):
            idx = perm[i:i + batch]
            loss = torch.mean((net(X[idx]) - Y[idx]) ** 2) + penalty(net, decay)
            opt.zero_grad()
            loss.backward()
            opt.step()
    opt = torch.optim.LBFGS(net.parameters(), lr=1.0, max_iter=lbfgs_steps,
                            history_size=50, tolerance_grad=1e-14, tolerance_change=1e-18,
                            line_search_fn="strong_wolfe")

    def closure():
        opt.zero_grad()
        loss = torch.mean((net(X) - Y) ** 2) + penalty(net, decay)
        loss.backward()
        return loss

    opt.step(closure)
    with torch.no_grad():
        return float(torch.mean((net(X) - Y) ** 2))


def predict(net, X):
    with torch.no_grad():
        return net(torch.from_numpy(X)).numpy()


def export(net, path):
    x = torch.zeros(1, len(INPUTS), dtype=torch.float64)
    torch.onnx.export(net, x, path, input_names=["x"], output_names=["y"], opset_version=13)
    m = onnx.load(path)
    onnx.checker.check_model(m)
    return m


def fly(scenario):
    """The four corner flights of the case's box: (phi0, xdot0, peak |phi| rad, min Q N, the
    ranges of the network's signals)."""
    prog = os.environ.get("QUADTETHER") or os.path.join(SRC, "build", "quadtether")
    rows, lo, hi = [], np.full(4, np.inf), np.full(4, -np.inf)
    for phi0 in (0.1, -0.1):
        for v0 in (0.3, -0.3):
            r = subprocess.run([prog, "run", "--config", os.path.join(SRC, "config.yaml"),
                                "--scenario", scenario, "--set", "initial.phi=%r" % phi0,
                                "--set", "initial.xdot_q=%r" % v0, "--csv", "-", "--quiet"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit("%s: %s" % (prog, r.stderr.strip()))
            t = np.genfromtxt(r.stdout.splitlines(), delimiter=",", names=True)
            s = np.stack([t["x_ref"] - t["x_q"], t["xdot_q"], t["phi"], t["phidot"]], 1)
            lo, hi = np.minimum(lo, s.min(0)), np.maximum(hi, s.max(0))
            rows.append((phi0, v0, float(np.max(np.abs(t["phi"]))), float(np.min(t["Q"])),
                         float(np.max(np.abs(t["phi"][t["t"] >= 4.0])))))
    return rows, lo, hi


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(SRC, "controllers", "reach_b.onnx"))
    ap.add_argument("--no-fly", action="store_true", help="do not fly the corner flights")
    ap.add_argument("--decay", type=float, default=DECAY,
                    help="weight decay: this times the sum of the squared weights is added to "
                         "the loss (default %(default)g)")
    a = ap.parse_args()
    t0, c0 = time.time(), time.process_time()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    torch.manual_seed(SEED)
    X, Y = samples(np.random.default_rng(SEED), 16384)
    Xh, Yh = samples(np.random.default_rng(SEED + 1), 65536)
    net = mlp()
    loss = fit(net, X, Y, decay=a.decay)
    with torch.no_grad():  # the hover is an equilibrium: theta_ref(0) = 0
        net[-1].bias -= net(torch.zeros(1, len(INPUTS), dtype=torch.float64))[0]
    err = predict(net, Xh) - Yh
    inner = np.all(np.abs(Xh * np.array(INPUT_SCALE)) <= [0.3, 0.6, 0.1, 0.6], axis=1)
    zero = float(predict(net, np.zeros((1, len(INPUTS))))[0, 0])
    print("fit: %d samples, training MSE %.3g; held-out %d samples: max |err| %.3g rad, "
          "RMS %.3g rad; inside the flights' region (%d): max %.3g, RMS %.3g; "
          "theta_ref(0) = %.3g" % (
              len(X), loss, len(Xh), np.max(np.abs(err)), np.sqrt(np.mean(err ** 2)),
              int(inner.sum()), np.max(np.abs(err[inner])), np.sqrt(np.mean(err[inner] ** 2)),
              zero))
    m = export(net, a.out)
    ref = onnx_ref.evaluate(m, Xh[:2000])
    d = float(np.max(np.abs(ref - predict(net, Xh[:2000]))))
    if not d <= 1e-12:
        sys.exit("%s: the numpy reference differs from torch by %g" % (a.out, d))
    print("wrote %s (numpy reference vs torch %.3g); training time %.1f s wall, %.1f s CPU" % (
        a.out, d, time.time() - t0, time.process_time() - c0))
    if a.no_fly:
        return 0
    rows, lo, hi = fly(os.path.join(SRC, "controllers", "reach_b.yaml"))
    ok = True
    for phi0, v0, peak, qmin, late in rows:
        ok = ok and peak < 0.2618 and qmin > 0.0
        print("fly initial.phi=%+g initial.xdot_q=%+g: peak |phi| %.4f rad (%.2f deg), "
              "min Q %.3f N, |phi| over 4-5 s %.4f rad" % (phi0, v0, peak, np.degrees(peak),
                                                           qmin, late))
    print("signals flown: " + ", ".join("%s [%.3f, %.3f]" % (n, l, h)
                                        for n, l, h in zip(INPUTS, lo, hi)))
    print("swing < 15 deg and tension > 0 from every corner:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
