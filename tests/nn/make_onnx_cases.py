#!/usr/bin/python3
"""Write the small ONNX networks the loader's tests read (tests/nn/cases/*.onnx), each built
node by node with onnx.helper, and for each good one NAME.expect: a few random inputs and the
outputs numpy computes from the same weights (an evaluation independent of the C loader).

Run from anywhere with Debian's python3 (numpy and onnx): /usr/bin/python3 make_onnx_cases.py
The err_*.onnx files are networks the loader must refuse; test_load.c holds their messages.
"""
import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "cases")
rng = np.random.default_rng(20261215)


def f32(*shape, scale=1.0):
    return (rng.standard_normal(shape) * scale).astype(np.float32)


def init(name, arr):
    return numpy_helper.from_array(np.asarray(arr), name)


def vi(name, shape, elem=TensorProto.FLOAT):
    return helper.make_tensor_value_info(name, elem, shape)


def save(name, nodes, inputs, outputs, inits, opset=13, ir=8, extra_inputs=()):
    graph = helper.make_graph(nodes, name, list(inputs) + list(extra_inputs), outputs, inits)
    model = helper.make_model(graph, producer_name="make_onnx_cases", producer_version="1",
                              opset_imports=[helper.make_opsetid("", opset)])
    model.ir_version = ir
    path = os.path.join(OUT, name + ".onnx")
    with open(path, "wb") as f:
        f.write(model.SerializeToString())
    return path


def expect(name, fn, n_in, rows=4, lo=-2.0, hi=2.0):
    xs = rng.uniform(lo, hi, size=(rows, n_in))
    with open(os.path.join(OUT, name + ".expect"), "w") as f:
        f.write("# %s: %d inputs, then the outputs numpy computes\n" % (name, n_in))
        for x in xs:
            y = np.atleast_1d(np.asarray(fn(x.astype(np.float64)), dtype=np.float64)).ravel()
            f.write(" ".join("%.17g" % v for v in list(x) + list(y)) + "\n")


def d(a):
    return np.asarray(a, dtype=np.float64)


sigmoid = lambda v: 1.0 / (1.0 + np.exp(-v))
leaky = lambda v, a: np.where(v >= 0, v, a * v)


def gemm_tanh():
    # Gemm with transB=1, then Tanh, then Gemm with alpha, beta and transB=0; symbolic batch
    w1, b1 = f32(5, 3), f32(5)
    w2, b2 = f32(5, 2), f32(1, 2)
    nodes = [
        helper.make_node("Gemm", ["x", "W1", "B1"], ["h"], name="Gemm_0", transB=1),
        helper.make_node("Tanh", ["h"], ["t"], name="Tanh_1"),
        helper.make_node("Gemm", ["t", "W2", "B2"], ["y"], name="Gemm_2", alpha=0.5, beta=2.0),
    ]
    save("gemm_tanh", nodes, [vi("x", ["batch", 3])], [vi("y", ["batch", 2])],
         [init("W1", w1), init("B1", b1), init("W2", w2), init("B2", b2)])
    expect("gemm_tanh", lambda x: 0.5 * (np.tanh(d(w1) @ x + d(b1)) @ d(w2)) + 2.0 * d(b2), 3)


def matmul_add_relu():
    # MatMul then Add of a constant (fused into the bias), Relu; the nodes listed out of order
    w1, b1, w2, b2 = f32(4, 6), f32(6), f32(6, 2), f32(2)
    nodes = [
        helper.make_node("Add", ["m2", "B2"], ["y"], name="Add_3"),
        helper.make_node("MatMul", ["x", "W1"], ["m1"], name="MatMul_0"),
        helper.make_node("Relu", ["a1"], ["r1"], name="Relu_2"),
        helper.make_node("Add", ["B1", "m1"], ["a1"], name="Add_1"),
        helper.make_node("MatMul", ["r1", "W2"], ["m2"], name="MatMul_2"),
    ]
    save("matmul_add_relu", nodes, [vi("x", [1, 4])], [vi("y", [1, 2])],
         [init("W1", w1), init("B1", b1), init("W2", w2), init("B2", b2)], opset=17)
    expect("matmul_add_relu",
           lambda x: np.maximum(x @ d(w1) + d(b1), 0) @ d(w2) + d(b2), 4)


