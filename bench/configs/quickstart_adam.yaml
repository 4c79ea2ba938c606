# The quick-start search with Adam instead of Levenberg-Marquardt: bench/search_peers.py's third problem
# (issue 22), where a full training (300 full-batch epochs; a median 300: Adam's patience stops fewer than half) is
# long against the first rung (25 epochs). Everything else is configs/quickstart.yaml's.
name: quickstart_adam
seed: 1
data:
  generate:
    name: quickstart
    seed: 7
    tyre: {kind: magic_formula, tir: builtin:tvd3, residuals: thesis}
    parts:
      - name: random
        kind: random
        n: 2500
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
      Fy: {std: 10}          # N
      Mz: {std: 0.5}         # N m
  inputs: [Fy, Mz, Fz]
  outputs: [alpha, mu_u]
  split: {column: split}
  scaling: minmax
encoding:
  select_inputs: true
  hidden1: {max: 16}
  hidden2: {max: 8}
  activations: {hidden: [logistic, tanh], output: [linear]}
training: {kind: adam, epochs: 300, restarts: 1, learning_rate: 0.01, patience: 50}
fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1}
ga:
  population: 16
  generations: 10
  selection: {kind: tournament, size: 3}
  elitism: 1
  crossover: {kind: one_point, prob: 0.8}
  mutation: {bit_prob: 0.05}
  immigrants: 0.1
  stop: {fitness_goal: null, stagnation: null}
runner: {backend: loky, workers: 2, eval_timeout_s: 600, retries: 1}
