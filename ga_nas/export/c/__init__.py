"""Export of a friction estimator to portable C99: ``<name>.h`` + ``<name>.c``, in double, float,
or fixed point (Q15, Q31), compiled and checked against the Python estimator.

- :func:`export_c`: a model folder -> the two files (what ``ga-nas export`` runs for the format c).
- :func:`build_c`: the files without writing them, optionally checked on a data file.
- :func:`describe_estimator`: the estimator's per-sample steps as data (the plan the C is
  written from); :func:`generate`: a plan -> C.
- :func:`check_generated`: compile, run on data, compare with ``stream()``.

Modules: ``plan`` (the description), ``emit`` / ``emit_network`` / ``header`` (C text),
``fixed`` (fixed-point formats, tables and bounds), ``precision``, ``compile`` (the compiler and
the check driver), ``check``, ``api``.
"""

from ga_nas.export.c.api import CExport, CExportResult, COptions, build_c, export_c, load_model
from ga_nas.export.c.check import CheckReport, check_generated
from ga_nas.export.c.emit import GENERATOR_VERSION, GeneratedC, generate
from ga_nas.export.c.plan import EstimatorPlan, describe_estimator
from ga_nas.export.c.precision import PRECISIONS

__all__ = [
    "GENERATOR_VERSION",
    "PRECISIONS",
    "CExport",
    "CExportResult",
    "COptions",
    "CheckReport",
    "EstimatorPlan",
    "GeneratedC",
    "build_c",
    "check_generated",
    "describe_estimator",
    "export_c",
    "generate",
    "load_model",
]
