"""The machine a run computes on, and the numerical kernels ga-nas pins so that bits do not depend on it.

**Why pins.** A training's arithmetic runs in three libraries that choose their code path by
the CPU they find: Intel's MKL inside torch (matrix products, Cholesky), torch's own vectorised
kernels (ATen: elementwise functions, sums) and numpy's OpenBLAS. Left to choose, MKL on an AMD
EPYC gives a restart trained in a batch different last bits from the same restart trained alone
(its batched and single products take different kernels), and an AVX-512 CPU takes other
kernels than an AVX2 one. ga-nas therefore fixes, for every process it starts:

* ``MKL_CBWR=AVX2``: MKL's conditional numerical reproducibility (CNR), AVX2 branch. On every
  Intel CPU with AVX2 (with or without AVX-512) MKL then takes the same code path, with
  deterministic reductions; on other CPUs (AMD) MKL supports only its ``AUTO`` and
  ``COMPATIBLE`` branches and takes ``AUTO`` in CNR mode (batch-invariant, deterministic, but
  not the Intel branch). ``COMPATIBLE`` would give one branch on every vendor, at 1.6 times the
  time of an LM epoch (bench/lm_peers.py, docs/benchmarks.md): not taken.
* ``ATEN_CPU_CAPABILITY=avx2``: torch's own kernels at AVX2 also on AVX-512 CPUs.
* ``OPENBLAS_CORETYPE=Haswell``: numpy's OpenBLAS takes its Haswell (AVX2) kernels on every
  x86 CPU with AVX2, Intel or AMD.

The last two are set only where the CPU has AVX2 and FMA. A variable already set in the
environment is left as it is (and recorded as the user's).

**When a pin takes effect.** MKL fixes its code path when it loads, from the environment the
process *started* with (``/proc/self/environ``, read by MKL's CPU-feature set-up), not from
``os.environ``; torch reads ``ATEN_CPU_CAPABILITY`` at
its first kernel, OpenBLAS ``OPENBLAS_CORETYPE`` when numpy loads. So ``import ga_nas`` puts the
pins into ``os.environ`` (:func:`apply_to_environ`), which every process ga-nas starts inherits
(loky and Dask workers, subprocesses), and the ``ga-nas`` command starts itself once more with
them when it was started without (:func:`reexec_pinned`). A Python process that imported
ga-nas without the pins in its starting environment computes unpinned itself
(:func:`kernel_record` says so; run.json records it); its workers are pinned.

Not pinned (cannot be, short of slower code everywhere): numpy's own SIMD loops (on AVX-512 CPUs
numpy takes other implementations of sin, exp, ... than on AVX2 ones) and the C library's
``libm``. Data generated from a tyre or vehicle model can therefore differ in its last bits
between machines; a resume compares it within a stated tolerance
(:func:`ga_nas.datasets.io.compare_digests`).
"""

from __future__ import annotations

import contextlib
import os
import platform
import sys
from collections.abc import Iterator, Mapping
from typing import Any

#: Variable -> value of the pins (see the module docstring); ``_NEEDS_AVX2``: set only on AVX2+FMA CPUs.
PINS: dict[str, str] = {"MKL_CBWR": "AVX2", "ATEN_CPU_CAPABILITY": "avx2", "OPENBLAS_CORETYPE": "Haswell"}
_NEEDS_AVX2 = ("ATEN_CPU_CAPABILITY", "OPENBLAS_CORETYPE")
#: The variables that decide a kernel's code path (recorded in run.json beside the pins).
KERNEL_VARIABLES = (*PINS, "MKL_ENABLE_INSTRUCTIONS", "NPY_DISABLE_CPU_FEATURES", "MKL_NUM_THREADS",
                    "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "GA_NAS_GRAM_KERNEL")
#: Overrides :func:`gram_kernel`'s rule (``torch`` or ``syrk``).
GRAM_KERNEL_VARIABLE = "GA_NAS_GRAM_KERNEL"
#: Marks a ``GA_NAS_GRAM_KERNEL`` that :func:`gram_kernel_of` set (not the user).
_GRAM_SET_HERE = "GA_NAS_GRAM_KERNEL_OF_RUN"
#: Lists the pins ga-nas set itself (so that a child process tells them from the user's).
SET_BY_GA_NAS = "GA_NAS_PINNED"
#: Set by :func:`reexec_pinned` in the process it starts (never two re-executions).
_REEXEC_MARK = "GA_NAS_REEXEC"
#: The instruction-set extensions recorded (those that change a kernel's code path).
ISA_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512dq", "avx512bw", "avx512vl", "avx512_vnni",
             "avx512_bf16", "amx_tile")
