"""The HTML page of a run report: one self-contained file (inline CSS, no JavaScript) that shows
the PNGs written next to it."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from datetime import UTC, datetime
from html import escape
from typing import Any

import yaml

from ga_nas.columns import unit_of
from ga_nas.errors import option, python_option, render_options
from ga_nas.report.commands import export_command
from ga_nas.report.plots import ACCURACY_PNG, FITNESS_PNG, PARAMETERS_PNG, PARETO_PNG
from ga_nas.storage.reader import RunSnapshot

#: The generator tag of the page; a folder whose index.html carries it holds a ga-nas report.
GENERATOR = "ga-nas report"

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 78em;
       padding: 0 1em; color: #222; line-height: 1.4; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ddd; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.55em; text-align: left; vertical-align: top; }
th { background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
code, .key { font-family: ui-monospace, SFMono-Regular, Menlo, monospace; font-size: 0.92em; }
.notice { padding: 0.7em 1em; border-radius: 4px; margin: 1em 0; border: 1px solid; }
.notice.finished { background: #eef7ee; border-color: #9c9; }
.notice.progress { background: #fff8e5; border-color: #e5c46b; }
.notice.problem { background: #fdecea; border-color: #e0a39c; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; max-width: 60em; }
.muted { color: #777; }
div.wide { overflow-x: auto; max-width: 100%; }
table.members th, table.members td { padding: 0.25em 0.4em; }
"""


def render_page(snapshot: RunSnapshot, *, notices: Sequence[tuple[str, str]], top: int, version: str,
                name_option: Callable[[str], str] = python_option) -> str:
    """The page of ``snapshot``; ``notices``: ``(kind, text)`` with kind ``finished``/``progress``/``problem``;
    ``name_option``: how the commands on the page name an option (the CLI's flags; see :func:`build_report`)."""
    s = snapshot
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f'<meta name="generator" content="{GENERATOR}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>GA run {escape(s.name)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>GA run <code>{escape(s.name)}</code></h1>",
        f'<p class="muted">{escape(str(s.path))}</p>',
    ]
    for kind, text in notices:
        parts.append(f'<div class="notice {escape(kind)}">{text}</div>')
    parts += _summary(s)
    parts += _best_table(s, top, name_option)
    parts += _figures(s)
    parts += _history_table(s)
    parts += _settings(s)
    if s.problems:
        parts.append("<h2>What could not be read</h2><ul>")
        parts += [f"<li>{escape(p)}</li>" for p in s.problems]
        parts.append("</ul>")
    stamp = datetime.now(UTC).isoformat(timespec="seconds")
    parts.append(f'<p class="muted">Written by ga-nas {escape(version)} at {stamp}.</p></body></html>')
    return "\n".join(parts) + "\n"


# ---------------------------------------------------------------------------------------------
# sections
# ---------------------------------------------------------------------------------------------
def _summary(s: RunSnapshot) -> list[str]:
    info = s.info
    ranking = s.ranking()
    best = ranking[0] if ranking else None
    n_gen = s.n_generations
    rows: list[tuple[str, str]] = [
        ("status", escape(s.status) + (f" ({escape(str(info.stop_reason))})" if info.stop_reason else "")),
        ("generations finished", f"{s.generations_done}" + (f" of {n_gen}" if n_gen is not None else "")),
        ("networks evaluated", f"{len(s.records)} ({s.count('ok')} ok, {s.count('diverged')} diverged, "
                               f"{s.count('failed')} failed)"),
        ("networks kept (weights/)", str(len(s.weights))),
        ("compute", _compute_text(s)),
    ]
    if best is not None:
        arch = best.architecture
        rows.append(("best so far", f"fitness {_num(best.fitness)}, "
                                    f"{escape(arch.describe() if arch else '?')}, {best.n_params} parameters, "
                                    f"found in generation {best.generation}"))
        rows.append(("best key", f'<span class="key">{escape(best.key)}</span>'))
    rows += [
        ("started", escape(str(info.created or "-"))),
        ("finished", escape(str(info.finished or "-"))),
        ("data", escape(str(info.data_source or "-")) + _rows_text(info.data_rows)),
        ("data fingerprint", f'<span class="key">{escape(str(info.data_fingerprint or "-"))}</span>'),
        ("config hash", f'<span class="key">{escape(str(info.config_hash or "-"))}</span>'),
        ("versions", escape(", ".join(f"{k} {v}" for k, v in (info.versions or {}).items()))),
    ]
    out = ["<h2>Run</h2><table>"]
    out += [f"<tr><th>{escape(k)}</th><td>{v}</td></tr>" for k, v in rows]
    out.append("</table>")
    return out


