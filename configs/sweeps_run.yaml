# The quasi-static sweep experiment of thesis Sec. 5.3.1 (Fig. 5.5), as a GA run: the TVD3 tyre
# swept in slip angle at 2, 4 and 6 kN on a high- and a low-friction surface; train on 2 and
# 6 kN, validate on 3 and 5 kN, test on 4 kN. The network estimates the side slip angle and the utilised friction
# (the thesis derives mu from mu_u, Eq. 3.22). Candidate inputs: the measured Fy, Mz, Fz and
# their load-normalised forms Fy/Fz, Mz/Fz (Eq. 3.26); the GA picks among them, with a small
# bonus for fewer inputs (INI). See docs/worked_example.md.
#   ga-nas run configs/sweeps_run.yaml
name: sweeps
seed: 53
data:
  generate: datasets/tvd3_sweeps_ga.yaml
  inputs: [Fy, Mz, Fz, Fy_Fz, Mz_Fz]
  outputs: [alpha, mu_u]
  split: {column: split}
  scaling: minmax
encoding:
  select_inputs: true
  hidden1: {max: 16}
  hidden2: {max: 8}
  activations: {hidden: [logistic, tanh], output: [linear]}
training: {kind: lm, epochs: 300, restarts: 3}
fitness: {accuracy: inverse_nrmse, INI: 0.05, HNI1: 0.05, HNI2: 0.1}
ga:
  population: 16
  generations: 12
  selection: {kind: tournament, size: 3}
  elitism: 1
  crossover: {kind: one_point, prob: 0.8}
  mutation: {bit_prob: 0.05}
  immigrants: 0.1
runner: {backend: loky, workers: 2, eval_timeout_s: 600, retries: 1}
