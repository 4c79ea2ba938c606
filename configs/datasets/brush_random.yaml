# The brush tyre model (Pasterkamp Sec. 3.2) on random operating points: slip angles of both
# signs, loads of 2 to 6 kN and friction coefficients of 0.2 to 1.2. The tyre is given by its
# cornering stiffness and contact half length at 4 kN (c_p and Q follow, Eqs. 3.1 and 3.7).
name: brush_random
description: brush tyre, random alpha in (-0.2, 0.2] rad, Fz in (2, 6] kN, mu in (0.2, 1.2]
seed: 42
tyre:
  kind: brush
  cornering_stiffness: 60000      # N/rad, |dFy/dalpha| at Fz_nominal
  half_length: 0.07               # m, contact half length a at Fz_nominal
  Fz_nominal: 4000                # N
parts:
  - name: random
    kind: random
    n: 3000
    alpha: {uniform: [-0.2, 0.2]}
    Fz: {uniform: [2000, 6000]}
    friction: {uniform: [0.2, 1.2]}
split: {kind: random, fractions: [0.7, 0.15, 0.15]}
noise:
  Fy: {std: 0.005, relative: true}   # 0.5 % of the range of Fy
  Mz: {std: 0.005, relative: true}
output:
  path: datasets/brush_random.parquet
