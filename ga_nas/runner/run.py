"""A GA run from start to finish: :func:`start_run` and :func:`resume_run`.

The pieces, one module each: the generation loop (:mod:`ga_nas.runner.session`), the run's setup
from a configuration or a run directory (:mod:`ga_nas.runner.setup`), the configuration's identity
and what a resume may change (:mod:`ga_nas.storage.identity`), the kept networks
(:mod:`ga_nas.runner.weights`), signals (:mod:`ga_nas.runner.signals`) and the worker pools
(:mod:`ga_nas.runner.pool`). The run directory's files and their typed contents belong to
:mod:`ga_nas.storage`.

Ctrl-C (SIGINT) or SIGTERM asks the run to stop: no further evaluation starts, the running ones
finish and are journaled, and the command prints how to resume. A second Ctrl-C aborts the
running evaluations at once.
"""

from __future__ import annotations

import contextlib
import errno
import os
from collections.abc import Callable, Iterator, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import yaml

from ga_nas import __version__
from ga_nas.atomic import atomic_write_text
from ga_nas.config.run import RunConfig, resolve_run_paths
from ga_nas.errors import CheckpointError, ConfigError, option
from ga_nas.fitness.evaluate import EvaluationContext
from ga_nas.machine import describe as describe_machine
from ga_nas.machine import gram_kernel_of, machine_differences, machine_record, unpinned_warnings
from ga_nas.runner.dask_pool import DaskPool, probe_scheduler
from ga_nas.runner.data import load_run_data, record_split
from ga_nas.runner.guards import check_sizes, cost_warnings
from ga_nas.runner.pool import InlinePool, LokyPool
from ga_nas.runner.preflight import check_scheduler, preflight
from ga_nas.runner.progress import Progress, RunSummary, Silent
from ga_nas.runner.reporting import load_data_reported, report_warnings
from ga_nas.runner.session import Session
from ga_nas.runner.setup import new_setup, setup_of
from ga_nas.runner.signals import Aborted, StopFlag, maybe_stop_on_signals
from ga_nas.storage import RunDirectory
from ga_nas.storage.identity import config_document, config_hash
from ga_nas.storage.opened import OpenedRun, open_run
from ga_nas.storage.reader import missing_from_journal
from ga_nas.storage.records import RunStatus
from ga_nas.storage.run_info import RunInfo

__all__ = ["Progress", "RunSummary", "default_run_dir", "resume_run", "start_run"]


def _pool_factory(config: RunConfig, context: EvaluationContext, progress: Progress) -> Callable[[], Any]:
    runner = config.runner

    def make() -> Any:
        if runner.backend == "loky":
            return LokyPool(runner.workers, context, timeout_s=runner.eval_timeout_s, retries=runner.retries)
        if runner.backend == "dask":
            pool = DaskPool(
                context, address=runner.scheduler, n_workers=runner.workers,
                timeout_s=runner.eval_timeout_s, retries=runner.retries, dashboard_address=runner.dashboard,
            )
            report_warnings(progress, pool.kernel_warnings())
            return pool
        return InlinePool(context, retries=runner.retries)

    return make


# ---------------------------------------------------------------------------------------------
# a new run
# ---------------------------------------------------------------------------------------------
def default_run_dir(config: RunConfig, root: Path = Path("runs")) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    path = root / f"{config.name}-{stamp}"
    n = 1
    while path.exists():
        n += 1
        path = root / f"{config.name}-{stamp}-{n}"
    return path


