#!/usr/bin/python3
"""Make the network parity test data in tests/nn/data/ with PyTorch, an implementation
independent of quadtether's loader and evaluator.

Run once from anywhere (needs torch, tested with 1.13, and onnx, tested with 1.12):
    /usr/bin/python3 python/tools/make_nn_parity.py
It is deterministic (fixed seeds; torch's CPU float32 kernels on one thread), and rewrites:

    tests/nn/data/mlp_tanh.onnx         10-32-32-5, Tanh hidden layers, linear output;
                                        exported with a symbolic batch dimension
    tests/nn/data/mlp_relu_norm.onnx    6-16-16-3, ReLU; forward computes (x - mean) / std
                                        with constant tensors first (Sub and Div nodes)
    tests/nn/data/mlp_relu_norm.nnet    the same network as .nnet (mean/std in the file's
                                        means/ranges); it shares mlp_relu_norm.csv
    tests/nn/data/mlp_sigmoid.onnx      4-8-2, Sigmoid hidden layer
    tests/nn/data/mlp_leaky_clip.onnx   3-16-16-2, LeakyRelu (alpha 0.125), a final
                                        torch.clamp(-0.75, 0.75) exported as Clip
    tests/nn/data/NAME.csv              inputs and outputs for each network

and, for the shipped networks of issue 14's reachability cases (controllers/, not rewritten
here: make_pd_outer.py and examples/train_reach_b.py write them), only their CSVs:

    tests/nn/data/reach_a.csv           controllers/reach_a.onnx against a torch Linear and
    tests/nn/data/reach_c.csv           clamp with the issue's gains written out here
                                        (reach_c: both phi gains' signs flipped)
    tests/nn/data/reach_b.csv           controllers/reach_b.onnx against torch running the
                                        file's Gemm and Tanh nodes from its float64 weights

    /usr/bin/python3 python/tools/make_nn_parity.py --only test      the first group only
    /usr/bin/python3 python/tools/make_nn_parity.py --only shipped   the reach_* CSVs only

(torch's float32 kernels may round the last bit differently on another machine, so rewrite
only the group whose networks changed).

CSV layout (one header line, then one line per sample, no blank lines, no spaces):
    x0,...,x{n-1},y0,...,y{m-1},y64_0,...,y64_{m-1}
  x     the network input; every value is a float32 number (what torch was given)
  y     torch's output computed in float32, as torch runs the exported module
  y64   torch's output of the same module in float64: the float32 weights cast to double,
        which is what quadtether's evaluator computes (stored weights, double sums)
The reach_* networks have float64 weights, so their CSVs have x and y64 columns only, and
their inputs are doubles.
Every number is Python's repr() of the double (the shortest string that reads back to the
same double), so a strict strtod reads back exactly what was written.

Before writing, the script checks that a float64 numpy forward pass from the ONNX file's own
initializers (python/tools/onnx_ref.py, walking the graph) and from the .nnet file as written
(python/tools/nnet_ref.py) both agree with torch's float64 outputs to 1e-12: the data are
self-consistent, and a C evaluator that is right can match y64 to about 1e-13 and y to about
1e-6.
"""

import argparse
import copy
import os
import sys
import zlib

import numpy as np
import onnx
import torch
from torch import nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nnet_ref  # noqa: E402
import onnx_ref  # noqa: E402

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
OUT = os.path.join(ROOT, "tests", "nn", "data")
NSAMPLES = 300


class Mlp(nn.Module):
    """Dense layers with one activation between them; optional constant input normalisation
    and an optional final clamp."""

    def __init__(self, sizes, act, mean=None, std=None, clamp=None):
        super().__init__()
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))
        self.act = act
        self.clamp = clamp
        if mean is not None:
            # buffers: constants of the module, written by the exporter as initializers
            self.register_buffer("mean", torch.tensor(mean, dtype=torch.float32))
            self.register_buffer("std", torch.tensor(std, dtype=torch.float32))
        else:
            self.mean = None

    def forward(self, x):
        if self.mean is not None:
            x = (x - self.mean) / self.std
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i < len(self.layers) - 1:
                x = self.act(x)
        if self.clamp is not None:
            x = torch.clamp(x, self.clamp[0], self.clamp[1])
        return x


