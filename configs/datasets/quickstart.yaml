# The quick start: a small, fast dataset for trying the workbench (a few thousand rows of the
# TVD3 Magic Formula tyre). Random operating points for training and validation, a regular
# grid for testing; light noise on the measured signals Fy, Mz.
#   ga-nas dataset make configs/datasets/quickstart.yaml --force
#   ga-nas dataset info datasets/quickstart.parquet
name: quickstart
description: TVD3 tyre, alpha in (0, 0.25] rad, Fz in (2, 6] kN, friction scale in (0.2, 1.2]
seed: 7
tyre:
  kind: magic_formula
  tir: builtin:tvd3
  residuals: thesis              # Sec. 3.3.3: residual force and moment independent of friction
parts:
  - name: random
    kind: random
    n: 3000
    alpha: {uniform: [0.0, 0.25]}
    Fz: {uniform: [2000, 6000]}
    friction: {uniform: [0.2, 1.2]}
    split: {kind: random, fractions: [0.8, 0.2, 0.0]}
  - name: grid
    kind: grid
    alpha: {linspace: [0.02, 0.25, 12]}
    Fz: [2000, 4000, 6000]
    friction: {linspace: [0.2, 1.2, 6]}
    split: test
noise:
  Fy: {std: 10}                   # N
  Mz: {std: 0.5}                  # N m
output:
  path: datasets/quickstart.parquet