def normalise_sigmoid():
    # input normalisation as Sub and Div nodes, Sub(c, x), Mul, Add(c, x), Sigmoid; input [3]
    mean, std = f32(3), (np.abs(f32(3)) + 0.5).astype(np.float32)
    w, c2, k = f32(2, 3), f32(2), np.float32(1.5)
    nodes = [
        helper.make_node("Sub", ["x", "mean"], ["s"], name="Sub_0"),
        helper.make_node("Div", ["s", "std"], ["n"], name="Div_1"),
        helper.make_node("MatMul", ["W", "n"], ["m"], name="MatMul_2"),
        helper.make_node("Sub", ["c2", "m"], ["s2"], name="Sub_3"),
        helper.make_node("Mul", ["s2", "k"], ["p"], name="Mul_4"),
        helper.make_node("Sigmoid", ["p"], ["g"], name="Sigmoid_5"),
        helper.make_node("Add", ["k", "g"], ["y"], name="Add_6"),
    ]
    save("normalise_sigmoid", nodes, [vi("x", [3])], [vi("y", [2])],
         [init("mean", mean), init("std", std), init("W", w), init("c2", c2),
          init("k", np.array(k))], opset=9, ir=4)
    expect("normalise_sigmoid",
           lambda x: d(k) + sigmoid((d(c2) - d(w) @ ((x - d(mean)) / d(std))) * d(k)), 3)


def clip6_ir3():
    # opset 6: Clip's bounds are attributes; IR 3 lists the initializers among the inputs;
    # LeakyRelu with its default alpha and with alpha 0.2
    w, b = f32(3, 2), f32(3)
    nodes = [
        helper.make_node("Gemm", ["x", "W", "B"], ["g"], name="Gemm_0", transB=1),
        helper.make_node("LeakyRelu", ["g"], ["l"], name="LeakyRelu_1"),
        helper.make_node("LeakyRelu", ["l"], ["l2"], name="LeakyRelu_2", alpha=0.2),
        helper.make_node("Clip", ["l2"], ["y"], name="Clip_3", min=-0.01, max=0.5),
    ]
    save("clip6_ir3", nodes, [vi("x", [1, 2])], [vi("y", [1, 3])],
         [init("W", w), init("B", b)], opset=6, ir=3,
         extra_inputs=[vi("W", [3, 2]), vi("B", [3])])
    lo, hi = np.float32(-0.01), np.float32(0.5)
    expect("clip6_ir3", lambda x: np.clip(leaky(leaky(d(w) @ x + d(b), np.float32(0.01)), np.float32(0.2)),
                                          d(lo), d(hi)), 2)


def clip11():
    # opset 11 on: Clip's bounds are inputs (Constant nodes), empty names skip one
    lo = helper.make_tensor("lo_t", TensorProto.FLOAT, [], [-0.25])
    hi = helper.make_tensor("hi_t", TensorProto.FLOAT, [], [0.75])
    nodes = [
        helper.make_node("Constant", [], ["lo"], name="Constant_0", value=lo),
        helper.make_node("Constant", [], ["hi"], name="Constant_1", value=hi),
        helper.make_node("Clip", ["x", "lo", "hi"], ["c1"], name="Clip_2"),
        helper.make_node("Tanh", ["c1"], ["t"], name="Tanh_3"),
        helper.make_node("Clip", ["t", "", "hi"], ["c2"], name="Clip_4"),
        helper.make_node("Clip", ["c2", "lo"], ["y"], name="Clip_5"),
    ]
    save("clip11", nodes, [vi("x", [1, 4])], [vi("y", [1, 4])], [], opset=11, ir=6)
    expect("clip11", lambda x: np.clip(np.tanh(np.clip(x, -0.25, 0.75)), -0.25, 0.75), 4)


