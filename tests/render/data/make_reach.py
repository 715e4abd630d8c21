#!/usr/bin/env python3
"""Write a stand-in for what `quadtether verify --out DIR` writes (DIR/reach.csv), for the
render --reach tests and for looking at frames: the boxes of one flight's telemetry (a
`quadtether run --csv` file) over each interval of time, widened by margins that grow with
time, as an enclosure of the flights from a box of initial states would. Not a sound
enclosure of anything: the drawing's test data only.

  make_reach.py RUN.csv OUT_DIR [--step 0.01] [--until T]
"""
import argparse
import csv
import os

COLS = ["t0", "t1", "x_q_lo", "x_q_hi", "z_q_lo", "z_q_hi", "x_p_lo", "x_p_hi",
        "z_p_lo", "z_p_hi", "phi_lo", "phi_hi", "q_lo", "q_hi"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run_csv")
    ap.add_argument("out_dir")
    ap.add_argument("--step", type=float, default=0.01)
    ap.add_argument("--until", type=float, default=None)
    a = ap.parse_args()
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(a.run_csv))]
    end = rows[-1]["t"] if a.until is None else min(a.until, rows[-1]["t"])
    nint = int(round(end / a.step))
    os.makedirs(a.out_dir, exist_ok=True)
    with open(os.path.join(a.out_dir, "reach.csv"), "w") as f:
        f.write("# quadtether reach v1\n")
        f.write(",".join(COLS) + "\n")
        i = 0
        for k in range(nint):
            t0, t1 = k * a.step, (k + 1) * a.step
            # the telemetry rows inside [t0, t1]
            while i < len(rows) and rows[i]["t"] < t0 - 1e-12:
                i += 1
            j = i
            inside = []
            while j < len(rows) and rows[j]["t"] <= t1 + 1e-12:
                inside.append(rows[j])
                j += 1
            mq = 0.01 + 0.02 * t1  # drone margin [m]
            mp = 0.02 + 0.05 * t1  # payload margin [m]

            def lohi(key, m):
                vals = [r[key] for r in inside]
                return min(vals) - m, max(vals) + m

            v = [t0, t1]
            v += lohi("x_q", mq) + lohi("z_q", 0.5 * mq)
            v += lohi("x_p", mp) + lohi("z_p", 0.4 * mp)
            v += lohi("phi", 0.01 + 0.01 * t1) + lohi("Q", 0.1 + 0.1 * t1)
            f.write(",".join("%.17g" % x for x in v) + "\n")


if __name__ == "__main__":
    main()
