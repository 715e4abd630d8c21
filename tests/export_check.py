#!/usr/bin/python3
"""The expressions of an exported dynamics.txt (quadtether export --format arch of
controllers/relu_act.yaml over config.yaml) evaluated by Python at random states and inputs,
against an independent transcription of PHYSICS.md's closed form (taut rope, first-order winch,
no drag) with the shipped parameters.

    /usr/bin/python3 tests/export_check.py DIR/dynamics.txt
"""

import math
import random
import sys

# config.yaml's model and controllers/relu_act.yaml's wiring
M_Q, I_Q, M_P, G, D, OMEGA = 1.5, 0.03, 0.5, 9.81, 0.2, 10.0
OFFSET, SCALE = [4.905, 4.905, 4.905, 4.905, 0.0], [0.01] * 5
X_REF, Z_REF, L_REF = 2.0, 6.0, 1.5


def physics(x, u):
    """PHYSICS.md, "Closed form": the derivative and the tension."""
    xq, zq, th, xqd, zqd, thd, l, phi, ld, phid = x
    t1, t2, t3, t4, ul = [o + s * v for o, s, v in zip(OFFSET, SCALE, u)]
    ttot = t1 + t2 + t3 + t4
    mu = M_Q * M_P / (M_Q + M_P)
    ldd = OMEGA * (ul - ld)
    q = M_P / (M_Q + M_P) * ttot * math.cos(phi - th) + mu * (l * phid ** 2 - ldd)
    xdd = (-ttot * math.sin(th) + q * math.sin(phi)) / M_Q
    zdd = (ttot * math.cos(th) - q * math.cos(phi)) / M_Q - G
    phidd = -(ttot * math.sin(phi - th) / M_Q + 2 * ld * phid) / l
    thdd = D * ((t3 + t4) - (t1 + t2)) / I_Q
    return [xqd, zqd, thd, xdd, zdd, thdd, ld, phid, ldd, phidd], q


def main():
    lines = {}
    with open(sys.argv[1]) as f:
        for line in f:
            if "=" in line and not line.startswith("#"):
                name, expr = line.split("=", 1)
                lines[name.strip()] = compile(expr.strip(), name, "eval")
    env = {"sin": math.sin, "cos": math.cos, "sqrt": math.sqrt, "__builtins__": {}}
    rng = random.Random(7)
    worst = 0.0
    for _ in range(2000):
        x = [rng.uniform(-5, 5), rng.uniform(0, 10), rng.uniform(-0.6, 0.6),
             rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-4, 4),
             rng.uniform(0.2, 5), rng.uniform(-1.2, 1.2), rng.uniform(-1, 1),
             rng.uniform(-3, 3)]
        u = [rng.uniform(-300, 300) for _ in range(5)]
        vals = dict(env)
        vals.update({"x%d" % (i + 1): v for i, v in enumerate(x)})
        vals.update({"u%d" % (j + 1): v for j, v in enumerate(u)})
        dx, q = physics(x, u)
        got = [eval(lines["dx%d" % (i + 1)], vals) for i in range(10)] + [eval(lines["Q"], vals)]
        want = dx + [q]
        for i, (a, b) in enumerate(zip(got, want)):
            err = abs(a - b) / (1.0 + abs(b))
            worst = max(worst, err)
            if err > 1e-9:
                print("FAIL %s: the text gives %.17g, PHYSICS.md %.17g at x=%s u=%s"
                      % ("dx%d" % (i + 1) if i < 10 else "Q", a, b, x, u))
                return 1
        inputs = [X_REF - x[0], Z_REF - x[1], x[2], x[3], x[4], x[5], L_REF - x[6], x[7],
                  x[8], x[9]]
        for j, v in enumerate(inputs):
            if eval(lines["in%d" % (j + 1)], vals) != v:
                print("FAIL in%d" % (j + 1))
                return 1
    print("ok   Python: dynamics.txt against PHYSICS.md at 2000 random points, worst %.2g" % worst)
    return 0


if __name__ == "__main__":
    sys.exit(main())
