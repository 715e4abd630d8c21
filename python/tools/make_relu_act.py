#!/usr/bin/python3
"""Write controllers/relu_act.onnx: an untrained 10-16-16-5 ReLU MLP that drives the actuators
(T1..T4 and u_l) directly, the example and test network of `quadtether export --format arch`
(a ReLU network, so the export writes its .nnet too).

Its weights are PyTorch's default initialisation with a fixed seed, the last layer scaled by
1e-2; wired by controllers/relu_act.yaml (hover thrust per rotor plus 0.01 N per unit of output)
it nudges the hover by millinewtons: a network to export and check, not a flight to watch.

    /usr/bin/python3 python/tools/make_relu_act.py     (needs torch and onnx; deterministic)
"""

import os

import onnx
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "..", "controllers", "relu_act.onnx")


def main():
    torch.manual_seed(20261219)
    net = torch.nn.Sequential(
        torch.nn.Linear(10, 16), torch.nn.ReLU(),
        torch.nn.Linear(16, 16), torch.nn.ReLU(),
        torch.nn.Linear(16, 5))
    with torch.no_grad():
        net[4].weight.mul_(1e-2)
        net[4].bias.mul_(1e-2)
    net.eval()
    torch.onnx.export(net, torch.zeros(1, 10), OUT, input_names=["x"], output_names=["y"],
                      opset_version=13)
    onnx.checker.check_model(onnx.load(OUT))
    print("wrote", os.path.normpath(OUT))


if __name__ == "__main__":
    main()
