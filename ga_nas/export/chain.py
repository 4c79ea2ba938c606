"""``ga-nas export`` with the option ``chain`` (FIRST SECOND): two exported networks in series as one model
folder (:mod:`ga_nas.estimator.chain`, Fig. 5.17), and its ONNX graph.

The folder: ``chain.json`` (kind, schema, what it reads and gives, which signals the first
network provides, where the parts came from), ``first/`` and ``second/`` (the two model folders as
they were, their SHA-256s checked when read), and ``model.onnx`` where onnx is installed: one
graph from the first network's inputs (``inputs``, ``(n, n_inputs)`` double, in the order of
``chain.json``'s ``inputs``) to the second network's outputs (``outputs``, in the order of
``gives``) and the first's (``first_outputs``); a derived input of the second (``Fy_Fz``) is the
ratio of the first's estimates, NaN where the estimated load is not above 0. The reliability test,
the fallback and the filter are not in the graph (as for one network).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.columns import DERIVED
from ga_nas.errors import ConfigError, option
from ga_nas.estimator.chain import (
    CHAIN_JSON,
    CHAIN_KIND,
    CHAIN_SCHEMA,
    PARTS,
    ChainedEstimator,
    chain_refusal,
    check_chain,
)

FIRST_OUTPUT_NAME = "first_outputs"


def save_chain(first: str | os.PathLike[str], second: str | os.PathLike[str], out: str | os.PathLike[str],
               *, force: bool = False, onnx: bool | None = None) -> ChainedEstimator:
    """Write the chain of the model folders ``first`` -> ``second`` into ``out`` and return it as
    loaded from there. Refused, before anything is written, where the second needs a signal the
    first neither gives nor reads (the names), or ``out`` holds a chain and not ``force``.
    ``onnx``: write ``model.onnx`` (``None``: where onnx is installed)."""
    from ga_nas.atomic import refuse_existing
    from ga_nas.estimator.network import FrictionEstimator
    from ga_nas.models import load_network_with_metadata

    first, second, out = Path(first), Path(second), Path(out)
    net1, _ = load_network_with_metadata(first)
    est2 = FrictionEstimator.load(second)
    lacking = check_chain(net1.architecture.inputs, net1.architecture.outputs, est2)
    if lacking:
        raise ConfigError(chain_refusal(str(first), net1.architecture.outputs, str(second), lacking))
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{option('out')} {out}: exists and is not a folder")
    refuse_existing([out / CHAIN_JSON], force=force)
    chain = ChainedEstimator(net1, est2, source=str(out / CHAIN_JSON))
    if onnx is None:
        onnx = _has_onnx()
    staging = out.with_name(out.name + ".partial")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    try:
        for part, src in zip(PARTS, (first, second), strict=True):
            shutil.copytree(src, staging / part)
        files = []
        if onnx:
            (staging / "model.onnx").write_bytes(chain_onnx_bytes(chain))
            files.append("model.onnx")
        doc = {"kind": CHAIN_KIND, "schema_version": CHAIN_SCHEMA, "parts": list(PARTS),
               "inputs": list(chain.inputs), "gives": list(chain.gives), "provides": list(chain.provides),
               "first_outputs": list(net1.architecture.outputs), "utilisation": chain.utilisation,
               "from": {"first": str(first), "second": str(second)}, "files": files}
        (staging / CHAIN_JSON).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        if out.exists():
            shutil.rmtree(out)
        staging.rename(out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return ChainedEstimator.load(out)


def _has_onnx() -> bool:
    try:
        import onnx  # noqa: F401
        import onnxruntime  # noqa: F401
    except ImportError:
        return False
    return True


def chain_onnx_bytes(chain: ChainedEstimator) -> bytes:
    """The chain's networks and the second's inputs between them as one ONNX graph (bytes)."""
    from onnx import TensorProto, helper

    from ga_nas.export.onnx_graph import INPUT_NAME, OUTPUT_NAME, finish_model, mlp_nodes, require_onnx

    require_onnx()
    first, second = chain.first, chain.second.network
    nodes, inits = mlp_nodes(first, INPUT_NAME, FIRST_OUTPUT_NAME, "first.")
    columns = _second_input_nodes(chain, nodes, inits)
    nodes.append(helper.make_node("Concat", columns, ["second_inputs"], axis=1))
    n2, i2 = mlp_nodes(second, "second_inputs", OUTPUT_NAME, "second.")
    meta = {"kind": CHAIN_KIND, "inputs": ",".join(chain.inputs), "outputs": ",".join(chain.gives),
            "first_outputs": ",".join(first.architecture.outputs)}
    return finish_model(
        nodes + n2, inits + i2,
        [helper.make_tensor_value_info(INPUT_NAME, TensorProto.DOUBLE, ["n", len(chain.inputs)])],
        [helper.make_tensor_value_info(OUTPUT_NAME, TensorProto.DOUBLE, ["n", len(chain.gives)]),
         helper.make_tensor_value_info(FIRST_OUTPUT_NAME, TensorProto.DOUBLE, ["n", len(first.architecture.outputs)])],
        meta, doc_string="ga-nas: two networks in series (Pasterkamp 1997, Fig. 5.17)", name="ga_nas_chain",
    )


def _second_input_nodes(chain: ChainedEstimator, nodes: list[Any], inits: list[Any]) -> list[str]:
    """Nodes that make each of the second network's inputs a column ``(n, 1)``; their names."""
    from onnx import helper, numpy_helper

    from ga_nas.export.onnx_graph import INPUT_NAME

    outputs1 = list(chain.first.architecture.outputs)
    inits += [numpy_helper.from_array(np.array(0.0), "chain.zero"), numpy_helper.from_array(np.array(np.nan), "chain.nan")]

    def column(name: str) -> str:
        target = f"chain.{name}"
        if any(target in node.output for node in nodes):
            return target
        source, j = (FIRST_OUTPUT_NAME, outputs1.index(name)) if name in outputs1 else (INPUT_NAME, chain.inputs.index(name))
        inits.append(numpy_helper.from_array(np.array([j], dtype=np.int64), f"{target}.index"))
        nodes.append(helper.make_node("Gather", [source, f"{target}.index"], [target], axis=1))
        return target

    names = []
    for name in chain.second.inputs:
        if name not in DERIVED:
            names.append(column(name))
            continue
        numerator, load = (column(n) for n in DERIVED[name])
        target = f"chain.{name}"
        nodes += [helper.make_node("Div", [numerator, load], [f"{target}.ratio"]),
                  helper.make_node("Greater", [load, "chain.zero"], [f"{target}.positive"]),
                  helper.make_node("Where", [f"{target}.positive", f"{target}.ratio", "chain.nan"], [target])]
        names.append(target)
    return names


def run_chain_onnx(data: bytes, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(outputs, first_outputs)`` of a chain's ONNX bytes on ``x`` (onnxruntime, CPU, one thread)."""
    from ga_nas.export.onnx_graph import INPUT_NAME, OUTPUT_NAME, require_onnx

    _, ort = require_onnx()
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.log_severity_level = 3
    session = ort.InferenceSession(data, sess_options=options, providers=["CPUExecutionProvider"])
    out, first = session.run([OUTPUT_NAME, FIRST_OUTPUT_NAME], {INPUT_NAME: np.ascontiguousarray(x, dtype=np.float64)})
    return out, first


__all__ = ["FIRST_OUTPUT_NAME", "chain_onnx_bytes", "run_chain_onnx", "save_chain"]
