"""Speed and size of the estimator exported to C (issue 21) against the Python estimator and emlearn.

Contenders, all in this one process on one thread (the C loaded with ctypes, one call per
repeat that runs the whole sample loop, so the call's overhead is one per repeat):

* ``C double|float|q15|q31``: ``<name>_step`` once per sample (derived inputs, scaling, network,
  mu, reliability, fallback, filter), compiled with ``cc -std=c99 -O2`` (``-ffp-contract=off``),
  the samples in the interface's type (float for float and fixed point);
* ``emlearn float net``: emlearn's C (``emlearn.convert`` of a scikit-learn ``MLPRegressor``
  holding the same weights, the scaling folded into the first and last layer, method
  ``loadable``), ``eml_net_regress`` once per sample: the network alone;
* ``Python stream()``: ``FrictionEstimator.stream().update`` per sample (a dict per sample);
* ``Python predict``: ``FrictionEstimator.predict(frame, filter=...)`` on all samples at once.

The contenders are interleaved within each repeat; min and median over ``--repeats``. Sizes:
``size`` of each object file (text, data, bss) compiled with ``-O2 -c``, and ``sizeof`` the state.

Default network: the shape of thesis run 2's winner, 8 tanh hidden nodes and a linear output of
alpha, mu_u, mu, here on the inputs Fy, Mz, Fz of TVD3 Magic Formula signals at random slip,
load and friction, with random weights (speed does not depend on them). ``--model DIR --data
FILE`` runs a saved network on a data file instead (e.g. a thesis-run winner on
``datasets/manoeuvres_thesis.parquet``).

Run: ``python bench/c_export.py [--samples 200000] [--stream 20000] [--repeats 5] [--filter 20,0.3]
[--model DIR --data FILE]``. Prints a table with the ratios to the targets and one JSON line.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import contextlib  # noqa: E402
import ctypes  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

PRECISIONS = ("double", "float", "q15", "q31")
STREAM_RATIO_TARGET = 100.0
FLAGS = ["-std=c99", "-O2", "-ffp-contract=off"]


def default_model(folder: Path, n: int, seed: int = 0) -> tuple[Path, pd.DataFrame]:
    from ga_nas.encoding import Architecture
    from ga_nas.models import Network, ParameterLayout, Scaler, save_network
    from ga_nas.tyres import MagicFormula

    rng = np.random.default_rng(seed)
    tyre = MagicFormula.from_tir("builtin:tvd3")
    out = tyre.evaluate(rng.uniform(-0.25, 0.25, n), rng.uniform(2000, 6000, n), friction=rng.uniform(0.2, 1.2, n))
    frame = pd.DataFrame({k: out[k] for k in ("Fx", "Fy", "Mz", "Fz", "alpha", "mu", "mu_u")})
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu_u", "mu"), (8,), ("tanh",), "linear")
    net = Network.from_parameters(arch, Scaler.fit("minmax", frame[list(arch.inputs)].to_numpy()),
                                  Scaler.fit("minmax", frame[list(arch.outputs)].to_numpy()),
                                  rng.normal(0.0, 0.5, ParameterLayout.of(arch).n_params))
    return save_network(net, folder / "model", extra={"utilisation": "lateral"}), frame


def emlearn_source(mlp, folder: Path) -> tuple[Path | None, str]:
    """emlearn's C of an ``MLPRegressor`` equal to the network (scaling folded in); ``None`` and why if
    the network is not one sklearn can hold (one hidden activation for all layers, linear output)."""
    hidden = set(mlp.activations[:-1])
    if len(hidden) != 1 or mlp.activations[-1] != "linear" or not mlp.hidden:
        return None, "emlearn needs one hidden activation for all layers and a linear output"
    import emlearn
    from sklearn.neural_network import MLPRegressor

    weights = [np.array(w) for w in mlp.weights]
    biases = [np.array(b) for b in mlp.biases]
    biases[0] = biases[0] + weights[0] @ mlp.in_bias
    weights[0] = weights[0] * mlp.in_gain[None, :]
    biases[-1] = biases[-1] * mlp.out_gain + mlp.out_bias
    weights[-1] = weights[-1] * mlp.out_gain[:, None]
    model = MLPRegressor(hidden_layer_sizes=mlp.hidden, activation=hidden.pop())
    model.coefs_ = [w.T.copy() for w in weights]
    model.intercepts_ = biases
    model.n_layers_ = len(weights) + 1
    model.n_outputs_ = mlp.n_outputs
    model.out_activation_ = "identity"
    with contextlib.chdir(folder):  # emlearn compiles a check of its own in ./tmp
        cmodel = emlearn.convert(model, method="loadable", return_type="regressor")
    path = folder / "eml_model.h"
    cmodel.save(file=str(path), name="emlnet")
    return path, emlearn.includedir


HARNESS_ONE = """
double run_{name}(const {name}_real *rows, long n)
{{
    {name}_state s;
    {name}_out out;
    double sink = 0.0;
    long i;

    {name}_init(&s);
    for (i = 0; i < n; i++) {{
        (void){name}_step(&s, &rows[i * (long){up}_N_IN], &out);
        sink += (double)out.mu_filtered + (double)out.alpha_hat;
    }}
    return sink;
}}