#: How closely results computed on two machines whose kernels differ (another CPU vendor, BLAS
#: build or C library) must agree (relative): the retraining of an export, the tests of a run
#: moved between machines. Measured between the development machine and an AMD EPYC (the same
#: small runs, both the data and the trainings recomputed): fitness within 9e-12, errors within
#: 2.5e-10, the GA's choices (keys, genomes, selection) identical.
CROSS_MACHINE_RTOL = 1e-6
#: MKL's CNR branch numbers (mkl_cbwr_get) -> names.
_MKL_BRANCHES = {1: "OFF", 2: "AUTO", 3: "COMPATIBLE", 4: "SSE2", 6: "SSSE3", 7: "SSE4_1", 8: "SSE4_2", 9: "AVX",
                 10: "AVX2", 11: "AVX512_MIC", 12: "AVX512", 13: "AVX512_MIC_E1", 14: "AVX512_E1"}


def cpu_info() -> dict[str, Any]:
    """The CPU's model, vendor and flags from ``/proc/cpuinfo`` (empty fields elsewhere)."""
    model = vendor = ""
    flags: set[str] = set()
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                name, _, value = line.partition(":")
                name = name.strip()
                if name == "model name" and not model:
                    model = value.strip()
                elif name == "vendor_id" and not vendor:
                    vendor = value.strip()
                elif name == "flags" and not flags:
                    flags = set(value.split())
                if model and vendor and flags:
                    break
    except OSError:
        pass
    return {"model": model or platform.processor(), "vendor": vendor, "flags": flags}


def wanted_pins(flags: set[str] | None = None) -> dict[str, str]:
    """The pins for this CPU (``flags``: its CPU flags; read from /proc/cpuinfo when ``None``)."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return {}
    flags = cpu_info()["flags"] if flags is None else flags
    has_avx2 = {"avx2", "fma"} <= flags
    return {k: v for k, v in PINS.items() if has_avx2 or k not in _NEEDS_AVX2}


def apply_to_environ() -> None:
    """Put the pins into ``os.environ`` (for the processes this one starts); keeps the user's values."""
    ours = [k for k in os.environ.get(SET_BY_GA_NAS, "").split(",") if k]
    for var, value in wanted_pins().items():
        if var not in os.environ:
            os.environ[var] = value
            ours.append(var)
    if ours:
        os.environ[SET_BY_GA_NAS] = ",".join(dict.fromkeys(ours))


def start_environment() -> dict[str, str] | None:
    """The environment this process started with (``/proc/self/environ``); ``None`` where unknown."""
    try:
        with open("/proc/self/environ", "rb") as fh:
            raw = fh.read()
    except OSError:
        return None
    env = {}
    for item in raw.split(b"\0"):
        name, sep, value = item.partition(b"=")
        if sep:
            env[name.decode("utf-8", "replace")] = value.decode("utf-8", "replace")
    return env


def missing_at_start() -> list[str]:
    """The pins this process did not start with (empty where the start environment is unknown)."""
    start = start_environment()
    if start is None:
        return []
    return [var for var in wanted_pins() if var not in start]


def reexec_pinned() -> None:
    """Start this command again with the pins when it started without them (Linux; once).

    Called first thing by the ``ga-nas`` console script, before torch or numpy load. The new
    process has the same arguments, working directory and standard streams."""
    if os.environ.get(_REEXEC_MARK) or not missing_at_start():
        return
    apply_to_environ()
    os.environ[_REEXEC_MARK] = "1"
    argv = [sys.executable, *getattr(sys, "orig_argv", sys.argv)[1:]]
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        os.execv(sys.executable, argv)
    except OSError:  # pragma: no cover - cannot start: go on unpinned (kernel_record says so)
        return


def _mkl_branch() -> str | None:
    """MKL's CNR branch in this process, where torch is loaded and exports MKL's service call."""
    if "torch" not in sys.modules:
        return None
    import ctypes

    torch = sys.modules["torch"]
    path = os.path.join(os.path.dirname(torch.__file__), "lib", "libtorch_cpu.so")
    try:
        get = ctypes.CDLL(path).mkl_serv_cbwr_get
    except (OSError, AttributeError):
        return None
    get.restype, get.argtypes = ctypes.c_int, [ctypes.c_int]
    return _MKL_BRANCHES.get(get(1), str(get(1)))


