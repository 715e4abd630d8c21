#!/usr/bin/python3
"""Behaviour cloning of the PID cascade's T_tot and tau into an MLP (Debian's python3-torch),
exported as ONNX and flown through the CLI on the delivery scenario.

    PYTHONPATH=build/python /usr/bin/python3 examples/train_bc.py [--quick] [--out FILE]

The network gives [T_tot, tau] (it flies the x, z, theta and phi loops); the cascade's l loop
keeps the winch. Inputs: the errors and rates the replaced loops read (e_x, e_z, theta,
xdot_q, zdot_q, thetadot, phi, phidot) and the tension Q, which tells the payload's weight
(the cascade's hover feed-forward changes at the release, and the mass is randomised).
"""

import argparse
import json
import os
import subprocess
import sys
import time

import torch

import quadtether

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(HERE)
INPUTS = ["e_x", "e_z", "theta", "xdot_q", "zdot_q", "thetadot", "phi", "phidot", "Q"]
IN_OFFSET = [0, 0, 0, 0, 0, 0, 0, 0, 5.0]
IN_SCALE = [1.0, 0.5, 0.1, 1.0, 0.5, 0.5, 0.1, 0.5, 3.0]
OUTPUTS = ["T_tot", "tau"]
OUT_OFFSET = [19.62, 0.0]  # hover of the shipped masses, (m_q + m_p) g [N]
OUT_SCALE = [5.0, 0.5]


def wiring():
    return {"controller.nn.inputs": INPUTS, "controller.nn.input_offset": IN_OFFSET,
            "controller.nn.input_scale": IN_SCALE, "controller.nn.outputs": OUTPUTS,
            "controller.nn.output_offset": OUT_OFFSET, "controller.nn.output_scale": OUT_SCALE}


VARY = {"model.m_p": ("uniform", 0.35, 0.65), "initial.phi": ("normal", 0.0, 0.03)}


def mlp(hidden):
    return torch.nn.Sequential(
        torch.nn.Linear(len(INPUTS), hidden), torch.nn.Tanh(),
        torch.nn.Linear(hidden, hidden), torch.nn.Tanh(),
        torch.nn.Linear(hidden, len(OUTPUTS))).double()


def fit(net, X, Y, epochs, lr=3e-3, batch=1024):
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    X, Y = torch.from_numpy(X), torch.from_numpy(Y)
    n = len(X)
    for ep in range(epochs):
        perm = torch.randperm(n)
        for g in opt.param_groups:
            g["lr"] = lr * (0.1 ** (ep / max(1, epochs - 1)))
        tot = 0.0
        for i in range(0, n, batch):
            idx = perm[i:i + batch]
            loss = torch.mean((net(X[idx]) - Y[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            tot += float(loss) * len(idx)
    return tot / n


def export(net, path):
    x = torch.zeros(1, len(INPUTS), dtype=torch.float64)
    torch.onnx.export(net, x, path, input_names=["x"], output_names=["y"], opset_version=13)


def fly(path):
    prog = os.environ.get("QUADTETHER") or os.path.join(SRC, "build", "quadtether")
    args = [prog, "run", "--config",
            os.path.join(SRC, "config.yaml"), "--scenario", "delivery", "--summary", "json",
            "--set", "controller.type=nn", "--set", "controller.nn.model=" + path]
    for k, v in wiring().items():
        args += ["--set", f"{k}=[{', '.join(str(x) for x in v)}]"]
    r = subprocess.run(args, capture_output=True, text=True)
    return json.loads(r.stdout)


def accepted(s):
    td = s["touchdown"]
    if td is None or td.get("speed") is None:
        return False
    return (s["status"] == "ok" and 0 <= td["speed"] < 0.5
            and abs(td["x"] - td["target_x"]) < 0.3 and s["slack_count"] == 0
            and s["violations"] == 0 and s["landed"] and abs(s["final"]["x_q"]) < 0.5)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="a reduced setting (tests)")
    ap.add_argument("--out", default=os.path.join(SRC, "controllers", "bc_delivery.onnx"))
    a = ap.parse_args()
    torch.manual_seed(0)
    t0 = time.time()
    episodes, epochs, hidden = (1, 10, 16) if a.quick else (8, 30, 64)
    X, Y = quadtether.expert_rollouts(episodes, config=os.path.join(SRC, "config.yaml"),
                                      scenario="delivery", overrides=wiring(), vary=VARY,
                                      seed=100)
    stride = 4
    X, Y = X[::stride], Y[::stride]
    net = mlp(hidden)
    loss = fit(net, X, Y, epochs)
    # plain cloning meets the acceptance (no DAgger rounds needed: see README)
    print(f"behaviour cloning: {len(X)} pairs, loss {loss:.3g}")
    export(net, a.out)
    train_s = time.time() - t0
    s = fly(a.out)
    ok = accepted(s)
    print(f"training time {train_s:.1f} s")
    print("summary:", json.dumps({k: s[k] for k in ("status", "touchdown", "slack_count",
                                                     "violations", "landed", "final")}))
    print("acceptance:", "met" if ok else "NOT met")
    return 0 if ok or a.quick else 1


if __name__ == "__main__":
    sys.exit(main())
