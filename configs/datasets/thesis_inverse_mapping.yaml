# Pasterkamp (1997) Sec. 4.3.3: the inverse mapping from side force and aligning moment to the
# friction coefficient, learned from the Delft Tyre Model at a constant load of 4000 N, for
# positive slip angles and friction levels up to 1.2. 100 random training points on that
# surface, a small random validation part, and a regular test grid. No measurement noise (the
# thesis used model values). The thesis' 5-2 network reached an error std of 0.0038 (train)
# and 0.0138 (test).
name: thesis_inverse_mapping
description: TVD3 tyre at Fz = 4000 N, alpha in (0, 0.25] rad, friction scale (LMUY) in (0.1, 1.2]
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
    friction: {uniform: [0.1, 1.2]}
    Fz: 4000
    split: train
  - name: val
    kind: random
    n: 25
    alpha: {uniform: [0.0, 0.25]}
    friction: {uniform: [0.1, 1.2]}
    Fz: 4000
    split: val
  - name: test
    kind: grid
    alpha: {linspace: [0.0125, 0.25, 20]}
    friction: {linspace: [0.1, 1.2, 12]}
    Fz: 4000
    split: test
output:
  path: datasets/thesis_inverse_mapping.parquet
