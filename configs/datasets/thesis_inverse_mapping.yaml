# Pasterkamp (1997) Sec. 4.3.3: the inverse mapping from side force and aligning moment to the
# friction coefficient, learned from the Delft Tyre Model at a constant load of 4000 N, "for
# positive values of alpha and mu-values ranging from 0 to 1.2". 100 random training points on
# that surface and a regular test grid, no validation set (the thesis names none for this
# experiment; without one the trainer keeps the restart with the lowest training error and
# trains the full epoch count, no early stopping). No measurement noise (the thesis used model
# values). The thesis' 5-2 network reached an error std of 0.0038 (train) and 0.0138 (test).
#
# Friction: the TVD3 tyre's peak coefficient at 4000 N (= FNOMIN) is mu = PDY1 * LMUY =
# 0.8785 * friction, so mu in (0, 1.2] is friction in (0, 1.2 / 0.8785 = 1.3659647]. The lower
# limit is 0 itself, excluded: the Magic Formula divides by LMUY (Bt, A58; Br, 4.E45) and its
# peak Dy = mu Fz is 0 there; every friction > 0 evaluates (a uniform draw never gives its lower
# end). With residuals: thesis the residual force and moment stay those of friction 1 down to
# mu Fz = |Fy(alpha = 0)| = 69.9 N (mu = 0.0175) and shrink to zero with mu below.
#   python bench/inverse_mapping.py        (the figures of docs/benchmarks.md)
name: thesis_inverse_mapping
description: TVD3 tyre at Fz = 4000 N, alpha in (0, 0.25] rad, mu in (0, 1.2] (friction scale in (0, 1.366])
seed: 1997
tyre:
  kind: magic_formula
  tir: builtin:tvd3
  residuals: thesis              # Sec. 3.3.3: residual force and moment independent of friction
parts:
  - name: train
    kind: random
    n: 100
    alpha: {uniform: [0.0, 0.25]}       # (0, 0.25]: alpha = 0 carries no friction information
    friction: {uniform: [0.0, 1.3659647]}   # mu in (0, 1.2]
    Fz: 4000
    split: train
  - name: test
    kind: grid
    alpha: {linspace: [0.0125, 0.25, 20]}
    friction: {linspace: [0.11383039, 1.3659647, 12]}   # mu = 0.1, 0.2, ..., 1.2
    Fz: 4000
    split: test
output:
  path: datasets/thesis_inverse_mapping.parquet
