"""The ONNX export: ``model.onnx``, the network with its scaling as one float64 graph.

The graph is written node by node (``onnx.helper``) rather than traced through torch's
exporter: it is small (per layer a ``Gemm`` and its activation), it stays in float64, which
onnxruntime's CPU kernels run (``Gemm``, ``Tanh``, ``Mul``, ``Add`` in double), and it does
not depend on which exporter a torch release prefers. Input ``inputs``: ``(n, n_inputs)``
double, columns in the order of ``model.json``'s ``inputs``; output ``outputs``: ``(n,
n_outputs)`` double in original units. The logistic function is ``0.5 (1 + tanh(z / 2))``, as
in training.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ga_nas.activations import activation
from ga_nas.errors import ConfigError, option
from ga_nas.models import Network

OPSET = 17
IR_VERSION = 8  # the IR of opset 17; onnxruntime >= 1.14 reads it
INPUT_NAME = "inputs"
OUTPUT_NAME = "outputs"


def require_onnx() -> tuple[Any, Any]:
    """``(onnx, onnxruntime)``, or a :class:`ConfigError` that says how to install them."""
    try:
        import onnx
        import onnxruntime
    except ImportError as exc:
        raise ConfigError(
            f"{option('formats')} onnx needs the packages onnx and onnxruntime ({exc.name} is not installed); "
            "install the extra with: pip install 'ga-nas[onnx]'"
        ) from None
    return onnx, onnxruntime


def mlp_nodes(network: Network, source: str, target: str, prefix: str = "") -> tuple[list[Any], list[Any]]:
    """``(nodes, initializers)`` of ``network`` with its scaling, from the tensor ``source`` (raw
    inputs, ``(n, n_inputs)``) to ``target`` (outputs in original units); every other name starts
    with ``prefix`` (so that two networks fit into one graph)."""
    from onnx import helper, numpy_helper

    initializers = []
    nodes = []

    def constant(name: str, value: np.ndarray) -> str:
        initializers.append(numpy_helper.from_array(np.ascontiguousarray(value, dtype=np.float64), prefix + name))
        return prefix + name

    in_gain, in_bias = network.input_scaler.affine()
    out = network.output_scaler
    out_gain = out.unit_factor
    out_bias = out.inverse(np.zeros((1, out.n_columns)))[0]
    constants: dict[float, str] = {}

    def scalar(value: float) -> str:
        if value not in constants:
            constants[value] = constant(f"c{len(constants)}", np.array(value))
        return constants[value]

    nodes.append(helper.make_node("Mul", [source, constant("in_gain", in_gain)], [prefix + "scaled_gain"]))
    nodes.append(helper.make_node("Add", [prefix + "scaled_gain", constant("in_bias", in_bias)], [prefix + "a0"]))
    current = prefix + "a0"
    for i, layer in enumerate(network.layers):
        z = f"{prefix}z{i + 1}"
        nodes.append(helper.make_node(
            "Gemm", [current, constant(f"layers.{i}.weight", layer.weight), constant(f"layers.{i}.bias", layer.bias)],
            [z], transB=1, name=f"{prefix}layer{i}",
        ))
        a = f"{prefix}a{i + 1}"
        steps = activation(layer.activation).steps  # the activation table's elementwise steps
        names = [z] + [f"{z}_s{j}" for j in range(1, len(steps))] + [a]
        if not steps:
            nodes.append(helper.make_node("Identity", [z], [a]))
        for j, (op, value) in enumerate(steps):
            if op == "tanh":
                nodes.append(helper.make_node("Tanh", [names[j]], [names[j + 1]]))
            else:
                kind = {"mul": "Mul", "add": "Add"}[op]
                nodes.append(helper.make_node(kind, [names[j], scalar(float(value))], [names[j + 1]]))
        current = a
    nodes.append(helper.make_node("Mul", [current, constant("out_gain", out_gain)], [prefix + "unscaled_gain"]))
    nodes.append(helper.make_node("Add", [prefix + "unscaled_gain", constant("out_bias", out_bias)], [target]))
    return nodes, initializers


def finish_model(nodes: list[Any], initializers: list[Any], inputs: list[Any], outputs: list[Any],
                 metadata: Mapping[str, str], *, doc_string: str = "", name: str = "ga_nas_mlp") -> bytes:
    """The checked ONNX model of a graph (opset :data:`OPSET`) as bytes."""
    onnx, _ = require_onnx()
    from onnx import helper

    graph = helper.make_graph(nodes, name, inputs, outputs, initializers)
    model = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="ga-nas", doc_string=doc_string,
    )
    model.ir_version = IR_VERSION
    helper.set_model_props(model, {str(k): str(v) for k, v in metadata.items()})
    onnx.checker.check_model(model, full_check=True)
    return model.SerializeToString()


def onnx_bytes(network: Network, metadata: Mapping[str, str], *, doc_string: str = "") -> bytes:
    """The ONNX model of ``network`` (raw inputs -> outputs in original units) as bytes."""
    require_onnx()
    from onnx import TensorProto, helper

    arch = network.architecture
    nodes, initializers = mlp_nodes(network, INPUT_NAME, OUTPUT_NAME)
    return finish_model(
        nodes, initializers,
        [helper.make_tensor_value_info(INPUT_NAME, TensorProto.DOUBLE, ["n", len(arch.inputs)])],
        [helper.make_tensor_value_info(OUTPUT_NAME, TensorProto.DOUBLE, ["n", len(arch.outputs)])],
        metadata, doc_string=doc_string,
    )


def run_onnx(data: bytes, x: np.ndarray) -> np.ndarray:
    """Evaluate ONNX bytes with onnxruntime (CPU) on ``x`` (float64); for the export's self-check."""
    _, ort = require_onnx()
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.log_severity_level = 3  # errors only
    session = ort.InferenceSession(data, sess_options=options, providers=["CPUExecutionProvider"])
    return session.run([OUTPUT_NAME], {INPUT_NAME: np.ascontiguousarray(x, dtype=np.float64)})[0]
