#!/usr/bin/python3
"""verify-net's benchmark (BENCHMARKS.md, "verify-net"): for boxes of half-width R on all ten
inputs of a network wired like controllers/relu_bench.yaml, find the range of one command (the
verifier's own search: samples, then each counterexample widening the range it knows), then
time verify-net on the requirement that range widened by 2.5 % on each side (5 % in all), and
print the verdict, the splits, the time and the certified bounds against the range.

    /usr/bin/python3 python/tools/bench_verify.py [--config F] [--output T1] [--jobs J] R ...

The range found is an inner bound of the true range, the certified one an outer bound: a
verified instance is certified within 5 % of the range found.
"""

import argparse
import json
import os
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
INPUTS = ["e_x", "e_z", "theta", "xdot_q", "zdot_q", "thetadot", "e_l", "phi", "ldot", "phidot"]


def verify(args, r, req, extra):
    box = []
    for n in INPUTS:
        box += ["--box", "%s=[%g,%g]" % (n, -r, r)]
    cmd = [args.quadtether, "verify-net", "--config", args.config] + box + [
        "--require", req, "--summary", "json", "--jobs", str(args.jobs)] + extra
    return json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quadtether", default=os.path.join(ROOT, "build", "quadtether"))
    ap.add_argument("--config", default=os.path.join(ROOT, "controllers", "relu_bench.yaml"))
    ap.add_argument("--output", default="T1")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("radius", type=float, nargs="+")
    args = ap.parse_args()
    for r in args.radius:
        d = verify(args, r, "%s in [-inf,inf]" % args.output, ["--splits", "0", "--samples", "20000"])
        a, b = d["requirements"][0]["sampled"]
        root = d["requirements"][0]["certified"]
        for _ in range(40):
            w = b - a
            req = "%s in [%.10g,%.10g]" % (args.output, a - 0.025 * w, b + 0.025 * w)
            d = verify(args, r, req, ["--splits", "1000000"])
            s = d["requirements"][0]["sampled"]
            a, b = min(a, s[0]), max(b, s[1])
            if d["verdict"] != "falsified":
                break
        c = d["requirements"][0]["certified"]
        print("R %g: range found [%.6f, %.6f], whole-box bound %.2fx it; --require '%s': %s, "
              "%d splits, %d boxes, %.3f s; certified [%.6f, %.6f], %.3fx the range" % (
                  r, a, b, (root[1] - root[0]) / w, req, d["verdict"], d["splits"], d["boxes"],
                  d["wall_s"], c[0], c[1], (c[1] - c[0]) / w))


if __name__ == "__main__":
    main()
