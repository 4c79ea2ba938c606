# The spec of tyre_v1.csv / tyre_v1.json: a tyre design dataset written by ga-nas before the
# typed sidecar (commit 6bdf35c); kept to prove such sidecars keep loading.
name: tyre_v1
description: two sweeps of the TVD3 Magic Formula, for the sidecar test
seed: 5
tyre: {kind: magic_formula, tir: builtin:tvd3}
parts:
  - {kind: sweep, alpha: [0.0, 0.2], n: 5, Fz: [3000, 5000]}
split: {kind: by_value, column: Fz, train: [3000], test: [5000], val_fraction: 0.2}
noise:
  Fy: {std: 10}