def start_run(
    config: RunConfig,
    run_dir: str | Path | None = None,
    *,
    config_path: str | Path | None = None,
    progress: Progress | None = None,
    trainer: Any = None,
    handle_signals: bool = True,
    data_cache: str | Path | None = None,
) -> RunSummary:
    """Start a new run of ``config`` (a :class:`RunConfig`) in ``run_dir`` (default
    ``runs/<name>-<time>``). A config file is loaded with
    ``ga_nas.config.load_config(path, RunConfig)``.

    ``data_cache``: a folder where data generated from ``data.generate`` is kept and read back
    (the runs of a study generate it once; :class:`ga_nas.datasets.cache.DatasetCache`).

    Raises:
        TypeError: ``config`` is not a :class:`RunConfig` (a path, a mapping).
    """
    if not isinstance(config, RunConfig):
        hint = (
            "load the file with ga_nas.config.load_config(path, RunConfig) and pass the result"
            if isinstance(config, str | os.PathLike) else
            "validate a mapping with ga_nas.config.validate(RunConfig, mapping)"
            if isinstance(config, Mapping) else "build one with ga_nas.config.load_config(path, RunConfig)"
        )
        raise TypeError(f"start_run(config=...): expected a ga_nas.config.run.RunConfig, got {type(config).__name__} "
                        f"{config!r:.80}; {hint}")
    stop = StopFlag(abort_at_once=True)  # until the run directory is written
    with maybe_stop_on_signals(stop, progress or Silent(), handle_signals):
        return _start_run(config, run_dir, config_path=config_path, progress=progress, trainer=trainer, stop=stop,
                          data_cache=None if data_cache is None else Path(data_cache))


def _start_run(
    config: RunConfig, run_dir: str | Path | None, *, config_path: str | Path | None, progress: Progress | None,
    trainer: Any, stop: StopFlag, data_cache: Path | None = None,
) -> RunSummary:
    base = Path(config_path).parent if config_path else Path.cwd()
    config = resolve_run_paths(config, base)
    # Everything that can be wrong with the inputs is found before the run directory exists.
    check_scheduler(config.runner, probe_scheduler)  # in seconds, before the data is made
    check_sizes(config)  # before the genome layout and the data are made
    shown = progress or Silent()
    data = load_data_reported(shown, config.data, lambda: load_run_data(config.data, seed=config.seed, config_dir=base,
                                                                         data_cache=data_cache))
    setup = new_setup(config, data, trainer=trainer)
    check_sizes(config, data.n_rows["train"])  # the networks' estimate with the data's rows
    report_warnings(shown, cost_warnings(config, setup.layout, data.n_rows["train"]))
    rd = RunDirectory(run_dir if run_dir is not None else default_run_dir(config))
    doc = config_document(config)
    machine = machine_record()
    report_warnings(shown, unpinned_warnings(config.runner.backend, machine["kernels"]))
    info = RunInfo(
        name=config.name, created=datetime.now(UTC).isoformat(timespec="seconds"), config_hash=config_hash(config),
        config=doc, data_fingerprint=data.fingerprint, data_source=data.source, data_rows=data.n_rows,
        data_utilisation=data.utilisation, data_digest=data.digest, genome_length=setup.layout.length,
        versions=_versions(), machine=machine, status=RunStatus.RUNNING,
        present=frozenset({"data_utilisation"}),  # written even when None (the sidecar says nothing)
    )
    preflight(config, data, rd.path)
    stop.abort_at_once = False  # from here a signal is a request to stop at a safe point
    if stop.requested:
        raise Aborted  # asked to stop before anything was written
    rd.create(yaml.safe_dump(doc, sort_keys=False), info)
    record_split(rd, data)
    session = Session(setup, rd, progress=progress, stop=stop)
    session.fresh()
    return _drive(session, rd)


# ---------------------------------------------------------------------------------------------
# resuming
# ---------------------------------------------------------------------------------------------
def resume_run(
    run_dir: str | Path,
    *,
    generations: int | None = None,
    workers: int | None = None,
    backend: str | None = None,
    scheduler: str | None = None,
    set_values: Mapping[str, Any] | None = None,
    progress: Progress | None = None,
    trainer: Any = None,
    handle_signals: bool = True,
    break_lock: bool = False,
    data_cache: str | Path | None = None,
) -> RunSummary:
    """Continue the run in ``run_dir`` from its last complete checkpoint.

    A finished run is left as it is (unless ``generations`` asks for more); ``generations``
    below those done is refused. ``break_lock``: take over a run lock written on another host.

    Only ``ga.generations``, ``runner.workers``, ``runner.backend``, ``runner.scheduler`` and
    ``runner.dashboard`` may change (``set_values`` takes dotted keys); anything else, or changed
    data, is refused. ``data_cache``: as for :func:`start_run`.
    """
    stop = StopFlag(abort_at_once=True)  # until the run lock is taken: nothing is changed before
    changes: dict[str, Any] = dict(set_values or {})
    for dotted, value in (("ga.generations", generations), ("runner.workers", workers),
                          ("runner.backend", backend), ("runner.scheduler", scheduler)):
        if value is not None:
            changes[dotted] = value
    with maybe_stop_on_signals(stop, progress or Silent(), handle_signals):
        return _resume_run(RunDirectory(run_dir), changes, progress=progress, trainer=trainer, stop=stop,
                           break_lock=break_lock, data_cache=None if data_cache is None else Path(data_cache))


