"""Fig. 5.16 of the thesis for the workbench: the suspension network's estimates of Fx, Fy, Mz and Fz on the
test slaloms, and its test RMSE as a share of each force's test range.

    ga-nas dataset make configs/datasets/suspension_slaloms.yaml --force
    ga-nas train --data datasets/suspension_slaloms.parquet \
      --inputs steer_wheel,wishbone,wishbone_other,kingpin_Fx,kingpin_Fy,link_force \
      --outputs Fx,Fy,Fz,Mz --hidden 10 --activation tanh --epochs 300 --restarts 3 --seed 1 --threads 1 \
      --save runs/suspension-net
    python docs/thesis_comparison/fig_5_16.py runs/suspension-net datasets/suspension_slaloms.parquet
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ga_nas.datasets.io import read_dataset
from ga_nas.models import load_network

network = load_network(sys.argv[1])
frame = read_dataset(sys.argv[2]).frame
test = frame[frame["split"] == "test"]
names = list(network.architecture.outputs)
estimate = network.predict(test[list(network.architecture.inputs)].to_numpy())
summary = {}
for j, name in enumerate(names):
    error = estimate[:, j] - test[name].to_numpy()
    rmse = float(np.sqrt(np.mean(error**2)))
    span = float(test[name].max() - test[name].min())
    summary[name] = {"test_rmse": rmse, "test_range": span, "rmse_percent_of_range": 100 * rmse / span}
print(json.dumps(summary, indent=1))

fig = Figure(figsize=(10, 8), dpi=90)
FigureCanvasAgg(fig)
axes = fig.subplots(4, 1, sharex=True)
t = np.arange(len(test)) / 100.0  # the test slaloms one after the other, 100 Hz
for ax, name in zip(axes, ["Fx", "Fy", "Mz", "Fz"], strict=True):
    k = names.index(name)
    ax.plot(t, test[name].to_numpy(), color="black", linewidth=1.0, label="actual")
    ax.plot(t, estimate[:, k], color="tab:blue", linewidth=0.7, label="estimated")
    ax.set_ylabel(f"{name} [{'N m' if name == 'Mz' else 'N'}]")
    ax.grid(True, alpha=0.3)
axes[0].legend(fontsize=8)
axes[-1].set_xlabel("t [s] (test slaloms on mu 0.8, then 0.4)")
fig.suptitle("Suspension network: Fx, Fy, Mz, Fz from the six sensor signals (test set)")
fig.tight_layout()
fig.savefig(Path(__file__).with_name("fig_5_16.png"), format="png")
