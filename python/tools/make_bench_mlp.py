#!/usr/bin/python3
"""Write controllers/mlp_bench.onnx: an untrained 10-64-64-5 Tanh MLP, the size of network the
benchmark's target is set for (quadtether bench --scenario ../controllers/mlp_bench.yaml).

Its weights are PyTorch's default initialisation with a fixed seed, the last layer scaled by
1e-2, so that wired to the rotors with the small output scale of mlp_bench.yaml it nudges the
hover thrust by millinewtons: the flight means nothing, only the cost of the network counts.

    /usr/bin/python3 python/tools/make_bench_mlp.py     (needs torch and onnx; deterministic)
"""

import os

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "..", "controllers", "mlp_bench.onnx")


def main():
    torch.manual_seed(20261215)
    net = torch.nn.Sequential(
        torch.nn.Linear(10, 64), torch.nn.Tanh(),
        torch.nn.Linear(64, 64), torch.nn.Tanh(),
        torch.nn.Linear(64, 5))
    with torch.no_grad():
        net[4].weight.mul_(1e-2)
        net[4].bias.mul_(1e-2)
    net.eval()
    torch.onnx.export(net, torch.zeros(1, 10), OUT, input_names=["x"], output_names=["y"],
                      dynamic_axes={"x": {0: "batch"}, "y": {0: "batch"}})
    print("wrote", os.path.normpath(OUT))


if __name__ == "__main__":
    main()