def fmt(v):
    return repr(float(v))


def write_csv(path, x, y32, y64):
    """y32 None: the x and y64 columns only."""
    n, m = x.shape[1], y64.shape[1]
    head = ["x%d" % i for i in range(n)] + \
        ([] if y32 is None else ["y%d" % j for j in range(m)]) + ["y64_%d" % j for j in range(m)]
    with open(path, "w") as f:
        f.write(",".join(head) + "\n")
        for k, (a, c) in enumerate(zip(x, y64)):
            b = [] if y32 is None else list(y32[k])
            f.write(",".join(fmt(v) for v in list(a) + b + list(c)) + "\n")


def write_nnet(path, weights, biases, input_mins, input_maxes, means, ranges, header):
    """Write a .nnet file as sisl/NNet's utils/writeNNet.py does (the same lines, the same
    trailing commas), except that every weight and bias is written with repr() instead of
    "%.5e", so the file holds the float32 weights exactly. weights[k] is out x in."""
    with open(path, "w") as f:
        f.write("// Neural Network File Format\n")
        for line in header:
            f.write("// " + line + "\n")
        num_layers = len(weights)
        input_size = weights[0].shape[1]
        output_size = len(biases[-1])
        max_layer = max(input_size, max(len(b) for b in biases))
        f.write("%d,%d,%d,%d,\n" % (num_layers, input_size, output_size, max_layer))
        f.write("%d," % input_size + ",".join(str(len(b)) for b in biases) + ",\n")
        f.write("0,\n")  # the unused flag
        f.write(",".join(fmt(v) for v in input_mins) + ",\n")
        f.write(",".join(fmt(v) for v in input_maxes) + ",\n")
        f.write(",".join(fmt(v) for v in means) + ",\n")
        f.write(",".join(fmt(v) for v in ranges) + ",\n")
        for w, b in zip(weights, biases):
            for i in range(w.shape[0]):
                f.write(",".join(fmt(w[i, j]) for j in range(w.shape[1])) + ",\n")
            for i in range(len(b)):
                f.write(fmt(b[i]) + ",\n")


def torch_outputs(model, x32):
    with torch.no_grad():
        y32 = model(torch.from_numpy(x32)).numpy().astype(np.float64)
        m64 = copy.deepcopy(model).double()
        y64 = m64(torch.from_numpy(x32.astype(np.float64))).numpy()
    return y32, y64


def export(model, n_in, path, dynamic):
    dummy = torch.zeros(1, n_in)
    kw = {}
    if dynamic:
        kw["dynamic_axes"] = {"x": {0: "batch"}, "y": {0: "batch"}}
    torch.onnx.export(model, dummy, path, input_names=["x"], output_names=["y"], **kw)


def check(name, got, want, what):
    err = float(np.max(np.abs(got - want)))
    print("  %-16s %-28s max |diff| %.3g" % (name, what, err))
    if not err <= 1e-12:
        sys.exit("%s: %s differs from torch float64 by %g (> 1e-12)" % (name, what, err))


def make(name, model, x32, dynamic=False, nnet=None):
    """Export model, compute torch's outputs on the float32 inputs x32 (samples x inputs),
    check them against the numpy passes, and write NAME.onnx (NAME.nnet) and NAME.csv."""
    model.eval()
    onnx_path = os.path.join(OUT, name + ".onnx")
    export(model, x32.shape[1], onnx_path, dynamic)
    y32, y64 = torch_outputs(model, x32)
    m = onnx.load(onnx_path)
    onnx.checker.check_model(m)
    check(name, onnx_ref.evaluate(m, x32.astype(np.float64)), y64, "numpy from ONNX vs torch64")
    if nnet is not None:
        nnet_path = os.path.join(OUT, name + ".nnet")
        nnet(nnet_path)
        check(name, nnet_ref.evaluate(nnet_path, x32.astype(np.float64)), y64,
              "numpy from .nnet vs torch64")
    write_csv(os.path.join(OUT, name + ".csv"), x32, y32, y64)
    ops = sorted({n.op_type for n in m.graph.node})
    print("  %-16s ops %s, opset %d, float32 vs float64 max |diff| %.3g, |y| max %.3g" % (
        name, ops, m.opset_import[0].version, float(np.max(np.abs(y32 - y64))),
        float(np.max(np.abs(y64)))))
    return ops