def kernel_record() -> dict[str, Any]:
    """What decides this process's kernels: the pinned variables as the process started with
    them, which ga-nas set, whether every pin is in effect here, MKL's branch and torch's
    CPU capability (the last two once torch is loaded)."""
    start = start_environment()
    env = start if start is not None else dict(os.environ)
    ours = set(os.environ.get(SET_BY_GA_NAS, "").split(","))
    wanted = wanted_pins()
    record: dict[str, Any] = {
        "variables": {var: env.get(var) for var in KERNEL_VARIABLES if env.get(var) is not None},
        "set_by_ga_nas": sorted(v for v in wanted if v in ours),
        "pinned": all(var in env for var in wanted),
        "missing": [var for var in wanted if var not in env],
    }
    branch = _mkl_branch()
    if branch is not None:
        # MKL fixes its code path when it loads, from the starting environment; its CNR setting
        # read later (os.environ) would report a branch that does not choose the kernels
        record["mkl_cnr_branch"] = branch if "MKL_CBWR" in env else "OFF"
    record["gram_kernel"] = gram_kernel()
    torch = sys.modules.get("torch")
    if torch is not None:
        try:
            record["torch_cpu_capability"] = str(torch.backends.cpu.get_cpu_capability())
        except (AttributeError, RuntimeError):  # pragma: no cover - older torch
            pass
    return record


def gram_kernel() -> str:
    """The kernel of the Gauss-Newton products ``J^T J`` on the CPU (:mod:`ga_nas.training.gram`):
    ``GA_NAS_GRAM_KERNEL`` if set, else ``syrk`` (numpy's OpenBLAS, pinned to Haswell). The rule
    is measured (docs/benchmarks.md, ``bench/lm_peers.py``): numpy's ``syrk`` of the reference
    ``J^T J`` took 0.45x torch's ``gemm`` on an AMD EPYC (MKL in its ``AUTO`` branch) and
    0.7-0.8x on the development machine, and ga-nas's LM epoch 0.77-0.85x on the ``syrk`` kernel
    on the AMD EPYC. Off the CPU the products stay on torch (:func:`ga_nas.training.gram.kernel_for`)."""
    return os.environ.get(GRAM_KERNEL_VARIABLE) or "syrk"


def recorded_gram_kernel(record: Mapping[str, Any] | None) -> str:
    """The gram kernel a run computed with, from its machine record (``run.json``'s
    ``machine``): ``torch`` for a run recorded before the kernel was chosen, or with no record."""
    kernels = (record or {}).get("kernels") or {}
    return str(kernels.get("gram_kernel") or "torch")


@contextlib.contextmanager
def gram_kernel_of(record: Mapping[str, Any] | None) -> Iterator[str]:
    """Within: the gram kernel of the run whose machine record is ``record``
    (:func:`recorded_gram_kernel`), in this process and the workers it starts, so that a resume or
    a retraining computes as the run did; a ``GA_NAS_GRAM_KERNEL`` the user set wins. Restored
    on leaving."""
    if GRAM_KERNEL_VARIABLE in os.environ and os.environ.get(_GRAM_SET_HERE) != "1":
        yield os.environ[GRAM_KERNEL_VARIABLE]
        return
    before = os.environ.get(GRAM_KERNEL_VARIABLE)
    kernel = recorded_gram_kernel(record)
    os.environ[GRAM_KERNEL_VARIABLE], os.environ[_GRAM_SET_HERE] = kernel, "1"
    try:
        yield kernel
    finally:
        if before is None:
            os.environ.pop(GRAM_KERNEL_VARIABLE, None)
            os.environ.pop(_GRAM_SET_HERE, None)
        else:
            os.environ[GRAM_KERNEL_VARIABLE] = before