def conv_matlab():
    # MATLAB-style: input [1,1,1,N], Conv whose kernel spans it, then a 1x1 Conv on the 1x1
    # image, Flatten, Reshape by a Constant shape, Identity
    n, m, k = 5, 4, 3
    w1, b1, w2 = f32(m, 1, 1, n), f32(m), f32(k, m, 1, 1)
    shape = helper.make_tensor("shape_t", TensorProto.INT64, [2], [1, -1])
    nodes = [
        helper.make_node("Conv", ["x", "W1", "B1"], ["c1"], name="fc_1", kernel_shape=[1, n],
                         pads=[0, 0, 0, 0], strides=[1, 1], dilations=[1, 1], group=1),
        helper.make_node("Relu", ["c1"], ["r1"], name="relu_1"),
        helper.make_node("Conv", ["r1", "W2"], ["c2"], name="fc_2", kernel_shape=[1, 1]),
        helper.make_node("Flatten", ["c2"], ["f"], name="flatten"),
        helper.make_node("Constant", [], ["shape"], name="shape_c", value=shape),
        helper.make_node("Reshape", ["f", "shape"], ["r"], name="reshape"),
        helper.make_node("Identity", ["r"], ["y"], name="out"),
    ]
    save("conv_matlab", nodes, [vi("x", [1, 1, 1, n])], [vi("y", [1, k])],
         [init("W1", w1), init("B1", b1), init("W2", w2)], opset=9, ir=4)
    expect("conv_matlab",
           lambda x: d(w2).reshape(k, m) @ np.maximum(d(w1).reshape(m, n) @ x + d(b1), 0), n)


def matlab_gemm():
    # as MATLAB's exporter writes at IR 3, opset 6: an image input [1,1,1,N], its average image
    # subtracted (with opset 6's broadcast attribute), then Gemm on the image taken flat
    n = 4
    avg, w1, b1, w2, b2 = f32(1, 1, 1, n), f32(6, n), f32(6), f32(1, 6), f32(1)
    nodes = [
        helper.make_node("Sub", ["input", "avg"], ["s"], name="input_Sub", broadcast=1),
        helper.make_node("Gemm", ["s", "W1", "B1"], ["g1"], name="Operation_1", alpha=1.0,
                         beta=1.0, broadcast=1, transA=0, transB=1),
        helper.make_node("Relu", ["g1"], ["r1"], name="relu_1"),
        helper.make_node("Gemm", ["r1", "W2", "B2"], ["y"], name="linear_2", broadcast=1,
                         transB=1),
    ]
    inits = [init("avg", avg), init("W1", w1), init("B1", b1), init("W2", w2), init("B2", b2)]
    save("matlab_gemm", nodes, [vi("input", [1, 1, 1, n])], [vi("y", [1, 1])], inits, opset=6,
         ir=3, extra_inputs=[vi(t.name, list(t.dims)) for t in inits])
    expect("matlab_gemm",
           lambda x: d(w2) @ np.maximum(d(w1) @ (x - d(avg).ravel()) + d(b1), 0) + d(b2), n)


def conv_image():
    # an image input [1,C,H,W] and a kernel spanning it (Conv as dense), a per-channel Add
    w, b = f32(3, 2, 2, 2), f32(3, 1, 1)
    nodes = [
        helper.make_node("Conv", ["x", "W"], ["c"], name="conv", auto_pad="VALID"),
        helper.make_node("Add", ["c", "B"], ["y"], name="bias"),
    ]
    save("conv_image", nodes, [vi("x", ["N", 2, 2, 2])], [vi("y", ["N", 3, 1, 1])],
         [init("W", w), init("B", b)])
    expect("conv_image", lambda x: d(w).reshape(3, 8) @ x + d(b).ravel(), 8)


def float64_raw():
    # double initializers in raw_data and a double input
    w, b = rng.standard_normal((2, 3)), rng.standard_normal(2)
    nodes = [helper.make_node("Gemm", ["x", "W", "B"], ["g"], name="Gemm_0", transB=1),
             helper.make_node("Tanh", ["g"], ["y"], name="Tanh_1")]
    save("float64_raw", nodes, [vi("x", [1, 3], TensorProto.DOUBLE)],
         [vi("y", [1, 2], TensorProto.DOUBLE)], [init("W", w), init("B", b)])
    expect("float64_raw", lambda x: np.tanh(w @ x + b), 3)