def uniform32(rng, lo, hi, n_in):
    return rng.uniform(lo, hi, size=(NSAMPLES, n_in)).astype(np.float32)


class PdOuter(nn.Module):
    """theta_ref = clamp(w . [e_x, xdot_q, phi, phidot], -tilt, tilt), float64."""

    def __init__(self, w, tilt):
        super().__init__()
        self.w = torch.tensor(w, dtype=torch.float64)
        self.tilt = tilt

    def forward(self, x):
        return torch.clamp(x @ self.w.reshape(-1, 1), -self.tilt, self.tilt)


class OnnxGemmTanh(nn.Module):
    """A file's chain of Gemm (transB = 1, alpha = beta = 1) and Tanh nodes as torch float64
    Linear layers and torch.tanh, from its initializers (read with onnx, not quadtether)."""

    def __init__(self, m):
        super().__init__()
        init = {t.name: onnx.numpy_helper.to_array(t) for t in m.graph.initializer}
        self.ops = []
        for node in m.graph.node:
            if node.op_type == "Tanh":
                self.ops.append(torch.tanh)
                continue
            a = {x.name: onnx.helper.get_attribute_value(x) for x in node.attribute}
            if node.op_type != "Gemm" or a.get("transB") != 1 or a.get("alpha", 1.0) != 1.0 \
                    or a.get("beta", 1.0) != 1.0:
                sys.exit("%s: node %s is not a Gemm (transB 1) or Tanh" % (m.graph.name, node.name))
            lin = nn.Linear(1, 1).double()
            lin.weight = nn.Parameter(torch.from_numpy(init[node.input[1]].astype(np.float64)))
            lin.bias = nn.Parameter(torch.from_numpy(init[node.input[2]].astype(np.float64)))
            self.add_module("layer%d" % len(self.ops), lin)
            self.ops.append(lin)

    def forward(self, x):
        for op in self.ops:
            x = op(x)
        return x


# issue 14's case A outer loop: theta_ref = clip(-0.25 e_x + 0.375 xdot_q - phi - 0.5 phidot,
# -0.375, 0.375); case C flips the signs of both phi gains
REACH_A_W = [-0.25, 0.375, -1.0, -0.5]
REACH_C_W = [-0.25, 0.375, 1.0, 0.5]
REACH_TILT = 0.375


def make_shipped(name, model, lo, hi):
    """controllers/NAME.onnx against the float64 torch module model on NSAMPLES double inputs
    uniform in [lo, hi] (a seed of the file's own): write NAME.csv with x and y64 columns."""
    rng = np.random.default_rng([20261220, zlib.crc32(name.encode())])
    x = rng.uniform(lo, hi, size=(NSAMPLES, len(lo)))
    with torch.no_grad():
        y64 = model(torch.from_numpy(x)).numpy()
    m = onnx.load(os.path.join(ROOT, "controllers", name + ".onnx"))
    onnx.checker.check_model(m)
    check(name, onnx_ref.evaluate(m, x), y64, "numpy from ONNX vs torch64")
    write_csv(os.path.join(OUT, name + ".csv"), x, None, y64)
    ops = sorted({n.op_type for n in m.graph.node})
    print("  %-16s ops %s, opset %d, |y| max %.3g" % (name, ops, m.opset_import[0].version,
                                                    float(np.max(np.abs(y64)))))
    return y64


