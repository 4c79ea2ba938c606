# The tyre network of the series form of Pasterkamp Fig. 5.17 (issue 19, point 3): the second of two
# networks in series, suspension signals -> Fx, Fy, Fz, Mz -> alpha, mu_u, mu. Trained, as the
# thesis's tyre networks were, on the tyre's own signals (the data's Fx, Fy, Fz, Mz, with the
# sensor noise of configs/datasets/manoeuvres_thesis.yaml: 20, 30, 30 N and 2 N m), not on a
# suspension network's estimates of them. Everything else is configs/thesis_run2.yaml: the same
# data (the right front wheel of the same training manoeuvres, every tenth sample, the same
# split), outputs, encoding, training, fitness and GA. Candidate inputs: the four forces and the
# load-normalised Fy/Fz, Mz/Fz (Eq. 3.26), derived from the forces (in the series: from their
# estimates). The series against the merged network: docs/thesis_comparison.md, "Series against merged".
#   ga-nas run configs/thesis_series_tyre.yaml --workers 1
name: thesis-series-tyre
seed: 1
data:
  generate: datasets/manoeuvres_thesis.yaml
  where: {wheel: FR}
  every: 10
  inputs: [Fy, Mz, Fz, Fx, Fy_Fz, Mz_Fz]
  outputs: [alpha, mu_u, mu]
  split: {column: split}
  scaling: minmax
encoding:
  select_inputs: true
  hidden1: {max: 32}
  hidden2: {max: 8}
  activations: {hidden: [tanh], output: [linear]}
training: {kind: lm, epochs: 200, restarts: 1}   # one initialisation per member, as thesis_run2.yaml
fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1, cache: true}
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
