# The first GA run of Pasterkamp Sec. 5.4.5 (Figs. 5.23, 5.24) on the signals the car measures.
# Candidate inputs: "the 6 available inputs" (Sec. 5.4.5): the five signals of the right front wheel's
# sensors listed in Sec. 5.4.1 (steering-wheel angle, wishbone angle, the two king-pin forces, the
# steering-link force) and the left wheel's wishbone angle (travel "at both front wheels", Sec. 5.4.1).
# Outputs: alpha, mu_u and mu (the merged network of Fig. 5.17, the three outputs of
# Figs. 5.18-5.22). The GA chooses the inputs, the hidden nodes (at most 16 and 8) and the
# activations of the hidden and output layers (linear, logistic or tanh); population 20,
# 20 generations; fitness Eq. 5.12 with INI = 0, HNI1 = 0.05, HNI2 = 0.1.
# The data: configs/datasets/manoeuvres_thesis.yaml (generated when the run starts): two road
# surfaces of mu 0.8 and 0.4, the right front wheel, thinned from 100 Hz to 10 Hz; the test set
# of Sec. 5.4.4 (slalom high, slalom low, slalom of increasing frequency on low, lane changes
# between low and high). Where the workbench departs from the thesis: docs/thesis_comparison.md.
#   ga-nas run configs/thesis_run1.yaml --workers 2
name: thesis-run1
seed: 1
data:
  generate: datasets/manoeuvres_thesis.yaml
  where: {wheel: FR}
  every: 10
  inputs: [steer_wheel, wishbone, wishbone_other, kingpin_Fx, kingpin_Fy, link_force]
  outputs: [alpha, mu_u, mu]
  split: {column: split}
  scaling: minmax
encoding:
  select_inputs: true
  hidden1: {max: 16}
  hidden2: {max: 8}
  activations: {hidden: [linear, logistic, tanh], output: [linear, logistic, tanh]}
training: {kind: lm, epochs: 200, restarts: 1}   # one initialisation per member, as Matlab's trainlm
fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1, cache: true}
# cache: true trains a network once per run and keeps its fitness; the thesis trains every member of
# every generation anew (Sec. 4.3.6, --set fitness.cache=false): 400 trainings instead of about 220,
# and larger winners with a slightly higher fitness (docs/thesis_comparison.md, difference 6: one unrecorded run each)
ga:
  population: 20
  generations: 20
  selection: {kind: tournament, size: 3}
  elitism: 1
  crossover: {kind: one_point, prob: 0.8}
  mutation: {bit_prob: 0.05}
  immigrants: 0.1
  stop: {fitness_goal: null, stagnation: null}
# the operators above (tournament 3, elitism 1, one-point crossover 0.8, bit mutation 0.05, 10 %
# immigrants) are the workbench's own: the thesis states none (docs/thesis_comparison.md, difference 11);
# hidden1 may be 0 (no hidden layer; the thesis: "one or possibly two hidden layers", difference 10);
# three activations in two bits give linear two of four codes (difference 12; docs/study.md)
runner: {backend: loky, workers: 2, eval_timeout_s: 900, retries: 1}