def _resume_run(
    rd: RunDirectory, changes: dict[str, Any], *, progress: Progress | None, trainer: Any, stop: StopFlag,
    break_lock: bool, data_cache: Path | None = None,
) -> RunSummary:
    asked = changes.get("ga.generations")
    run = open_run(rd, changes=changes)  # refuses a change a resume may not make, before anything else
    info = run.info
    done = run.reader.generations_done()
    if asked is not None and asked < done:
        raise ConfigError(
            f"resume {option('generations')} {asked}: {rd.path} has {done} generation(s) done; "
            f"give at least {done} (or leave {option('generations')} out)"
        )
    planned = (info.config or {}).get("ga", {}).get("generations") if isinstance(info.config, Mapping) else None
    if info.status == RunStatus.FINISHED and asked in (None, planned):
        return _finished_summary(run)  # nothing to do: change nothing, not even run.json
    check_scheduler(run.valid_config.runner, probe_scheduler)
    # the Gauss-Newton kernel the run computed with, for this process and its workers: a resumed
    # run goes on as it started (runs recorded before the kernel was chosen: torch's)
    with gram_kernel_of(info.machine):
        return _continue(run, changes, progress=progress, trainer=trainer, stop=stop, break_lock=break_lock,
                         data_cache=data_cache)


def _continue(run: OpenedRun, changes: dict[str, Any], *, progress: Progress | None, trainer: Any, stop: StopFlag,
              break_lock: bool, data_cache: Path | None) -> RunSummary:
    rd, info = run.directory, run.info
    setup = setup_of(run, progress=progress, trainer=trainer, data_cache=data_cache)
    new_machine = _say_machine(progress or Silent(), info)
    preflight(setup.config, setup.data, rd.path)
    lock = rd.lock()
    stop.abort_at_once = False  # from here a signal is a request to stop at a safe point
    # held from here to the end of the run (released by _drive)
    lock.acquire(break_lock=break_lock, on_break=(progress or Silent()).message)
    try:
        record_split(rd, setup.data)
        session = Session(setup, rd, progress=progress, stop=stop)
        _restore(session, run)
    except BaseException:
        lock.release()
        raise
    resumed_on = None if new_machine is None else [*(info.resumed_on or ()), new_machine]
    return _drive(session, rd, update_config=changes, lock=lock, resumed_on=resumed_on)


def _restore(session: Session, run: OpenedRun) -> None:
    """Put ``session`` where the run was: its newest good checkpoint plus the journal after it."""
    rd = run.directory
    shown = session.progress
    _, damaged = rd.checkpoints().latest()
    for problem in damaged:
        # kept under another name: the resumed run writes a new file of the same generation
        moved = rd.checkpoints().quarantine(problem.path)
        shown.message(f"warning: {problem}; moved aside to {moved.name}")
    # with every checkpoint damaged (or none written yet) the run starts at generation 0 and
    # the journal provides the evaluations already made
    removed = rd.journal().repair_torn_tail()
    if removed:
        shown.message(f"{rd.journal_path.name}: dropped a record cut short ({removed} bytes)")
    for problem in rd.journal().quarantine():
        shown.message(f"warning: {problem}; moved to {rd.journal_damaged_path.name}")
    resume = run.reader.resume_state()
    checkpoint, state = resume.checkpoint, resume.state
    if checkpoint is not None and state is not None:
        if state.config_hash != config_hash(session.config):
            raise CheckpointError(f"{checkpoint.path}: written for another configuration")
        if state.data_fingerprint != session.setup.data.fingerprint:
            raise CheckpointError(f"{checkpoint.path}: written for other data")
        added = session.restore(state, resume.journal)
        where = f"generation {checkpoint.generation} ({checkpoint.path.name})"
        lost = missing_from_journal(state, resume.journal)
        for record in lost:  # no evaluation is lost for good: the checkpoint holds them
            session.journal.append(record.to_json())
        if lost:
            shown.message(f"{rd.journal_path.name}: wrote back {len(lost)} record(s) of the checkpointed "
                          f"generations that {checkpoint.path.name} holds and the journal had lost")
    else:
        session.fresh()
        added = session.absorb_journal(resume.journal)
        where = "generation 0 (no checkpoint yet)"
    shown.message(f"resuming {rd.path} at {where}; {added} evaluation(s) of the interrupted generation are in the journal")