def _blas() -> dict[str, str]:
    out: dict[str, str] = {}
    torch = sys.modules.get("torch")
    if torch is not None:
        import re

        shown = torch.__config__.show()
        found = re.search(r"Math Kernel Library Version ([0-9.]+)", shown)
        blas = re.search(r"BLAS_INFO=(\w+)", shown)
        out["torch"] = f"MKL {found.group(1)}" if found else (blas.group(1) if blas else "unknown")
    numpy = sys.modules.get("numpy")
    if numpy is not None:
        try:
            info = numpy.show_config(mode="dicts")["Build Dependencies"]["blas"]
            out["numpy"] = f"{info.get('name', '?')} {info.get('version', '')}".strip()
        except (TypeError, KeyError, AttributeError):  # pragma: no cover - older numpy
            out["numpy"] = "unknown"
    return out


def machine_record() -> dict[str, Any]:
    """This machine, as run.json records it: CPU, instruction set, BLAS builds, C library,
    Python, and the kernels (:func:`kernel_record`). Loads numpy and torch (to ask their BLAS)."""
    import importlib

    for name in ("numpy", "torch"):
        try:
            importlib.import_module(name)
        except ImportError:  # pragma: no cover - both are dependencies
            pass
    cpu = cpu_info()
    libc = " ".join(platform.libc_ver()).strip()
    return {
        "cpu": cpu["model"],
        "vendor": cpu["vendor"],
        "isa": [f for f in ISA_FLAGS if f in cpu["flags"]],
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.machine()}",
        "libc": libc or None,
        "python": platform.python_version(),
        "blas": _blas(),
        "kernels": kernel_record(),
    }


def unpinned_warnings(backend: str, kernels: Mapping[str, Any]) -> list[str]:
    """A warning when this process trains (``backend`` inline) without the pins in effect."""
    if backend != "inline" or kernels.get("pinned", True):
        return []
    missing = " ".join(f"{var}={PINS[var]}" for var in kernels.get("missing", []))
    return [f"this process started without the kernel pins ({missing}): runner.backend inline trains here, "
            "and on some CPUs a restart trained in a batch may then differ in its last bits from the same "
            f"restart alone; start Python with {missing} (the ga-nas command does so itself)"]


#: The fields of a machine record whose difference can change a result's bits.
_BIT_FIELDS = ("vendor", "cpu", "isa", "libc", "blas")


def machine_differences(recorded: Mapping[str, Any] | None, current: Mapping[str, Any]) -> list[str]:
    """How ``current`` differs from ``recorded`` in what can change bits (empty: the same)."""
    if not isinstance(recorded, Mapping):
        return ["the run does not record its machine (written before ga-nas recorded it)"]
    out = []
    for name in _BIT_FIELDS:
        if recorded.get(name) != current.get(name):
            out.append(f"{name} {_short(recorded.get(name))} -> {_short(current.get(name))}")
    old_k, new_k = recorded.get("kernels") or {}, current.get("kernels") or {}
    for name in ("variables", "mkl_cnr_branch", "torch_cpu_capability"):
        if name in old_k and name in new_k and old_k.get(name) != new_k.get(name):
            out.append(f"kernels.{name} {_short(old_k.get(name))} -> {_short(new_k.get(name))}")
    if old_k and new_k:  # a record written before the gram kernel was chosen: ga-nas used torch's
        old_gram, new_gram = old_k.get("gram_kernel", "torch"), new_k.get("gram_kernel", "torch")
        if old_gram != new_gram:
            out.append(f"kernels.gram_kernel {old_gram} -> {new_gram}")
    return out


def describe(record: Mapping[str, Any] | None) -> str:
    """A machine record in a few words: ``AMD EPYC (avx2), MKL 2024.2``."""
    if not isinstance(record, Mapping):
        return "an unrecorded machine"
    isa = record.get("isa") or []
    top = next((f for f in ("avx512f", "avx2", "avx", "sse4_2") if f in isa), "")
    blas = (record.get("blas") or {}).get("torch", "")
    return f"{record.get('cpu') or 'unknown CPU'}" + (f" ({top})" if top else "") + (f", {blas}" if blas else "")


def _short(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ",".join(map(str, value)) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}={v}" for k, v in value.items()) + "}"
    return repr(value)


__all__ = [
    "CROSS_MACHINE_RTOL", "KERNEL_VARIABLES", "PINS", "apply_to_environ", "cpu_info", "describe", "gram_kernel", "gram_kernel_of", "kernel_record", "recorded_gram_kernel", "machine_differences",
    "machine_record", "missing_at_start", "reexec_pinned", "start_environment", "unpinned_warnings", "wanted_pins",
]
