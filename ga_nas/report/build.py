"""``build_report``: the HTML report of a run (finished or in progress) with its plots."""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from html import escape
from pathlib import Path

from ga_nas.errors import OutputExistsError, option, python_option
from ga_nas.report.files import check_folder, write_files
from ga_nas.report.html import GENERATOR, render_page
from ga_nas.report.plots import PLOT_FILES, run_plots
from ga_nas.storage.opened import open_run
from ga_nas.storage.reader import RunSnapshot
from ga_nas.storage.records import RunStatus

REPORT_PAGE = "index.html"
REPORT_FILES: tuple[str, ...] = (REPORT_PAGE, *PLOT_FILES)


@dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote.

    Attributes:
        folder: the report folder.
        files: the files written (the page first).
        status: the run's status (``running``, ``finished``, ``stopped``, ``interrupted``).
        generations_done: finished generations.
        n_generations: the planned number of generations (``None`` if unknown).
        notices: what the page says about the state of the run, as plain text.
        problems: what could not be read in the run directory.
    """

    folder: Path
    files: tuple[Path, ...]
    status: str
    generations_done: int
    n_generations: int | None
    notices: tuple[str, ...]
    problems: tuple[str, ...]

    @property
    def page(self) -> Path:
        return self.folder / REPORT_PAGE


def build_report(
    run_dir: str | os.PathLike[str],
    out_dir: str | os.PathLike[str] | None = None,
    *,
    force: bool = False,
    top: int = 10,
    name_option: Callable[[str], str] = python_option,
) -> ReportResult:
    """Write ``index.html`` and its PNGs for the run in ``run_dir`` into ``out_dir``
    (default ``RUN_DIR/report``).

    Works on a finished run and on one in progress (even before its first generation ends);
    reads only. A report folder is rewritten freely; another folder that holds files of these
    names but no ga-nas report is refused unless ``force``.

    The page names a command to export a member, which works as written where ``name_option``
    writes options as the CLI's flags (``ga-nas report`` passes ``ga_nas.cli.app.flag_of``);
    the default writes an option's parameter name (:func:`ga_nas.errors.python_option`), as a
    message read from Python does.

    Raises:
        CheckpointError: ``run_dir`` is not a run directory.
        OutputExistsError: the folder holds other files of the report's names (without ``force``).
    """
    snapshot = open_run(run_dir, strict=False).snapshot  # a damaged configuration is a notice, not an error
    folder = Path(out_dir) if out_dir is not None else snapshot.directory.report_dir
    check_folder(folder)
    if not force:
        _check_overwrite(folder)
    notices = run_notices(snapshot)
    from ga_nas import __version__

    html_notices = [(kind, re.sub(r"`([^`]+)`", r"<code>\1</code>", escape(text))) for kind, text in notices]
    page = render_page(snapshot, notices=html_notices, top=top, version=__version__, name_option=name_option)
    files = {REPORT_PAGE: page.encode("utf-8"), **run_plots(snapshot)}
    written = write_files(folder, files)
    return ReportResult(
        folder=folder,
        files=tuple(written),
        status=snapshot.status,
        generations_done=snapshot.generations_done,
        n_generations=snapshot.n_generations,
        notices=tuple(t for _, t in notices),
        problems=tuple(snapshot.problems),
    )


def _check_overwrite(folder: Path) -> None:
    present = [name for name in REPORT_FILES if (folder / name).exists()]
    if not present:
        return
    page = folder / REPORT_PAGE
    try:
        ours = page.is_file() and f'content="{GENERATOR}"' in page.read_text(encoding="utf-8", errors="replace")[:2000]
    except OSError:
        ours = False
    if not ours:
        raise OutputExistsError(
            f"{folder}: already holds {', '.join(present)}, not written by ga-nas report (use {option('force')} to overwrite)"
        )


def run_notices(s: RunSnapshot) -> list[tuple[str, str]]:
    """What to say about the state of the run: ``(kind, text)``, kind ``finished``/``progress``/``problem``."""
    done, planned = s.generations_done, s.n_generations
    of = f" of {planned}" if planned is not None else ""
    running_gen = [r for r in s.records.values() if r.generation >= done]
    pending = (f" {len(running_gen)} network(s) of generation {done} were evaluated after it and are in the counts "
               "and the best-member table, not in the figures.") if running_gen else ""
    notes: list[tuple[str, str]] = []
    reason = s.info.stop_reason
    if s.status is RunStatus.FINISHED:
        notes.append(("finished", f"Finished after {done} generation(s)" + (f" (stop: {reason})." if reason else ".")))
    elif s.status is RunStatus.RUNNING:
        notes.append(("progress", f"In progress: {done}{of} generation(s) finished; a process is writing this run, "
                                  "so the page shows the run as it was when it was written." + pending))
    elif s.status.resumable:
        how = "Stopped" if s.status is RunStatus.STOPPED else "Interrupted (the process that wrote the run is gone)"
        notes.append(("progress", f"{how} after {done}{of} generation(s); continue it with "
                                  f"`ga-nas resume {s.path}`." + pending))
    else:
        notes.append(("problem", f"The run's status is {s.status!r}; {done}{of} generation(s) finished."))
    if done == 0:
        notes.append(("progress", "No generation has finished yet: there is no fitness history and no population "
                                  f"to plot; {len(s.records)} network(s) have been evaluated so far."))
    if s.problems:
        notes.append(("problem", f"{len(s.problems)} problem(s) reading the run directory; see the end of the page."))
    return notes