def _say_machine(shown: Progress, info: RunInfo) -> dict[str, Any] | None:
    """One line when the run resumes on a machine other than the one it started on; that
    machine's record if run.json does not hold it yet (``None`` otherwise)."""
    here = machine_record()
    differences = machine_differences(info.machine, here)
    if not differences:
        return None
    shown.message(
        f"note: this run started on {describe_machine(info.machine)}, this machine is {describe_machine(here)} "
        f"({'; '.join(differences)}): its results agree with a run made here within the tolerance of "
        "docs/operations.md (machines), not necessarily to the bit"
    )
    seen = any(not machine_differences(m, here) for m in info.resumed_on or ())
    return None if seen else here


def _finished_summary(run: OpenedRun) -> RunSummary:
    info = run.info
    best = None
    if isinstance(info.best, Mapping):
        best = run.snapshot.records.get(str(info.best.get("key")))
    return RunSummary(
        run_dir=run.path, status=RunStatus.FINISHED, stop_reason=info.stop_reason,
        generations=int(info.generations or 0), evaluations=int(info.evaluations or 0), best=best,
    )


# ---------------------------------------------------------------------------------------------
# driving a session
# ---------------------------------------------------------------------------------------------
def _drive(session: Session, rd: RunDirectory, *, update_config: Mapping[str, Any] | None = None, lock: Any = None,
           resumed_on: list[dict[str, Any]] | None = None) -> RunSummary:
    if lock is None:
        lock = rd.lock()
        lock.acquire()
    with lock, _folder_named(rd):
        if resumed_on is not None:
            rd.update_info(resumed_on=resumed_on)
        if update_config:
            doc = config_document(session.config)
            rd.update_info(config=doc)
            atomic_write_text(rd.config_path, yaml.safe_dump(doc, sort_keys=False))
        rd.update_info(status=RunStatus.RUNNING, pid=os.getpid())
        try:
            summary = session.run(_pool_factory(session.config, session.setup.context, session.progress))
        except BaseException:
            with contextlib.suppress(OSError):  # a full disk: readers go by the lock, not this word
                rd.update_info(status=RunStatus.INTERRUPTED, pid=None)
            raise
        rd.update_info(
            status=summary.status,
            stop_reason=summary.stop_reason,
            finished=datetime.now(UTC).isoformat(timespec="seconds") if summary.status is RunStatus.FINISHED else None,
            pid=None,
            generations=summary.generations,
            evaluations=summary.evaluations,
            best=None if summary.best is None else summary.best.brief(),
        )
    return summary


@contextlib.contextmanager
def _folder_named(rd: RunDirectory) -> Iterator[None]:
    """A run directory that became unwritable while the run went on (``chattr +i``, permissions,
    a read-only remount) is named as such, not by the file that happened to be written."""
    try:
        yield
    except OSError as exc:
        inside = exc.filename is not None and Path(exc.filename).resolve().is_relative_to(rd.path.resolve())
        if exc.errno not in (errno.EPERM, errno.EACCES, errno.EROFS) or not inside:
            raise
        name = Path(exc.filename).resolve().relative_to(rd.path.resolve())
        raise CheckpointError(
            f"{rd.path}: the run directory cannot be written ({name}: {exc.strerror}); make it writable again "
            f"(its permissions, chattr -i, a read-only mount), then continue with `ga-nas resume {rd.path}`"
        ) from None


def _versions() -> dict[str, str]:
    # DEAP's version from its distribution metadata: only evolution imports DEAP (import contracts)
    import platform
    from importlib.metadata import version

    import numpy
    import pandas
    import torch

    return {"ga_nas": __version__, "torch": torch.__version__, "deap": version("deap"), "numpy": numpy.__version__,
            "pandas": pandas.__version__, "python": platform.python_version()}