def _compute_text(s: RunSnapshot) -> str:
    """The epochs and CPU seconds of the finished generations (history.csv), and the budget."""
    epochs = sum(g.epochs or 0 for g in s.history)
    cpu = sum(g.cpu_time_s or 0.0 for g in s.history)
    stop = ((s.config.get("ga") or {}).get("stop") or {}) if isinstance(s.config, Mapping) else {}
    budget = f" of the budget ga.stop.max_epochs = {stop['max_epochs']}" if stop.get("max_epochs") else ""
    unrecorded = sum(g.epochs is None for g in s.history)
    note = f" ({unrecorded} generation(s) written before the compute was recorded)" if unrecorded else ""
    return escape(f"{epochs} epochs{budget}, {cpu:.1f} CPU s{note}")


def _rows_text(rows: Any) -> str:
    if not isinstance(rows, Mapping):
        return ""
    return " (" + ", ".join(f"{escape(str(k))} {escape(str(v))}" for k, v in rows.items()) + " rows)"


def _best_table(s: RunSnapshot, top: int, name_option: Callable[[str], str]) -> list[str]:
    ranking = s.ranking()
    out = ["<h2>Best members</h2>"]
    if not ranking:
        return [*out, "<p>No network has been trained yet.</p>"]
    outputs = s.outputs or list(ranking[0].architecture.outputs)
    shown = ranking[:top]
    out.append(
        f"<p>The {len(shown)} fittest of the {len(ranking)} trained networks, ranked by fitness (Eq. 4.14). "
        "The fitness uses the validation errors only; the test errors never reached the search. "
        "Each network is shown with its genome; hover over it for its key.</p>"
    )
    out.append(_export_hint(s, ranking[0], name_option))
    head = ["rank", "network and genome", "inputs", "generation", "fitness", "accuracy", "parameters"]
    head += [f"val RMSE {o} [{unit_of(o) or '-'}]" for o in outputs]
    head += [f"test RMSE {o} [{unit_of(o) or '-'}]" for o in outputs]
    head.append("status")
    out.append('<div class="wide"><table class="members"><tr>'
               + "".join(f"<th>{escape(h)}</th>" for h in head) + "</tr>")
    for rank, record in enumerate(shown, start=1):
        network = _breakable(escape(record.architecture.describe()))
        cells = [
            _td(rank, num=True),
            f'<td title="{escape(record.key)}">{network}<br><span class="key">{_grouped(escape(record.genome))}</span></td>',
            f"<td>{_breakable(escape(', '.join(record.architecture.inputs)))}</td>",
            _td(record.generation, num=True),
            _td(_num(record.fitness), num=True),
            _td(_num(record.accuracy), num=True),
            _td(record.n_params, num=True),
        ]
        for split in ("val", "test"):
            cells += [_td(_error_text(_recorded_error(record, split, o)), num=True) for o in outputs]
        kept = "weights kept" if s.has_weights(record.key) else "weights not kept"
        cells.append(_td(f"{record.status}, {kept}"))
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table></div>")
    return out


def _export_hint(s: RunSnapshot, best: Any, name_option: Callable[[str], str]) -> str:
    """How to export a member: a command that works as written, and what the export does."""
    kept = s.has_weights(best.key)
    command = render_options(export_command(s.path, retrain=not kept), name_option)
    member, retrain = (render_options(option(name), name_option) for name in ("member", "retrain"))
    best_note = ("" if kept else
                 f" (the best member's weights were not kept, so this command has <code>{escape(retrain)}</code>)")
    return (
        f"<p>Export the best member with <code>{escape(command)}</code>{best_note}; another one by adding "
        f"<code>{escape(member)} RANK</code> with its rank from the table. The export writes the member's kept "
        f"network (status: weights kept); a member whose weights were not kept is refused unless "
        f"<code>{escape(retrain)}</code> is added, which trains it again from its recorded seed and exports it "
        "only if it reproduces its recorded errors and fitness.</p>"
    )


