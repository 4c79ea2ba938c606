# NOT the thesis's experiment: the GA run 1 of Sec. 5.4.5 on IDEAL tyre signals (Fy, Mz, Fz, Fx,
# gamma and ay, as a wheel dynamometer would measure them) and five friction levels, two outputs.
# The thesis's own run on the car's suspension signals is configs/thesis_run1.yaml; this one is kept
# for comparison (docs/thesis_comparison.md).
# The first GA run of thesis Sec. 5.4.5 (Figs. 5.23, 5.24): choose the inputs (of six
# candidate signals of the right front wheel), the hidden nodes (at most 16 and 8) and the
# activation of the hidden and output layers (linear, logistic or tanh); population 20,
# 20 generations, INI = 0, HNI1 = 0.05, HNI2 = 0.1 (Eq. 5.12).
# The data: vehicle manoeuvres of the two-track model (configs/datasets/manoeuvres.yaml,
# generated when the run starts), the right front wheel, thinned from 100 Hz to 10 Hz; the
# test set is the thesis's (slaloms on high and low friction, the sweep on low friction,
# lane changes between high and low friction).
#   ga-nas run configs/ideal_signals_run1.yaml
name: ideal-signals-run1
seed: 1
data:
  generate: datasets/manoeuvres.yaml
  where: {wheel: FR}
  every: 10
  inputs: [Fy, Mz, Fz, Fx, gamma, ay]
  outputs: [alpha, mu_u]
  split: {column: split}
  scaling: minmax
encoding:
  select_inputs: true
  hidden1: {max: 16}
  hidden2: {max: 8}
  activations: {hidden: [linear, logistic, tanh], output: [linear, logistic, tanh]}
training: {kind: lm, epochs: 200, restarts: 2}
fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1}
ga:
  population: 20
  generations: 20
  selection: {kind: tournament, size: 3}
  elitism: 1
  crossover: {kind: one_point, prob: 0.8}
  mutation: {bit_prob: 0.05}
  immigrants: 0.1
  stop: {fitness_goal: null, stagnation: null}
runner: {backend: loky, workers: 2, eval_timeout_s: 900, retries: 1}