def shipped():
    # the signals around where the cases fly and past it, so that the clamp acts on about a
    # third of the samples
    lo, hi = [-0.6, -0.6, -0.3, -1.0], [0.6, 0.6, 0.3, 1.0]
    for name, w in (("reach_a", REACH_A_W), ("reach_c", REACH_C_W)):
        y = make_shipped(name, PdOuter(w, REACH_TILT), lo, hi)
        n = int(np.sum(np.abs(y) >= REACH_TILT))
        if not 0 < n < NSAMPLES:
            sys.exit("%s: the clamp acts on %d of %d samples" % (name, n, NSAMPLES))
        print("  %-16s the tilt limit acts on %d of %d samples" % (name, n, NSAMPLES))
    # reach_b's network inputs (signals / controller.nn.input_scale): its training box
    # [-1, 1]^4 and past it
    m = onnx.load(os.path.join(ROOT, "controllers", "reach_b.onnx"))
    make_shipped("reach_b", OnnxGemmTanh(m), [-1.5] * 4, [1.5] * 4)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", choices=["test", "shipped"],
                    help="rewrite only the test networks' files or only the reach_* CSVs")
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    if a.only != "shipped":
        test_networks()
    if a.only != "test":
        shipped()


def test_networks():
    torch.manual_seed(20260915)
    torch.set_num_threads(1)
    rng = np.random.default_rng(20260915)

    # (a) the controller shape of the issue, smaller: 10-32-32-5 tanh
    make("mlp_tanh", Mlp([10, 32, 32, 5], torch.tanh), uniform32(rng, -2.0, 2.0, 10),
         dynamic=True)

    # (b) ReLU with input normalisation (Sub and Div nodes); inputs drawn around the mean
    mean = [0.5, -1.0, 2.0, 0.0, 0.25, -0.5]
    std = [2.0, 0.5, 3.0, 1.5, 0.75, 4.0]
    relu = Mlp([6, 16, 16, 3], torch.relu, mean=mean, std=std)

    def relu_nnet(path):
        w = [l.weight.detach().numpy().astype(np.float64) for l in relu.layers]
        b = [l.bias.detach().numpy().astype(np.float64) for l in relu.layers]
        # the file's mean/range are the module's mean/std (float32 values, written exactly);
        # the output's mean 0 and range 1 leave the outputs as they are. The input min/max of
        # +-1e6 are far outside the test inputs (within mean +- 3 std, at most 14 here), so
        # the format's clip never acts on them and the .nnet computes exactly (x - mean) / std.
        means = [float(np.float32(v)) for v in mean] + [0.0]
        ranges = [float(np.float32(v)) for v in std] + [1.0]
        write_nnet(path, w, b, [-1e6] * 6, [1e6] * 6, means, ranges, [
            "quadtether parity test network: mlp_relu_norm.onnx as .nnet (6-16-16-3, ReLU)",
            "written by python/tools/make_nn_parity.py; weights are float32 values, exact"])
    # inputs inside mean +- 3 std of each input
    u = rng.uniform(-3.0, 3.0, size=(NSAMPLES, 6))
    x_b = (np.array(mean) + u * np.array(std)).astype(np.float32)
    ops = make("mlp_relu_norm", relu, x_b, nnet=relu_nnet)
    if "Sub" not in ops or "Div" not in ops:
        sys.exit("mlp_relu_norm: the export has no Sub and Div nodes (%s)" % ops)

    # (c) sigmoid
    make("mlp_sigmoid", Mlp([4, 8, 2], torch.sigmoid), uniform32(rng, -3.0, 3.0, 4))

    # (d) LeakyRelu and a final Clip; alpha and the bounds are exact in float32, so the
    # float32 attributes of the ONNX file equal the float64 module's constants. The output
    # layer is scaled up so that the clamp acts on a good share of the samples.
    leaky = Mlp([3, 16, 16, 2], nn.LeakyReLU(0.125), clamp=(-0.75, 0.75))
    with torch.no_grad():
        leaky.layers[-1].weight.mul_(4.0)
    ops = make("mlp_leaky_clip", leaky, uniform32(rng, -2.0, 2.0, 3))
    if "Clip" not in ops:
        sys.exit("mlp_leaky_clip: the export has no Clip node (%s)" % ops)


if __name__ == "__main__":
    main()