unsigned long state_size_{name}(void) {{ return (unsigned long)sizeof({name}_state); }}
"""
HARNESS_EML = """
#include "eml_model.h"
double run_emlearn(const float *rows, long n, long n_in)
{{
    float out[{n_out}];
    double sink = 0.0;
    long i;

    for (i = 0; i < n; i++) {{
        (void)eml_net_regress(&emlnet, &rows[i * n_in], (int32_t)n_in, out, {n_out});
        sink += (double)out[0] + (double)out[1];
    }}
    return sink;
}}
"""


def build_library(exports: dict, mlp, folder: Path) -> tuple[ctypes.CDLL, dict, str]:
    """One shared library with every contender; the object sizes; a note on emlearn."""
    sources, sizes = [], {}
    for precision, export in exports.items():
        name = export.generated.name
        for file, data in export.generated.files.items():
            (folder / file).write_bytes(data)
        harness = folder / f"run_{name}.c"
        harness.write_text(f'#include "{name}.h"\n' + HARNESS_ONE.format(name=name, up=name.upper()))
        sources += [folder / f"{name}.c", harness]
        sizes[precision] = object_size(folder / f"{name}.c", folder, [])
    eml, include = emlearn_source(mlp, folder)
    note = ""
    if eml is not None:
        wrapper = folder / "run_emlearn.c"
        wrapper.write_text(HARNESS_EML.format(n_out=mlp.n_outputs))
        sources.append(wrapper)
        sizes["emlearn"] = object_size(wrapper, folder, [f"-I{include}"])
    else:
        note, include = include, ""
    lib = folder / "contenders.so"
    subprocess.run(["cc", *FLAGS, "-fPIC", "-shared", f"-I{folder}", *([f"-I{include}"] if include else []),
                    *map(str, sources), "-o", str(lib), "-lm"], check=True)
    return ctypes.CDLL(str(lib)), sizes, note


def object_size(source: Path, folder: Path, extra: list[str]) -> dict[str, int]:
    obj = folder / (source.stem + ".o")
    subprocess.run(["cc", *FLAGS, f"-I{folder}", *extra, "-c", str(source), "-o", str(obj)], check=True)
    text, data, bss = subprocess.run(["size", str(obj)], capture_output=True, text=True,
                                     check=True).stdout.splitlines()[1].split()[:3]
    return {"text": int(text), "data": int(data), "bss": int(bss)}


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def cpu_model() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    for line in out.splitlines():
        if line.startswith("Model name:"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--stream", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--filter", default="20,0.3")
    parser.add_argument("--model", type=Path)
    parser.add_argument("--data", type=Path)
    args = parser.parse_args()

    from ga_nas.estimator import FilterSettings
    from ga_nas.export.c import COptions, build_c

    length, threshold = args.filter.split(",")
    settings = FilterSettings(length=int(length), threshold=float(threshold))
    with tempfile.TemporaryDirectory(prefix="ga-nas-bench-c-") as tmp:
        folder = Path(tmp)
        if args.model is not None:
            from ga_nas.datasets.io import read_dataset

            model, frame = args.model, read_dataset(args.data).frame
        else:
            model, frame = default_model(folder, args.samples)
        reps = -(-args.samples // len(frame))
        frame = pd.concat([frame] * reps, ignore_index=True).iloc[: args.samples]
        exports = {p: build_c(model, COptions(precision=p, name=f"est_{p}", filter=settings)) for p in PRECISIONS}
        estimator = exports["double"].estimator
        signals = [s.name for s in exports["double"].plan.signals]
        rows64 = np.ascontiguousarray(frame[signals].to_numpy(dtype=np.float64))
        rows32 = np.ascontiguousarray(rows64.astype(np.float32))
        from ga_nas.columns import DERIVED, with_derived

        derived = with_derived(frame, [n for n in estimator.inputs if n in DERIVED])
        inputs32 = np.ascontiguousarray(derived[list(estimator.inputs)].to_numpy(dtype=np.float32))
        lib, sizes, note = build_library(exports, estimator.forward_pass, folder)
        n = len(frame)
        contenders = {}
        for p in PRECISIONS:
            fn = getattr(lib, f"run_est_{p}")
            fn.restype = ctypes.c_double
            data = rows64 if p == "double" else rows32
            fn.argtypes = [ctypes.c_void_p, ctypes.c_long]
            contenders[f"C {p}"] = (n, lambda fn=fn, data=data: fn(data.ctypes.data, n))
        if "emlearn" in sizes:
            eml = lib.run_emlearn
            eml.restype = ctypes.c_double
            eml.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_long]
            contenders["emlearn float net"] = (n, lambda: eml(inputs32.ctypes.data, n, inputs32.shape[1]))
        records = frame[list(estimator.required_columns)].iloc[: args.stream].to_dict("records")

        def stream():
            s = estimator.stream(filter=settings)
            for r in records:
                s.update(r)

        contenders["Python stream()"] = (len(records), stream)
        contenders["Python predict"] = (n, lambda: estimator.predict(frame, filter=settings, series=None))
        for _, fn in contenders.values():  # warm up (page in, caches)
            fn()
        times: dict[str, list[float]] = {k: [] for k in contenders}
        for _ in range(args.repeats):
            for name, (_, fn) in contenders.items():
                times[name].append(timed(fn))
        state = {p: int(getattr(lib, f"state_size_est_{p}")()) for p in PRECISIONS}
        report(args, contenders, times, sizes, state, note, exports["double"].plan, n)


def report(args, contenders, times, sizes, state, note, plan, n) -> None:
    rates = {k: (contenders[k][0] / statistics.median(v), contenders[k][0] / min(v)) for k, v in times.items()}
    stream_median = rates["Python stream()"][0]
    eml = rates.get("emlearn float net")
    net = "-".join(str(s) for s in plan.networks[0].sizes)
    print(f"network {net} ({', '.join(plan.networks[0].inputs)} -> {', '.join(plan.networks[0].outputs)}), "
          f"filter {args.filter}, {n:,} samples (stream {args.stream:,}), {args.repeats} repeats, CPU {cpu_model()}")
    print(f"{'contender':<20} {'median/s':>12} {'best/s':>12} {'x stream':>9} {'x emlearn':>10}   "
          f"{'text':>6} {'data':>6} {'bss':>5} {'state':>6}")
    for name, (median, best) in rates.items():
        key = name.split()[-1] if name.startswith("C ") else ("emlearn" if name.startswith("emlearn") else None)
        size = sizes.get(key, {}) if key else {}
        vs_eml = f"{median / eml[0]:>10.2f}" if eml else f"{'-':>10}"
        print(f"{name:<20} {median:>12,.0f} {best:>12,.0f} {median / stream_median:>9.1f} {vs_eml}   "
              f"{size.get('text', ''):>6} {size.get('data', ''):>6} {size.get('bss', ''):>5} "
              f"{state.get(key, '') if key in state else '':>6}")
    if note:
        print(f"emlearn: {note}")
    for p in PRECISIONS:
        ratio = rates[f"C {p}"][0] / stream_median
        line = f"C {p}: {ratio:.0f} x stream() (target >= {STREAM_RATIO_TARGET:.0f})"
        if eml:
            line += f", {rates[f'C {p}'][0] / eml[0]:.2f} x emlearn's float network alone (target >= 1)"
        print(line)
    print(json.dumps({
        "network": net, "samples": n, "stream_samples": args.stream, "repeats": args.repeats, "filter": args.filter,
        "cpu": cpu_model(), "samples_per_s": {k: {"median": v[0], "best": v[1]} for k, v in rates.items()},
        "ratio_to_stream": {k: v[0] / stream_median for k, v in rates.items()},
        "ratio_to_emlearn": {k: v[0] / eml[0] for k, v in rates.items()} if eml else None,
        "object_size": sizes, "state_bytes": state,
    }))


if __name__ == "__main__":
    main()
