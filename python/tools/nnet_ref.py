"""A small reference reader and evaluator for the .nnet format of sisl/NNet, in float64 numpy,
independent of quadtether's loader.

The format (sisl/NNet README): header lines starting with "//"; then the number of layers,
inputs, outputs and the widest layer; the layer sizes from the input to the output; an unused
flag; the inputs' minimums, maximums, means (one more for the outputs) and ranges (one more for
the outputs); then for each layer its weight rows (out x in) and its biases, one per line.
Evaluation as sisl/NNet's C++ and Julia code do it: each input is clipped to [min, max], then
(x - mean) / range; ReLU on every hidden layer, the output layer linear; each output is then
multiplied by the output range and the output mean added. (sisl/NNet's python/nnet.py
forgets to subtract the mean from a clipped input; the C++ and Julia readers agree on the
above.)
"""

import numpy as np


def read(path):
    """(weights, biases, mins, maxes, means, ranges) of the .nnet file at path; weights[k] is
    out x in. Lines are comma-separated with a trailing comma, as sisl/NNet writes them."""
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("//")]
    nums = [[float(v) for v in ln.strip().rstrip(",").split(",")] for ln in lines]
    nl, n_in, n_out, _ = [int(v) for v in nums[0]]
    sizes = [int(v) for v in nums[1]]
    if len(sizes) != nl + 1 or sizes[0] != n_in or sizes[-1] != n_out:
        raise ValueError("%s: inconsistent sizes" % path)
    mins, maxes, means, ranges = (np.array(v) for v in nums[3:7])
    if len(mins) != n_in or len(maxes) != n_in or len(means) != n_in + 1 or \
            len(ranges) != n_in + 1:
        raise ValueError("%s: normalisation lines of the wrong length" % path)
    k = 7
    ws, bs = [], []
    for layer in range(nl):
        rows = nums[k:k + sizes[layer + 1]]
        k += sizes[layer + 1]
        if any(len(r) != sizes[layer] for r in rows):
            raise ValueError("%s: layer %d: a weight row of the wrong length" % (path, layer))
        ws.append(np.array(rows))
        b = nums[k:k + sizes[layer + 1]]
        k += sizes[layer + 1]
        if any(len(r) != 1 for r in b):
            raise ValueError("%s: layer %d: a bias line of the wrong length" % (path, layer))
        bs.append(np.array([r[0] for r in b]))
    if k != len(nums):
        raise ValueError("%s: %d lines after the last layer" % (path, len(nums) - k))
    return ws, bs, mins, maxes, means, ranges


def evaluate(path, xs):
    """The outputs of the .nnet file at path for each row of xs (samples x inputs), float64."""
    ws, bs, mins, maxes, means, ranges = read(path)
    n = len(mins)
    out = []
    for x in np.asarray(xs, dtype=np.float64):
        v = (np.minimum(np.maximum(x, mins), maxes) - means[:n]) / ranges[:n]
        for k in range(len(ws)):
            v = ws[k] @ v + bs[k]
            if k < len(ws) - 1:
                v = np.maximum(v, 0.0)
        out.append(v * ranges[n] + means[n])
    return np.array(out)
