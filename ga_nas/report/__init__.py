"""The report of a GA run: an HTML page with the thesis's figures (Fig. 5.23, 5.24), the best
members and the run's state; it reads a finished run or one in progress. No torch.

- :func:`build_report`: write ``index.html`` and its PNGs (``ga-nas report``).
- :func:`read_run`: a run directory, read defensively, as a :class:`RunSnapshot`.
- :func:`parameter_evolution`: the numbers behind the parameter-evolution figure.
- :func:`run_plots`: the PNGs of a run (also written by the export).
"""

from ga_nas.report.build import REPORT_FILES, REPORT_PAGE, ReportResult, build_report, run_notices
from ga_nas.report.evolution import Distribution, ParameterEvolution, parameter_evolution, search_space_of
from ga_nas.report.plots import PLOT_FILES, run_plots
from ga_nas.storage.reader import RunSnapshot, read_run

__all__ = [
    "PLOT_FILES",
    "REPORT_FILES",
    "REPORT_PAGE",
    "Distribution",
    "ParameterEvolution",
    "ReportResult",
    "RunSnapshot",
    "build_report",
    "parameter_evolution",
    "read_run",
    "run_notices",
    "run_plots",
    "search_space_of",
]
