# The second GA run of Pasterkamp Sec. 5.4.5 (Figs. 5.25, 5.26) on the signals the car measures:
# after run 1 showed that the output layer must be linear and that tanh and logistic hidden
# layers do equally well, only the inputs and the hidden nodes are searched (at most 32 and 8),
# with tanh hidden layers and a linear output; population 20, 20 generations, the same fitness
# (Eq. 5.12). The thesis's outcome: one hidden layer of 30 nodes. Same data, inputs and outputs
# as configs/thesis_run1.yaml; comparison with the thesis: docs/thesis_comparison.md.
#   ga-nas run configs/thesis_run2.yaml --workers 2
name: thesis-run2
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
  hidden1: {max: 32}
  hidden2: {max: 8}
  activations: {hidden: [tanh], output: [linear]}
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
# the operators above are the workbench's own: the thesis states none (docs/thesis_comparison.md,
# difference 11); hidden1 may be 0 (no hidden layer; the thesis: "one or possibly two hidden layers",
# difference 10)
runner: {backend: loky, workers: 2, eval_timeout_s: 900, retries: 1}
