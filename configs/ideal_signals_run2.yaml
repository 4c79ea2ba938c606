# NOT the thesis's experiment: the GA run 2 of Sec. 5.4.5 on IDEAL tyre signals (Fy, Mz, Fz, Fx,
# gamma and ay, as a wheel dynamometer would measure them) and five friction levels, two outputs.
# The thesis's own run on the car's suspension signals is configs/thesis_run2.yaml; this one is kept
# for comparison (docs/thesis_comparison.md).
# The second GA run of thesis Sec. 5.4.5 (Figs. 5.25, 5.26): after run 1 showed that a linear
# output layer is needed and tanh and logistic hidden layers do equally well, only the inputs
# and the hidden nodes are searched (at most 32 and 8), with tanh hidden layers and a linear
# output; population 20, 20 generations, the same fitness (Eq. 5.12). The thesis's outcome:
# one hidden layer of 30 nodes. Same data as configs/ideal_signals_run1.yaml.
#   ga-nas run configs/ideal_signals_run2.yaml
name: ideal-signals-run2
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
  hidden1: {max: 32}
  hidden2: {max: 8}
  activations: {hidden: [tanh], output: [linear]}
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