def _recorded_error(record: Any, split: str, output: str) -> Any:
    """The recorded RMSE as the journal holds it (a text such as ``n/a`` stays text)."""
    errors = record.errors.get(split) if isinstance(record.errors, Mapping) else None
    return errors.get(output) if isinstance(errors, Mapping) else None


def _error_text(value: Any) -> str | None:
    """An RMSE with 4 decimals, or 3 significant digits below 1e-3 (as narrow as ``0.0234``)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and 0 < abs(value) < 1e-3:
        return f"{value:.3g}"
    return _num(value, 4)


def _breakable(text: str) -> str:
    """Escaped ``text`` that may break after ``-``, ``_`` and ``,`` (so a long name cannot widen its column)."""
    return re.sub(r"([-_,])(?=\w)", r"\1<wbr>", text)


def _grouped(bits: str, size: int = 8) -> str:
    """A genome that may break every ``size`` bits."""
    return "<wbr>".join(bits[i:i + size] for i in range(0, len(bits), size))


def _figures(s: RunSnapshot) -> list[str]:
    final = s.populations[-1].generation if s.populations else None
    pop_text = (f"the population of generation {final}" if final is not None
                else "every network evaluated so far (no generation has finished)")
    figures = [
        (FITNESS_PNG, "Fitness per generation",
         "Maximum and mean fitness of the successive populations, with the range from the least to the most fit "
         "member (cf. Pasterkamp 1997, Fig. 5.24)."),
        (PARAMETERS_PNG, "Evolution of the architecture parameters",
         "Each column is a generation. Bubbles: the share of the population with each number of inputs and hidden "
         "nodes (0 nodes: the layer is absent); the dashed line is the population mean, the red line the "
         "generation's best member. Heat maps: the share of the members using each input and each activation "
         "(hidden activations among the members that have the layer); red dots mark the best member "
         "(cf. Pasterkamp 1997, Fig. 5.23)."),
        (ACCURACY_PNG, "Accuracy against network size",
         f"Validation accuracy against the number of weights and biases of {pop_text}; grey: every network "
         "evaluated in the run, with the most accurate network at each size or smaller; star: the best member."),
        (PARETO_PNG, "Pareto front and its hypervolume",
         "Left: the run's Pareto front (pareto.csv: no evaluated network is at least as good in every objective "
         "and better in one), numbered as the export's member pareto:K counts, and the chosen member "
         "(best Eq. 4.14 fitness). Right: the hypervolume of the accuracy-parameters front of all networks "
         "evaluated up to each generation (reference: accuracy 0 and the largest network of the search space)."),
    ]
    out = []
    for name, heading, caption in figures:
        out.append(f"<h2>{escape(heading)}</h2>")
        out.append(f'<figure><img src="{escape(name)}" alt="{escape(heading)}">'
                   f"<figcaption>{escape(caption)}</figcaption></figure>")
    return out


def _history_table(s: RunSnapshot) -> list[str]:
    out = ["<h2>Generations</h2>"]
    if not s.history:
        return [*out, "<p>No generation has finished yet.</p>"]
    cache = s.fitness_cache
    out.append(
        "<p>Fitness cache on: a network is trained once per run and keeps that fitness.</p>" if cache else
        "<p>Fitness cache off (<code>fitness.cache: false</code>, thesis Sec. 4.3.6): every member of every "
        "generation was trained anew; a key's fitness in a generation is the best of its trainings there, "
        "and its record is its best training of the run.</p>"
    )
    columns = [
        ("generation", "generation", None), ("max_fitness", "max fitness", 5), ("mean_fitness", "mean", 5),
        ("min_fitness", "min", 5), ("std_fitness", "std", 4), ("best_fitness_so_far", "best so far", 5),
        ("unique_fraction", "unique", 3), ("mean_hamming", "mean Hamming", 3), ("n_new_keys", "new networks", None),
        ("cache_hits", "cached", None), ("trainings", "trainings", None), ("failures", "failed", None),
        ("time_s", "time [s]", 3), ("epochs", "epochs", None), ("cpu_time_s", "CPU [s]", 3),
    ]
    out.append("<table><tr>" + "".join(f"<th>{escape(h)}</th>" for _, h, _ in columns) + "<th>best member</th></tr>")
    for generation in s.history:
        row = generation.to_json()
        cells = [_td(_num(row[c], d) if d else row[c], num=True) for c, _, d in columns]
        key = generation.best_key
        record = s.records.get(key)
        arch = record.architecture if record is not None else None
        cells.append(f'<td title="{escape(key)}">{escape(arch.describe() if arch else key)}</td>')
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return out


def _settings(s: RunSnapshot) -> list[str]:
    c = s.config
    if not c:
        return ["<h2>Settings</h2><p>The run's configuration could not be read.</p>"]
    enc, ga, fit, training = (c.get(k) or {} for k in ("encoding", "ga", "fitness", "training"))
    acts = enc.get("activations") or {}
    h1, h2 = enc.get("hidden1") or {}, enc.get("hidden2") or {}
    rows = [
        ("candidate inputs", ", ".join(c.get("data", {}).get("inputs", [])) +
         ("" if enc.get("select_inputs", True) else " (all used: no selection)")),
        ("outputs", ", ".join(c.get("data", {}).get("outputs", []))),
        ("hidden layer 1 nodes", f"{h1.get('min', '?')} to {h1.get('max', '?')}"),
        ("hidden layer 2 nodes", f"{h2.get('min', '?')} to {h2.get('max', '?')}"),
        ("hidden activations", ", ".join(acts.get("hidden", []))),
        ("output activations", ", ".join(acts.get("output", []))),
        ("fitness", f"{fit.get('accuracy', '?')}; INI {fit.get('INI')}, HNI1 {fit.get('HNI1')}, HNI2 {fit.get('HNI2')}"),
        ("GA", f"population {ga.get('population')}, generations {ga.get('generations')}, "
               f"selection {_kind(ga.get('selection'))}, elitism {ga.get('elitism')}, "
               f"crossover {_kind(ga.get('crossover'))}, mutation bit probability "
               f"{(ga.get('mutation') or {}).get('bit_prob')}, immigrants {ga.get('immigrants')}"),
        ("training", f"{training.get('kind')}, {training.get('epochs')} epochs, {training.get('restarts')} restart(s), "
                     f"{(c.get('data') or {}).get('scaling', '?')} scaling"),
        ("seed", str(c.get("seed"))),
    ]
    out = ["<h2>Settings</h2><table>"]
    out += [f"<tr><th>{escape(k)}</th><td>{escape(str(v))}</td></tr>" for k, v in rows]
    out.append("</table>")
    text = yaml.safe_dump(c, sort_keys=False)
    out.append(f"<details><summary>The whole configuration</summary><pre>{escape(text)}</pre></details>")
    return out


def _kind(section: Any) -> str:
    if not isinstance(section, Mapping):
        return "?"
    extra = ", ".join(f"{k} {v}" for k, v in section.items() if k != "kind")
    return f"{section.get('kind', '?')}" + (f" ({extra})" if extra else "")


def _td(value: Any, *, num: bool = False) -> str:
    text = "-" if value is None else escape(str(value))
    return f'<td class="num">{text}</td>' if num else f"<td>{text}</td>"


def _num(value: Any, digits: int = 5) -> str | None:
    """A number with ``digits`` decimals (significant digits below 1e-3); a text as written (a
    journal's ``n/a`` shows as ``n/a``, not as ``nan``); ``None`` (shown ``-``) for anything else."""
    if isinstance(value, str):
        return value
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return None
    if not math.isfinite(value):
        return str(value)
    return f"{value:.{digits}g}" if abs(value) < 1e-3 and value != 0 else f"{value:.{digits}f}".rstrip("0").rstrip(".") or "0"
