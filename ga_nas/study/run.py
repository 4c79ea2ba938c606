"""A study from start to finish: :func:`run_study` (``ga-nas study``).

One config over ``N`` seeds (:mod:`ga_nas.study.plan`), and the fixed baselines over the same
seeds; every run an ordinary run directory (:mod:`ga_nas.study.execute`); then the aggregates
(:mod:`ga_nas.study.aggregate`) into ``study.json``, ``tables/`` and ``figures/``.

**Resumable as a whole.** The same call on the same folder (or :func:`continue_study` on the
folder alone) reuses the finished runs, resumes the stopped or killed ones and starts the missing
ones; the result equals a study run straight through. ``seeds`` may grow (the study gains runs),
not shrink; baselines may be added. A config whose :func:`~ga_nas.study.plan.study_hash` differs
from the folder's is refused, naming the keys that differ. Everything the inputs can be refused
for is found before the folder is written; a new study whose first run fails on its data leaves
no folder behind.
"""

from __future__ import annotations

import contextlib
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ga_nas.config import validate
from ga_nas.config.run import RunConfig, resolve_run_paths
from ga_nas.errors import CheckpointError, ConfigError, GaNasError, OutputExistsError, option
from ga_nas.report.files import write_files
from ga_nas.storage.identity import config_document
from ga_nas.study.execute import Outcome, RunJob, SilentStudy, Spread, StudyProgress, job_action, run_jobs
from ga_nas.study.figures import study_figures
from ga_nas.study.folder import StudyFolder, StudyInfo, StudyRun
from ga_nas.study.plan import (
    SEED_RULE,
    Baseline,
    baseline_config,
    changed_keys,
    study_hash,
    study_seeds,
    with_changes,
)
from ga_nas.study.read import collect, run_states
from ga_nas.study.tables import study_tables


@dataclass(frozen=True)
class StudyResult:
    """How a call of :func:`run_study` ended.

    ``status``: ``finished`` (every run finished, the aggregates written) or ``stopped`` (by a
    signal; continue with the same call). ``actions``: how many runs were started, resumed and
    reused. ``files``: what was written besides the run directories and ``study.json``.
    """

    folder: Path
    status: str
    runs: tuple[StudyRun, ...]
    aggregates: dict[str, Any] | None
    actions: dict[str, int]
    spread: Spread
    wall_s: float
    files: tuple[Path, ...] = ()


def default_study_dir(config: RunConfig, root: Path = Path("runs")) -> Path:
    """``runs/<name>-study``: a fixed name, so that the same command continues the same study."""
    return root / f"{config.name}-study"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _existing(folder: StudyFolder, config: RunConfig, seeds: tuple[int, ...]) -> StudyInfo | None:
    """The folder's study if it is this config's (refusing another config's, or fewer seeds)."""
    if not folder.exists():
        if folder.path.exists() and (not folder.path.is_dir() or any(folder.path.iterdir())):
            raise OutputExistsError(f"{folder.path}: exists and is not a study folder (no study.json); "
                                    f"choose a new or empty {option('out')}")
        return None
    info = folder.read()
    if info.config_hash != study_hash(config):
        changed = changed_keys(info.config, config_document(config)) or ["the config"]
        raise ConfigError(f"{folder.study_json}: the study was started with another config (changed: "
                          f"{', '.join(changed)}); continue it with the config it was started with, or choose "
                          f"another {option('out')}")
    if len(seeds) < len(info.seeds):
        raise ConfigError(f"{option('seeds')} {len(seeds)}: {folder.path} has {len(info.seeds)} seeds; "
                          f"give at least {len(info.seeds)} (a study gains seeds, it does not lose them)")
    return info


def _jobs(folder: StudyFolder, config: RunConfig, seeds: Sequence[int],
          baselines: Sequence[Baseline]) -> tuple[list[RunJob], list[dict[str, Any]]]:
    jobs: list[RunJob] = []
    for seed in seeds:
        jobs.append(RunJob(seed, folder.run_dir(seed), with_changes(config, {"seed": seed}, f"seed {seed}")))
    named: list[dict[str, Any]] = []
    for baseline in baselines:
        slug = baseline.slug(config)
        named.append({"name": slug, **baseline.to_json()})
        for seed in seeds:
            seeded = with_changes(config, {"seed": seed}, f"seed {seed}")
            jobs.append(RunJob(seed, folder.baseline_dir(slug, seed), baseline_config(seeded, baseline), slug))
    return jobs, named


def _merge_baselines(stored: Sequence[Any], given: Sequence[Baseline]) -> list[Baseline]:
    out = [Baseline.from_json(b) for b in stored]
    return out + [b for b in given if b not in out]


