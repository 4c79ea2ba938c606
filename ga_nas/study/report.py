"""``ga-nas report STUDY``: the study's figures and tables on one HTML page (``STUDY/report/``).

The page is written from the run directories as they are now (a study in progress shows the
runs that have finished, and says how many), next to its PNGs and the CSV tables.
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass
from html import escape
from pathlib import Path
from typing import Any

from ga_nas.errors import OutputExistsError, option
from ga_nas.report.files import check_folder, write_files
from ga_nas.study.figures import study_figures
from ga_nas.study.folder import StudyFolder
from ga_nas.study.read import collect, run_states
from ga_nas.study.tables import study_tables

GENERATOR = "ga-nas study report"
PAGE = "index.html"

_CSS = """body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 78em; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.55em; text-align: left; }
th { background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
img { max-width: 100%; border: 1px solid #eee; } .muted { color: #777; }
.notice { padding: 0.7em 1em; border-radius: 4px; border: 1px solid #e5c46b; background: #fff8e5; }"""

_CAPTIONS = {
    "inputs.png": "How often each candidate input is used: by the winner of each seed (k of N, Wilson interval) "
                  "and in the last populations (the mean over the seeds of each population's share; the interval "
                  "counts the seeds, not the members).",
    "hidden.png": "Node counts per hidden layer (0: the layer is absent).",
    "activations.png": "The share of each activation per layer, among the networks that have the layer.",
    "fitness.png": "The best fitness of every generation, one line per seed, and the median over the seeds.",
    "errors.png": "Test RMSE of each output: the GA's winners and each fixed baseline, one point per seed.",
}
_TABLES = ("summary.csv", "inputs.csv", "activations.csv", "winners.csv", "baselines.csv")


@dataclass(frozen=True)
class StudyReport:
    """What :func:`build_study_report` wrote: the folder, the files (the page first), how many runs it covers."""

    folder: Path
    files: tuple[Path, ...]
    runs_finished: int
    runs: int
    problems: tuple[str, ...]

    @property
    def page(self) -> Path:
        return self.folder / PAGE


def _table(content: bytes) -> str:
    rows = list(csv.reader(io.StringIO(content.decode("utf-8"))))
    if len(rows) < 2:
        return '<p class="muted">(no rows)</p>'
    head = "".join(f"<th>{escape(c)}</th>" for c in rows[0])
    body = []
    for row in rows[1:]:
        cells = []
        for cell in row:
            try:
                number = float(cell)
                cells.append(f'<td class="num">{number:.4g}</td>')
            except ValueError:
                cells.append(f"<td>{escape(cell)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _page(name: str, folder: StudyFolder, info: Any, agg: dict[str, Any], done: int, total: int,
          figures: dict[str, bytes], tables: dict[str, bytes]) -> str:
    parts = [
        f'<!DOCTYPE html><html><head><meta charset="utf-8"><meta name="generator" content="{GENERATOR}">',
        f"<title>study {escape(name)}</title><style>{_CSS}</style></head><body>",
        f"<h1>Study {escape(name)}</h1>",
        f"<p>{escape(str(folder.path))}: seeds {escape(', '.join(map(str, info.seeds)))} "
        f"({escape(info.seed_rule)}); config hash <code>{escape(info.config_hash[:16])}</code>; "
        f"{escape(agg['interval'])}; {escape(agg['quantiles'])}.</p>",
    ]
    if done < total:
        parts.append(f'<p class="notice">{done} of {total} runs have finished; the figures and tables cover '
                     f"those. Continue the study with <code>ga-nas study {escape(str(folder.path))}</code>.</p>")
    for file in figures:
        parts.append(f'<figure><img src="{file}" alt="{file}"><figcaption>{escape(_CAPTIONS[file])}</figcaption></figure>')
    for file in _TABLES:
        parts.append(f"<h2>{escape(file[:-4])}</h2><p class='muted'>tables/{file}</p>{_table(tables[file])}")
    parts.append("</body></html>")
    return "\n".join(parts)


def build_study_report(path: str | os.PathLike[str], out: str | os.PathLike[str] | None = None, *,
                       force: bool = False) -> StudyReport:
    """Write ``index.html``, the PNGs and the CSV tables of the study in ``path`` into ``out``
    (default ``STUDY/report``). A folder that holds an ``index.html`` not written by this
    function is refused unless ``force``."""
    folder = StudyFolder(path)
    info = folder.read()
    target = Path(out) if out is not None else folder.report_dir
    check_folder(target)
    page_path = target / PAGE
    if page_path.exists() and not force:
        head = page_path.read_text(encoding="utf-8", errors="replace")[:2000]
        if f'content="{GENERATOR}"' not in head:
            raise OutputExistsError(f"{target}: already holds {PAGE}, not written by ga-nas report of a study "
                                    f"(use {option('force')} to overwrite)")
    problems: list[str] = []
    agg = collect(folder, info, problems)
    runs = run_states(folder, info)
    done = sum(r.state == "finished" for r in runs)
    figures, tables = study_figures(agg), study_tables(agg)
    page = _page(info.name, folder, info, agg, done, len(runs), figures, tables)
    written = write_files(target, {PAGE: page.encode("utf-8"), **figures, **tables})
    return StudyReport(target, tuple(written), done, len(runs), tuple(problems))