def typed_data():
    # weights in the typed fields: float_data (IR 3, initializers among the inputs) and
    # double_data
    w, b = f32(2, 2), f32(2)
    tw = helper.make_tensor("W", TensorProto.FLOAT, [2, 2], w.ravel().tolist(), raw=False)
    tb = helper.make_tensor("B", TensorProto.FLOAT, [2], b.tolist(), raw=False)
    nodes = [helper.make_node("MatMul", ["x", "W"], ["m"], name="MatMul_0"),
             helper.make_node("Add", ["m", "B"], ["y"], name="Add_1")]
    save("typed_float", nodes, [vi("x", ["b", 2])], [vi("y", ["b", 2])], [tw, tb], opset=7, ir=3,
         extra_inputs=[vi("W", [2, 2]), vi("B", [2])])
    expect("typed_float", lambda x: x @ d(w) + d(b), 2)
    wd, bd = rng.standard_normal((2, 2)), rng.standard_normal(2)
    tw = helper.make_tensor("W", TensorProto.DOUBLE, [2, 2], wd.ravel().tolist(), raw=False)
    tb = helper.make_tensor("B", TensorProto.DOUBLE, [2], bd.tolist(), raw=False)
    save("typed_double", nodes, [vi("x", [1, 2], TensorProto.DOUBLE)],
         [vi("y", [1, 2], TensorProto.DOUBLE)], [tw, tb], opset=7, ir=3,
         extra_inputs=[vi("W", [2, 2], TensorProto.DOUBLE), vi("B", [2], TensorProto.DOUBLE)])
    expect("typed_double", lambda x: x @ wd + bd, 2)


