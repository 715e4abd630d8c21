#!/usr/bin/python3
"""Write the benchmark networks, untrained 10-64-64-5 MLPs, one row of NETS each:

- controllers/mlp_bench.onnx, Tanh: the size of network quadtether bench's target is set for
  (quadtether bench --scenario ../controllers/mlp_bench.yaml); the last layer scaled by 1e-2,
  so that wired to the rotors with the small output scale of mlp_bench.yaml it nudges the
  hover thrust by millinewtons: the flight means nothing, only the cost of the network counts.
- controllers/relu_bench.onnx, ReLU: verify-net's benchmark (BENCHMARKS.md, "verify-net");
  the last layer scaled by 0.2, so that wired as relu_bench.yaml wires it (hover thrust plus
  the output in newtons) the thrusts stay near hover over a box of states, and a requirement
  close to their range needs the input splitting.

Their weights are PyTorch's default initialisation with a fixed seed each.

    /usr/bin/python3 python/tools/make_bench_mlp.py     (needs torch and onnx; deterministic)
"""

import os

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "..", "controllers")

# file, activation, seed, scale of the last layer
NETS = [
    ("mlp_bench.onnx", torch.nn.Tanh, 20261215, 1e-2),
    ("relu_bench.onnx", torch.nn.ReLU, 20261219, 0.2),
]


def main():
    for name, act, seed, last in NETS:
        torch.manual_seed(seed)
        net = torch.nn.Sequential(
            torch.nn.Linear(10, 64), act(),
            torch.nn.Linear(64, 64), act(),
            torch.nn.Linear(64, 5))
        with torch.no_grad():
            net[4].weight.mul_(last)
            net[4].bias.mul_(last)
        net.eval()
        out = os.path.join(OUT, name)
        torch.onnx.export(net, torch.zeros(1, 10), out, input_names=["x"], output_names=["y"],
                          dynamic_axes={"x": {0: "batch"}, "y": {0: "batch"}})
        print("wrote", os.path.normpath(out))


if __name__ == "__main__":
    main()
