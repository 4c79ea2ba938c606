# The data of the suspension network (Pasterkamp Sec. 5.4.2, Figs. 5.15-5.16): "a series of slalom
# manoeuvres on two road surfaces with different friction coefficient", simulated, with the six
# suspension sensor signals of the right front wheel (ga_nas.vehicle.suspension) and the
# actual tyre forces Fx, Fy, Fz and moment Mz. "The training set and the test set were
# constructed by dividing the data set into two parts": here one slalom per surface is the test
# part, a seeded fifth of the others (2 s blocks) is validation.
#   ga-nas dataset make configs/datasets/suspension_slaloms.yaml --force
#   ga-nas train --data datasets/suspension_slaloms.parquet \
#     --inputs steer_wheel,wishbone,wishbone_other,kingpin_Fx,kingpin_Fy,link_force \
#     --outputs Fx,Fy,Fz,Mz --hidden 10 --activation tanh --epochs 300 --restarts 3 --seed 1 --threads 1
kind: manoeuvres
name: suspension_slaloms
description: >-
  Slaloms of several amplitudes, frequencies and speeds on mu 0.8 and 0.4, the right front
  wheel's suspension sensor signals and tyre forces, 100 Hz.
seed: 542
vehicle: builtin:midsize_fwd
tyre: {residuals: thesis, utilisation: lateral}   # Sec. 3.3.3 residuals; mu_u = Fy / (mu Fz), Eq. 3.22
rate: 100
wheels: [FR]
suspension: true
manoeuvres:
  - {name: slalom_high_a, kind: slalom, speed: 20, friction: 0.8, amplitude: 0.035, frequency: 0.5, duration: 20}
  - {name: slalom_high_b, kind: slalom, speed: 25, friction: 0.8, amplitude: 0.025, frequency: 0.7, duration: 20}
  - {name: slalom_high_c, kind: slalom, speed: 15, friction: 0.8, amplitude: 0.06, frequency: 0.3, duration: 20}
  - {name: slalom_high_d, kind: slalom, speed: 20, friction: 0.8, amplitude: 0.05, frequency: 0.9, duration: 20}
  - {name: slalom_low_a, kind: slalom, speed: 20, friction: 0.4, amplitude: 0.035, frequency: 0.5, duration: 20}
  - {name: slalom_low_b, kind: slalom, speed: 25, friction: 0.4, amplitude: 0.02, frequency: 0.7, duration: 20}
  - {name: slalom_low_c, kind: slalom, speed: 15, friction: 0.4, amplitude: 0.05, frequency: 0.3, duration: 20}
  - {name: slalom_low_d, kind: slalom, speed: 20, friction: 0.4, amplitude: 0.03, frequency: 0.9, duration: 20}
  - {name: slalom_high_test, kind: slalom, split: test, speed: 22, friction: 0.8, amplitude: 0.04, frequency: 0.6, duration: 20}
  - {name: slalom_low_test, kind: slalom, split: test, speed: 18, friction: 0.4, amplitude: 0.04, frequency: 0.6, duration: 20}
validation: {fraction: 0.2, block: 2.0}
noise:
  steer_wheel: {std: 0.002}       # rad
  wishbone: {std: 0.0005}         # rad
  kingpin_Fx: {std: 30}           # N
  kingpin_Fy: {std: 30}           # N
  link_force: {std: 10}           # N
sensor_bias:
  steer_wheel: {std: 0.005}       # rad
  wishbone: {std: 0.001}          # rad
  kingpin_Fx: {std: 20}           # N
  kingpin_Fy: {std: 20}           # N
  link_force: {std: 10}           # N
output:
  path: datasets/suspension_slaloms.parquet