def errors():
    w = f32(2, 2)
    x, y = [vi("x", [1, 2])], [vi("y", [1, 2])]
    save("err_softmax", [helper.make_node("Gemm", ["x", "W"], ["g"], name="Gemm_0"),
                         helper.make_node("Tanh", ["g"], ["t"], name="Tanh_1"),
                         helper.make_node("Softmax", ["t"], ["y"], name="Softmax_3")],
         x, y, [init("W", w)])
    save("err_branch", [helper.make_node("Relu", ["x"], ["a"], name="A"),
                        helper.make_node("Tanh", ["x"], ["b"], name="B"),
                        helper.make_node("Sub", ["a", "b"], ["y"], name="C")], x, y, [])
    save("err_two_dynamic", [helper.make_node("Mul", ["x", "x"], ["y"], name="square")], x, y, [])
    save("err_div_cx", [helper.make_node("Div", ["k", "x"], ["y"], name="recip")], x, y,
         [init("k", np.float32(1.0))])
    save("err_opset", [helper.make_node("Relu", ["x"], ["y"], name="r")], x, y, [], opset=18)
    save("err_opset5", [helper.make_node("Relu", ["x"], ["y"], name="r")], x, y, [], opset=5)
    save("err_ir9", [helper.make_node("Relu", ["x"], ["y"], name="r")], x, y, [], ir=9)
    wn = w.copy()
    wn[1, 0] = np.nan
    save("err_nan", [helper.make_node("Gemm", ["x", "W"], ["y"], name="Gemm_0")], x, y,
         [init("W", wn)])
    save("err_two_inputs", [helper.make_node("Relu", ["x"], ["y"], name="r")],
         x + [vi("z", [1, 2])], y, [])
    save("err_undefined", [helper.make_node("Add", ["x", "ghost"], ["y"], name="add")], x, y, [])
    save("err_cycle", [helper.make_node("Add", ["x", "b"], ["a"], name="first"),
                       helper.make_node("Relu", ["a"], ["b"], name="second"),
                       helper.make_node("Identity", ["b"], ["y"], name="out")], x, y, [])
    save("err_conv_not_dense", [helper.make_node("Conv", ["x", "W"], ["y"], name="conv")],
         [vi("x", [1, 1, 2, 2])], [vi("y", [1, 1, 2, 2])], [init("W", f32(1, 1, 1, 1))])
    save("err_constant_only", [helper.make_node("Relu", ["x"], ["y"], name="r"),
                               helper.make_node("Tanh", ["W"], ["z"], name="lonely")],
         x, y, [init("W", w)])
    # the first half of a good file, and a text file
    with open(os.path.join(OUT, "gemm_tanh.onnx"), "rb") as f:
        good = f.read()
    with open(os.path.join(OUT, "err_truncated.onnx"), "wb") as f:
        f.write(good[: len(good) // 2])
    with open(os.path.join(OUT, "err_not_onnx.onnx"), "wb") as f:
        f.write(b"this is not a network\n")


def more_errors():
    x, y = [vi("x", [1, 2])], [vi("y", [1, 2])]
    w = init("W", f32(2, 2))
    save("err_transa", [helper.make_node("Gemm", ["x", "W"], ["y"], name="g", transA=1)], x, y,
         [w])
    save("err_domain", [helper.make_node("FusedGemm", ["x", "W"], ["y"], name="f",
                                         domain="com.microsoft")], x, y, [w])
    save("err_batch", [helper.make_node("Relu", ["x"], ["y"], name="r")], [vi("x", [2, 2])], y,
         [])
    save("err_symbolic", [helper.make_node("Relu", ["x"], ["y"], name="r")],
         [vi("x", ["batch", "n"])], y, [])
    save("err_div_zero", [helper.make_node("Div", ["x", "k"], ["y"], name="d")], x, y,
         [init("k", np.array([1.0, 0.0], dtype=np.float32))])
    save("err_reshape", [helper.make_node("Reshape", ["x", "s"], ["y"], name="r")], x, y,
         [init("s", np.array([1, 3], dtype=np.int64))])
    save("err_output", [helper.make_node("Relu", ["x"], ["r"], name="r")], x,
         [vi("W", [2, 2])], [w])
    ext = TensorProto(name="W", data_type=TensorProto.FLOAT, dims=[2, 2],
                      data_location=TensorProto.EXTERNAL)
    ext.external_data.add(key="location", value="weights.bin")
    save("err_external", [helper.make_node("Gemm", ["x", "W"], ["y"], name="g")], x, y, [ext])
    save("err_float16", [helper.make_node("Mul", ["x", "k"], ["y"], name="m")], x, y,
         [init("k", np.array([1.0, 2.0], dtype=np.float16))])
    save("err_conv_group", [helper.make_node("Conv", ["x", "W"], ["y"], name="c", group=2)],
         [vi("x", [1, 2, 1, 1])], [vi("y", [1, 2, 1, 1])], [init("W", f32(2, 1, 1, 1))])
    save("err_wide", [helper.make_node("MatMul", ["x", "W"], ["y"], name="m")], x,
         [vi("y", [1, 2000])], [init("W", np.zeros((2, 2000), dtype=np.float32))])


def bn_dropout():
    # what torch writes for an eval-mode BatchNorm1d with equal statistics: Identity nodes that
    # give an initializer a second name; then Dropout with its ratio and a false training_mode
    w, b = f32(3, 2), f32(3)
    scale, bias = f32(3), f32(3)
    mean, var = scale.copy(), (np.abs(f32(3)) + 0.1).astype(np.float32)
    nodes = [
        helper.make_node("Identity", ["scale"], ["running_mean"], name="Identity_0"),
        helper.make_node("Gemm", ["x", "W", "B"], ["g"], name="Gemm_1", transB=1),
        helper.make_node("BatchNormalization", ["g", "scale", "bias", "running_mean", "var"],
                         ["n"], name="BatchNorm_2", epsilon=1e-3),
        helper.make_node("Constant", [], ["train"], name="Constant_3",
                         value=helper.make_tensor("t", TensorProto.BOOL, [], [False])),
        helper.make_node("Dropout", ["n", "ratio", "train"], ["dr", "mask"], name="Dropout_4"),
        helper.make_node("Relu", ["dr"], ["y"], name="Relu_5"),
    ]
    save("bn_dropout", nodes, [vi("x", ["N", 2])], [vi("y", ["N", 3])],
         [init("W", w), init("B", b), init("scale", scale), init("bias", bias), init("var", var),
          init("ratio", np.float32(0.5))], opset=13, ir=7)
    eps = d(np.float32(1e-3))
    expect("bn_dropout", lambda x: np.maximum(
        d(scale) * ((d(w) @ x + d(b)) - d(mean)) / np.sqrt(d(var) + eps) + d(bias), 0), 2)


def main():
    os.makedirs(OUT, exist_ok=True)
    for make in (gemm_tanh, matmul_add_relu, normalise_sigmoid, clip6_ir3, clip11, conv_matlab,
                 conv_image, float64_raw, typed_data, errors, matlab_gemm,
                 more_errors, bn_dropout):
        make()


if __name__ == "__main__":
    main()
