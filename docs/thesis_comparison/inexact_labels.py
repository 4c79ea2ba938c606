"""Friction labels within +-0.1 (issue 19 point 4): the thesis-run winners' architectures trained on
exact and on inexact mu labels, scored on the test set against both.

The data: ``configs/datasets/manoeuvres_thesis.yaml`` with ``labels: {mu: {offset: 0.1, per: PER}}``
(one offset per road surface, or per manoeuvre, drawn uniformly from [-0.1, 0.1] with the spec's
seed; mu_u stays exact), generated once: the measured labels in ``mu``, the exact in ``mu_exact``.
Each architecture is trained with each of ``--seeds`` (LM, 200 epochs, one initialisation, as the
runs' ``training`` section), on the training manoeuvres thinned to 10 Hz as the runs'
``every: 10``: on the exact labels, and with the same seeds on the measured ones. Printed: the mean |error| of mu
and of the filtered mu (filter 100, 0.3) on the test set at 100 Hz against the exact and against
the measured labels, and the offsets drawn. Nothing is written outside ``--work``. With
``--camber kinematic`` the data has the front tyres' camber from the suspension kinematics.

    python docs/thesis_comparison/inexact_labels.py --work /tmp/labels --per surface
    python docs/thesis_comparison/inexact_labels.py --work /tmp/labels_kin --per surface --camber kinematic
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ga_nas.config.dataset import LabelError
from ga_nas.config.training import LMConfig
from ga_nas.datasets.labels import with_labels
from ga_nas.datasets.make import load_dataset_spec, make_dataset
from ga_nas.estimator.evaluation import load_estimator
from ga_nas.estimator.settings import FilterSettings
from ga_nas.training.session import architecture_from_options, train_file

SPEC = Path(__file__).resolve().parents[2] / "configs" / "datasets" / "manoeuvres_thesis.yaml"
#: The winners of docs/thesis_comparison.md (configs/thesis_run1.yaml, thesis_run2.yaml, seed 1).
WINNERS = {
    "run 1": (("wishbone", "wishbone_other", "kingpin_Fx", "kingpin_Fy", "link_force"), (9,), "logistic", "logistic"),
    "run 2": (("steer_wheel", "wishbone", "kingpin_Fy", "link_force"), (8,), "tanh", "linear"),
}


def _thinned(frame, every: int = 10):
    """Every ``every``-th sample of each manoeuvre (the runs' ``every: 10``)."""
    return frame[frame.groupby("manoeuvre").cumcount() % every == 0].reset_index(drop=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True, help="folder for the data and the networks")
    parser.add_argument("--per", choices=("surface", "manoeuvre"), default="surface")
    parser.add_argument("--offset", type=float, default=0.1)
    parser.add_argument("--seeds", default="1,2,3,4,5", help="seeds of the initial weights, comma-separated")
    parser.add_argument("--camber", choices=("roll", "kinematic"), default="roll", help="the spec's camber")
    args = parser.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)

    spec = load_dataset_spec(SPEC)
    spec = spec.model_copy(update={"labels": {"mu": LabelError(offset=args.offset, per=args.per)},
                                   "camber": args.camber})
    frame, sidecar = make_dataset(spec, spec_path=SPEC)
    files = {}
    for labels in ("exact", "measured"):
        files[labels] = args.work / f"train_{labels}.parquet"
        _thinned(with_labels(frame, labels)).to_parquet(files[labels], index=False)
    test = frame[frame["split"] == "test"]
    settings = FilterSettings(length=100, threshold=0.3)
    config = LMConfig(epochs=200, restarts=1)
    seeds = [int(s) for s in args.seeds.split(",")]
    rows = []
    for run, (inputs, hidden, activation, output_activation) in WINNERS.items():
        arch = architecture_from_options(inputs, ("alpha", "mu_u", "mu"), hidden, activation, output_activation)
        for trained_on, path in files.items():
            errors: dict[str, list[float]] = {}
            for seed in seeds:
                folder = args.work / f"{run.replace(' ', '')}_{trained_on}_{seed}"
                train_file(path, arch, config, seed=seed, save=folder, force=True)
                est = load_estimator(folder).predict(test, filter=settings)
                for scored in ("exact", "measured"):
                    truth = (test["mu_exact"] if scored == "exact" else test["mu"]).to_numpy()
                    for name, column in (("mu", "mu_hat"), ("filtered", "mu_filtered")):
                        error = float(np.mean(np.abs(est[column].to_numpy() - truth)))
                        errors.setdefault(f"{name} vs {scored}", []).append(error)
            row = {"winner": run, "trained on": trained_on}
            row.update({k: f"{np.median(v):.3f} ({min(v):.3f}-{max(v):.3f})" for k, v in errors.items()})
            rows.append(row)
    print(f"camber {args.camber}: gamma {frame['gamma'].min():.4f} .. {frame['gamma'].max():.4f} rad, "
          f"mu (exact) {frame['mu_exact'].min():.3f} .. {frame['mu_exact'].max():.3f}")
    print("offsets drawn:", json.dumps(sidecar.extra["label_errors"]["mu"]["offsets"]))
    keys = list(rows[0])
    print(f"median (min-max) over seeds {args.seeds} of the mean |error| on the {len(test):,} test rows")
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for row in rows:
        print("| " + " | ".join(row[k] for k in keys) + " |")


if __name__ == "__main__":
    main()
