#!/usr/bin/python3
"""Write the reference outputs of the ARCH-COMP AINNCS controller files in tests/nn/archcomp/.

    /usr/bin/python3 python/tools/make_archcomp_ref.py

For each NAME.onnx (NAME.nnet) listed below it draws 50 inputs (a fixed seed per file, float32
numbers) uniformly in a box around the benchmark's operating region, evaluates the file with a
float64 numpy reference (python/tools/onnx_ref.py: the graph walked node by node, the stored
float32 weights widened exactly to double; python/tools/nnet_ref.py for .nnet), and writes
tests/nn/archcomp/NAME.csv:

    x0,...,x{n-1},y64_0,...,y64_{m-1}

one header line and one line per sample, numbers as Python's repr() (shortest round trip).
It also prints each file's operators and shapes (the table in tests/nn/archcomp/README.md).
Needs numpy and onnx only; it is deterministic.
"""

import os
import sys
import zlib

import numpy as np
import onnx

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nnet_ref  # noqa: E402
import onnx_ref  # noqa: E402

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DIR = os.path.join(ROOT, "tests", "nn", "archcomp")
NSAMPLES = 50

# NAME: (low, high) of each input, from the benchmark's specification (initial set and safe
# region), widened so the samples cross the ReLU kinks and saturate some sigmoid/tanh units
BOXES = {
    # ACC: [v_set, T_gap, v_ego, D_rel, v_rel]; v_set 30, T_gap 1.4 in the benchmark
    "controller_5_20": ([25.0, 1.0, 15.0, 0.0, -10.0], [35.0, 2.0, 40.0, 120.0, 10.0]),
    # TORA: the four states, inside the safe box [-2, 2]
    "controllerTora": ([-2.0] * 4, [2.0] * 4),
    # CartPole: cart position and speed, pole angle and rate, around upright
    "cartpole_model": ([-0.5, -1.0, -0.5, -1.0], [0.5, 1.0, 0.5, 1.0]),
    # QUAD: twelve states, the initial set [-0.4, 0.4] widened
    "quad_controller_3_64_torch": ([-1.0] * 12, [1.0] * 12),
    "quad_model": ([-1.0] * 12, [1.0] * 12),
    # single pendulum: angle and rate
    "controller_single_pendulum": ([-0.5, -1.0], [1.5, 1.0]),
    # VCAS (.nnet): [h, hdot_own, tau]; the file's input limits are [-8000, 8000], [-100, 100],
    # [0, 40]: the box reaches past them so the format's input clip acts on some samples
    "VertCAS_noResp_pra01_v9_20HU_200": ([-9000.0, -120.0, -5.0], [9000.0, 120.0, 45.0]),
}
NNET = {"VertCAS_noResp_pra01_v9_20HU_200"}


def fmt(v):
    return repr(float(v))


def main():
    for name in sorted(BOXES):
        # a seed of each file's own, so adding a file leaves the others' samples as they are
        rng = np.random.default_rng([20260916, zlib.crc32(name.encode())])
        lo, hi = (np.array(v) for v in BOXES[name])
        x = rng.uniform(lo, hi, size=(NSAMPLES, len(lo))).astype(np.float32).astype(np.float64)
        if name in NNET:
            path = os.path.join(DIR, name + ".nnet")
            y = nnet_ref.evaluate(path, x)
            _, _, mins, maxes, means, ranges = nnet_ref.read(path)
            clipped = int(np.sum(np.any((x < mins) | (x > maxes), axis=1)))
            lines = [".nnet: %d inputs, %d outputs, layers %s" % (
                x.shape[1], y.shape[1], [w.shape for w in nnet_ref.read(path)[0]]),
                "input min %s max %s" % (list(mins), list(maxes)),
                "mean %s range %s (the last for the outputs)" % (list(means), list(ranges)),
                "%d of %d samples have an input outside [min, max]" % (clipped, NSAMPLES)]
        else:
            path = os.path.join(DIR, name + ".onnx")
            m = onnx.load(path)
            y = onnx_ref.evaluate(m, x)
            lines = onnx_ref.summary(m)
        with open(os.path.join(DIR, name + ".csv"), "w") as f:
            head = ["x%d" % i for i in range(x.shape[1])] + \
                ["y64_%d" % j for j in range(y.shape[1])]
            f.write(",".join(head) + "\n")
            for a, b in zip(x, y):
                f.write(",".join(fmt(v) for v in list(a) + list(b)) + "\n")
        print("== %s (%d bytes): %d -> %d, |y| max %.3g" % (
            os.path.basename(path), os.path.getsize(path), x.shape[1], y.shape[1],
            float(np.max(np.abs(y)))))
        for line in lines:
            print("   " + line)


if __name__ == "__main__":
    main()