def run_study(
    config: RunConfig,
    seeds: int,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    runs_at_once: int | None = None,
    baselines: Sequence[Baseline] = (),
    config_path: str | Path | None = None,
    progress: StudyProgress | None = None,
) -> StudyResult:
    """Run ``config`` over ``seeds`` seeds (and ``baselines`` over the same seeds) into ``out``
    (default ``runs/<name>-study``), or continue the study already there.

    ``workers``: processes for the whole study (default ``runner.workers``), spread over the runs
    as :class:`~ga_nas.study.execute.Spread` says: ``runs_at_once`` runs at a time (default as many
    as there are workers), the workers shared among them. ``config_path``: the file ``config`` was
    read from (its relative paths are relative to it).
    """
    started = time.perf_counter()
    shown = progress or SilentStudy()
    base = Path(config_path).parent if config_path else Path.cwd()
    config = resolve_run_paths(config, base)
    seed_list = study_seeds(config, seeds)
    n_workers = config.runner.workers if workers is None else workers
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise ConfigError(f"{option('workers')} {n_workers!r}: give at least one worker")
    if runs_at_once is not None and (isinstance(runs_at_once, bool) or not isinstance(runs_at_once, int)
                                     or not 1 <= runs_at_once <= n_workers):
        raise ConfigError(f"{option('runs_at_once')} {runs_at_once!r}: give 1 .. {n_workers} (the workers)")
    folder = StudyFolder(out if out is not None else default_study_dir(config))
    info = _existing(folder, config, seed_list)
    chosen = _merge_baselines(info.baselines if info else (), baselines)
    jobs, named = _jobs(folder, config, seed_list, chosen)
    actions = [(job, job_action(job)) for job in jobs]  # refusals before anything is written
    counts = {a: sum(1 for _, b in actions if b == a) for a in ("start", "resume", "reuse")}
    spread = Spread.of(n_workers, counts["start"] + counts["resume"], runs_at_once)
    spread = Spread(spread.runs_at_once, spread.workers_per_run, config.runner.backend)  # resumed runs too
    if counts["reuse"]:
        shown.message(f"{folder.path}: {counts['reuse']} finished run(s) reused")
    made = not folder.path.exists()
    folder.path.mkdir(parents=True, exist_ok=True)
    lock = folder.lock()
    try:
        lock.acquire()
    except CheckpointError:
        if made:
            shutil.rmtree(folder.path, ignore_errors=True)
        raise CheckpointError(f"{folder.path}: another ga-nas study process is working in this study folder; "
                              "wait for it to end or stop it first") from None
    with lock:
        now = _now()
        study = (info or StudyInfo(name=config.name, created=now, updated=now, config_hash=study_hash(config),
                                   config=config_document(config), seeds=(), seed_rule=SEED_RULE,
                                   config_path=None if config_path is None else str(config_path),
                                   versions=_versions()))
        study = study.with_(seeds=seed_list, baselines=tuple(named), status="running", updated=now, aggregates=None,
                            runs=tuple(StudyRun(j.seed, folder.relative(j.run_dir), j.baseline) for j in jobs))
        folder.write(study)
        try:
            outcome = run_jobs(actions, spread, logs=folder.log_path, progress=shown, data_cache=folder.data_dir)
        except GaNasError:
            _forget_if_new(folder, made, jobs)
            raise
        return _conclude(folder, study, outcome, spread, counts, made, jobs, started)


def _forget_if_new(folder: StudyFolder, made: bool, jobs: Sequence[RunJob]) -> None:
    """A new study none of whose runs was written leaves nothing behind (the inputs were bad)."""
    if made and not any(job.run_dir.exists() for job in jobs):
        with contextlib.suppress(OSError):
            shutil.rmtree(folder.path)


def _conclude(folder: StudyFolder, study: StudyInfo, outcome: Outcome, spread: Spread, counts: dict[str, int],
              made: bool, jobs: Sequence[RunJob], started: float) -> StudyResult:
    runs = tuple(run_states(folder, study))
    finished = bool(runs) and all(r.state == "finished" for r in runs)
    wall = time.perf_counter() - started
    execution = {"runs_at_once": spread.runs_at_once, "workers_per_run": spread.workers_per_run,
                 "started": counts["start"], "resumed": counts["resume"], "reused": counts["reuse"], "wall_s": round(wall, 3)}
    files: list[Path] = []
    aggregates = None
    if outcome.error is None and finished:
        aggregates = collect(folder, study)
        files += write_files(folder.tables_dir, study_tables(aggregates))
        files += write_files(folder.figures_dir, study_figures(aggregates))
    status = "finished" if aggregates is not None else "stopped"
    folder.write(study.with_(runs=runs, status=status, updated=_now(), aggregates=aggregates, execution=execution))
    if outcome.error is not None:
        if made and not any(job.run_dir.exists() for job in jobs):
            folder.lock_path.unlink(missing_ok=True)
            _forget_if_new(folder, made, jobs)
        raise outcome.error
    return StudyResult(folder.path, status, runs, aggregates, {k: counts[k] for k in counts}, spread, wall, tuple(files))


def continue_study(
    path: str | Path,
    *,
    seeds: int | None = None,
    workers: int | None = None,
    runs_at_once: int | None = None,
    baselines: Sequence[Baseline] = (),
    progress: StudyProgress | None = None,
) -> StudyResult:
    """Continue the study in the folder ``path`` with the config it was started with (``seeds``:
    default the folder's; more adds runs)."""
    folder = StudyFolder(path)
    info = folder.read()
    config = validate(RunConfig, info.config, str(folder.study_json))
    return run_study(config, len(info.seeds) if seeds is None else seeds, out=folder.path, workers=workers,
                     runs_at_once=runs_at_once, baselines=baselines, progress=progress)


def _versions() -> dict[str, str]:
    from ga_nas import __version__

    return {"ga_nas": __version__}
