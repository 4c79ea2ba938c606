# Your own data: a CSV of generic signals, no tyre in sight. configs/own_data.csv holds 300 rows
# of y = x1 + 0.5 x2 + noise (std 0.05) and a column `noise` that carries nothing about y.
# The GA chooses the inputs (of x1, x2, noise) and the network; the input penalty INI > 0
# (Eq. 4.14) makes the winner leave `noise` out. A small search so that it runs in seconds.
# Written by `ga-nas config init --data configs/own_data.csv --inputs x1,x2,noise --outputs y
# --out configs/own_data.yaml --name own-data`, then made smaller (encoding, ga, training).
# Paths are relative to this file's folder, so it runs from any folder:
#
#   ga-nas run configs/own_data.yaml --run-dir runs/own
#   ga-nas export runs/own --out runs/own/export
#   ga-nas predict runs/own/export configs/own_data.csv --out predictions.csv
#   ga-nas evaluate runs/own/export configs/own_data.csv
name: own-data
seed: 1
data:
  path: own_data.csv
  inputs: [x1, x2, noise]      # candidate inputs: the GA chooses which to use
  outputs: [y]
  split: {fractions: [0.7, 0.15, 0.15]}  # no split column: a random split, seeded by seed
  scaling: minmax
encoding:
  select_inputs: true
  hidden1: {max: 1}            # no hidden layer or one node: the relation is linear
  hidden2: {max: 0}
  activations: {hidden: [logistic, tanh], output: [linear]}
training: {kind: lm, epochs: 50, restarts: 1}
fitness: {accuracy: inverse_nrmse, INI: 0.05, HNI1: 0.05, HNI2: 0.1}
ga:
  population: 12
  generations: 8
  selection: {kind: tournament, size: 3}
  elitism: 1
  crossover: {kind: one_point, prob: 0.8}
  mutation: {bit_prob: 0.2}    # more than the thesis's 0.05: a tiny search space, a short run
  immigrants: 0.1
runner: {backend: loky, workers: 2}
