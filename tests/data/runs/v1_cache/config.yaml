name: small
seed: 11
data:
  path: null
  generate:
    name: small
    description: ''
    seed: 5
    tyre:
      kind: brush
      c_p: null
      Q: null
      cornering_stiffness: 60000.0
      half_length: 0.07
      Fz_nominal: 4000.0
      camber_force_ratio: 0.0
      camber_moment_ratio: 0.0
      carcass_stiffness_x: null
      carcass_stiffness_y: null
      carcass_eps_x: 1.0
      carcass_eps_y: 1.0
      fx_offset: 0.0
      utilisation: lateral
    parts:
    - name: random
      split: null
      kind: random
      n: 240
      alpha:
        uniform:
        - -0.15
        - 0.15
      Fz:
        uniform:
        - 2000.0
        - 6000.0
      friction:
        uniform:
        - 0.3
        - 1.1
      gamma: 0.0
      kappa: 0.0
    noise: {}
    bias: {}
    split:
      kind: random
      fractions:
      - 0.6
      - 0.2
      - 0.2
    output:
      path: null
      format: null
  inputs:
  - Fy
  - Mz
  - Fz
  outputs:
  - alpha
  - mu_u
  split:
    kind: column
    column: split
  scaling: minmax
  where: {}
  every: 1
encoding:
  select_inputs: true
  code: binary
  hidden1:
    min: 0
    max: 3
  hidden2:
    min: 0
    max: 1
  activations:
    hidden:
    - logistic
    - tanh
    output:
    - linear
    - tanh
training:
  epochs: 8
  restarts: 2
  device: cpu
  dtype: float64
  scaling: minmax
  init: nguyen_widrow
  goal: 0.0
  max_time_s: null
  chunk_rows: null
  restart_batch: null
  kind: lm
  mu: 0.001
  mu_dec: 0.1
  mu_inc: 10.0
  mu_max: 10000000000.0
  min_grad: 1.0e-07
  max_fail: 6
fitness:
  accuracy: inverse_nrmse
  INI: 0.05
  HNI1: 0.05
  HNI2: 0.1
  cache: true
ga:
  population: 6
  generations: 2
  selection:
    kind: tournament
    size: 2
  elitism: 1
  hall_of_fame: 10
  crossover:
    kind: one_point
    prob: 0.8
  mutation:
    bit_prob: 0.1
  immigrants: 0.2
  stop:
    fitness_goal: null
    stagnation: null
  objectives:
  - accuracy
  - n_params
runner:
  backend: inline
  workers: 1
  scheduler: local
  eval_timeout_s: 60.0
  retries: 1
  dashboard: null
storage:
  keep_checkpoints: 3
  keep_best: 2
