"""A small reference evaluator for ONNX graphs in float64 numpy, independent of the C loader.

It walks the graph's nodes in file order (the order exporters write, which is topological for
every file used here; a node whose inputs are not ready yet is an error) and computes each
output with numpy in float64 from the initializers as stored (float32 values widen exactly).
It covers the operators that small control networks use: Gemm, MatMul, Add, Sub, Mul, Div,
Relu, LeakyRelu, Tanh, Sigmoid, Clip (opset < 11 attributes and >= 11 inputs), Identity,
Flatten, Reshape, Constant and Conv without padding, stride 1, group 1 (the way MATLAB writes
dense layers).

Used by make_nn_parity.py (the self-consistency check against torch) and make_archcomp_ref.py
(the reference outputs of the ARCH-COMP controller files).
"""

import numpy as np
import onnx
from onnx import numpy_helper


def _attrs(node):
    return {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}


def _conv(x, w, b, attrs):
    """NCHW convolution, no padding, stride 1, dilation 1, group 1."""
    if attrs.get("group", 1) != 1:
        raise ValueError("Conv: group != 1 not supported")
    if any(p != 0 for p in attrs.get("pads", [])):
        raise ValueError("Conv: padding not supported")
    if any(s != 1 for s in attrs.get("strides", [])):
        raise ValueError("Conv: strides not supported")
    if any(d != 1 for d in attrs.get("dilations", [])):
        raise ValueError("Conv: dilations not supported")
    n, c, h, wd = x.shape
    m, c2, kh, kw = w.shape
    if c != c2:
        raise ValueError("Conv: channel mismatch")
    oh, ow = h - kh + 1, wd - kw + 1
    y = np.zeros((n, m, oh, ow))
    for i in range(oh):
        for j in range(ow):
            patch = x[:, :, i:i + kh, j:j + kw].reshape(n, -1)
            y[:, :, i, j] = patch @ w.reshape(m, -1).T
    if b is not None:
        y += b.reshape(1, m, 1, 1)
    return y


def run(model, x):
    """Evaluate model (an onnx.ModelProto) on x (array shaped like the graph input) in float64;
    returns the graph's single output as a float64 array."""
    g = model.graph
    env = {}
    for t in g.initializer:
        env[t.name] = numpy_helper.to_array(t).astype(np.float64)
    inputs = [i for i in g.input if i.name not in env]
    if len(inputs) != 1 or len(g.output) != 1:
        raise ValueError("one input and one output expected")
    env[inputs[0].name] = np.asarray(x, dtype=np.float64)
    for node in g.node:
        a = _attrs(node)
        ins = [env[n] if n != "" else None for n in node.input]
        op = node.op_type
        if op == "Gemm":
            A, B = ins[0], ins[1]
            # MATLAB applies Gemm to a [1, 1, 1, n] tensor: take it as [1, n]
            if A.ndim != 2:
                A = A.reshape(A.shape[0], -1)
            if a.get("transA", 0):
                A = A.T
            if a.get("transB", 0):
                B = B.T
            y = a.get("alpha", 1.0) * (A @ B)
            if len(ins) > 2 and ins[2] is not None:
                y = y + a.get("beta", 1.0) * ins[2]
        elif op == "MatMul":
            y = ins[0] @ ins[1]
        elif op == "Add":
            y = ins[0] + ins[1]
        elif op == "Sub":
            y = ins[0] - ins[1]
        elif op == "Mul":
            y = ins[0] * ins[1]
        elif op == "Div":
            y = ins[0] / ins[1]
        elif op == "Relu":
            y = np.maximum(ins[0], 0.0)
        elif op == "LeakyRelu":
            alpha = a.get("alpha", 0.01)
            y = np.where(ins[0] >= 0.0, ins[0], alpha * ins[0])
        elif op == "Tanh":
            y = np.tanh(ins[0])
        elif op == "Sigmoid":
            y = 1.0 / (1.0 + np.exp(-ins[0]))
        elif op == "Clip":
            lo = a.get("min", -np.inf)
            hi = a.get("max", np.inf)
            if len(ins) > 1 and ins[1] is not None:
                lo = ins[1]
            if len(ins) > 2 and ins[2] is not None:
                hi = ins[2]
            y = np.minimum(np.maximum(ins[0], lo), hi)
        elif op == "Identity":
            y = ins[0]
        elif op == "Flatten":
            axis = a.get("axis", 1)
            s = ins[0].shape
            y = ins[0].reshape(int(np.prod(s[:axis])), -1)
        elif op == "Reshape":
            shape = [int(v) for v in ins[1]]
            shape = [ins[0].shape[i] if v == 0 else v for i, v in enumerate(shape)]
            y = ins[0].reshape(shape)
        elif op == "Constant":
            y = numpy_helper.to_array(a["value"]).astype(np.float64)
        elif op == "Conv":
            y = _conv(ins[0], ins[1], ins[2] if len(ins) > 2 else None, a)
        else:
            raise ValueError("operator %s not supported by the reference" % op)
        env[node.output[0]] = y
    return env[g.output[0].name]


def input_shape(model, batch=1):
    """The graph input's shape with symbolic or zero dimensions set to batch."""
    g = model.graph
    inits = {t.name for t in g.initializer}
    i = [i for i in g.input if i.name not in inits][0]
    return [d.dim_value if d.dim_value > 0 else batch for d in i.type.tensor_type.shape.dim]


def evaluate(model, xs):
    """Evaluate model on each row of xs (samples x inputs) one sample at a time; returns a
    samples x outputs float64 array."""
    shape = input_shape(model)
    out = []
    for x in xs:
        y = run(model, np.asarray(x, dtype=np.float64).reshape(shape))
        out.append(y.reshape(-1))
    return np.array(out)


def summary(model):
    """Lines describing the graph: IR version, opsets, producer, input and output shapes, each
    node's operator with its attributes, and each initializer's shape and type."""
    g = model.graph
    inits = {t.name: t for t in g.initializer}
    lines = []
    lines.append("IR %d, opset %s, producer %s %s" % (
        model.ir_version,
        ", ".join("%s:%d" % (o.domain or "ai.onnx", o.version) for o in model.opset_import),
        model.producer_name, model.producer_version))

    def dims(v):
        return [d.dim_value if d.dim_value > 0 else (d.dim_param or "?")
                for d in v.type.tensor_type.shape.dim]
    for i in g.input:
        if i.name not in inits:
            lines.append("input %s %s" % (i.name, dims(i)))
    if any(i.name in inits for i in g.input):
        lines.append("(initializers are also listed as graph inputs, IR 3 style)")
    for o in g.output:
        lines.append("output %s %s" % (o.name, dims(o)))
    for n in g.node:
        a = _attrs(n)
        a = {k: v for k, v in a.items() if not hasattr(v, "dims")}
        lines.append("node %s %s" % (n.op_type, a if a else ""))
    types = {onnx.TensorProto.FLOAT: "float32", onnx.TensorProto.DOUBLE: "float64"}
    for t in g.initializer:
        lines.append("initializer %s %s %s (%s)" % (
            t.name, list(t.dims), types.get(t.data_type, t.data_type),
            "raw_data" if t.raw_data else "typed field"))
    return lines
