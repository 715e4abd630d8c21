#!/usr/bin/python3
"""Write controllers/relu_bench.onnx: an untrained 10-64-64-5 ReLU MLP, the size of network
verify-net's target is set for (quadtether verify-net --config controllers/relu_bench.yaml ...,
BENCHMARKS.md "verify-net").

Its weights are PyTorch's default initialisation with a fixed seed, the last layer scaled by
0.2, so that wired to the rotors as relu_bench.yaml does (hover thrust plus the output in
newtons) the commanded thrusts stay near hover over a box of states: an instance with a
thrust requirement that holds, tight enough to need the splitting.

    /usr/bin/python3 python/tools/make_relu_bench.py     (needs torch and onnx; deterministic)
"""

import os

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "..", "controllers", "relu_bench.onnx")


def main():
    torch.manual_seed(20261219)
    net = torch.nn.Sequential(
        torch.nn.Linear(10, 64), torch.nn.ReLU(),
        torch.nn.Linear(64, 64), torch.nn.ReLU(),
        torch.nn.Linear(64, 5))
    with torch.no_grad():
        net[4].weight.mul_(0.2)
        net[4].bias.mul_(0.2)
    net.eval()
    torch.onnx.export(net, torch.zeros(1, 10), OUT, input_names=["x"], output_names=["y"],
                      dynamic_axes={"x": {0: "batch"}, "y": {0: "batch"}})
    print("wrote", os.path.normpath(OUT))


if __name__ == "__main__":
    main()
