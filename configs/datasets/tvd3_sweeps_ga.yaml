# Pasterkamp (1997) Sec. 5.3.1 for a GA run (configs/sweeps_run.yaml, docs/worked_example.md):
# the sweeps of tvd3_sweeps.yaml, train on 2 and 6 kN and test on 4 kN, plus sweeps at 3 and
# 5 kN as the validation set. The GA scores members on validation; drawn from the training
# loads, it would reward networks that learn the two loads by heart (their error at 4 kN is
# ten times their validation error); at loads of their own it selects for interpolation. As on the test trailer, the load
# varies about its set value during a sweep (here +-15 %, 2.5 periods per sweep): a network
# that only ever saw two exact loads has no reason to behave between them. The measured
# signals Fy, Mz and Fz carry sensor noise; alpha and mu (the outputs) stay clean.
name: tvd3_sweeps_ga
description: TVD3 tyre, alpha swept -0.25 -> 0.25 -> -0.25 rad at Fz = 2 to 6 kN, friction scale 1.0 and 0.35; validation at 3 and 5 kN
seed: 531
tyre:
  kind: magic_formula
  tir: builtin:tvd3
  residuals: thesis              # Sec. 3.3.3: residual force and moment independent of friction
parts:
  - name: sweeps
    kind: sweep
    alpha: [-0.25, 0.25]
    n: 101                        # points per leg; there and back: 201 points per sweep
    direction: there_and_back
    Fz: [2000, 3000, 4000, 5000, 6000]
    friction: [1.0, 0.35]         # high- and low-friction track
    load_variation: 0.08          # the load follows Fz (1 + 0.08 sin(...)) during a sweep
split:
  kind: by_value
  column: Fz
  train: [2000, 6000]
  val: [3000, 5000]
  test: [4000]
  tolerance: 490                  # N: the set value +- the load variation (8 % of 6 kN is 480 N)
noise:
  Fy: {std: 20}                   # N
  Mz: {std: 0.5}                  # N m
  Fz: {std: 20}                   # N
output:
  path: datasets/tvd3_sweeps_ga.parquet
