# Pasterkamp (1997) Sec. 5.3.1: quasi-static slip-angle sweeps at 2, 4 and 6 kN on a high- and
# a low-friction surface. Train on 2 and 6 kN (15 % of those rows held out for validation),
# test on 4 kN: the network must interpolate in the load. As on the test trailer, the load
# varies about its set value during a sweep (here +-15 %, 2.5 periods per sweep): a network
# that only ever saw two exact loads has no reason to behave between them. The measured
# signals Fy, Mz and Fz carry sensor noise; alpha and mu (the outputs) stay clean.
name: tvd3_sweeps
description: TVD3 tyre, alpha swept -0.25 -> 0.25 -> -0.25 rad at Fz = 2, 4, 6 kN, friction scale 1.0 and 0.35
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
    Fz: [2000, 4000, 6000]
    friction: [1.0, 0.35]         # high- and low-friction track
    load_variation: 0.15          # the load follows Fz (1 + 0.15 sin(...)) during a sweep
split:
  kind: by_value
  column: Fz
  train: [2000, 6000]
  test: [4000]
  tolerance: 1000                 # N: the set value +- the load variation
  val_fraction: 0.15
noise:
  Fy: {std: 20}                   # N
  Mz: {std: 0.5}                  # N m
  Fz: {std: 20}                   # N
output:
  path: datasets/tvd3_sweeps.parquet
