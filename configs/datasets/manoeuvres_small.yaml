# A small, fast manoeuvre dataset (a few seconds of driving, 50 Hz, the right front wheel
# only) for trying the vehicle model and for tests. See manoeuvres.yaml for the full set.
#   ga-nas dataset make configs/datasets/manoeuvres_small.yaml --force
kind: manoeuvres
name: manoeuvres_small
description: slaloms and a lane change on mu 0.8 / 0.4, right front wheel, 50 Hz
seed: 3
vehicle: builtin:midsize_fwd
rate: 50
wheels: [FR]
manoeuvres:
  - {name: slalom_high, kind: slalom, split: test, speed: 20, friction: 0.8, amplitude: 0.035, frequency: 0.5, lead_in: 0.5, duration: 6}
  - {name: slalom_low, kind: slalom, speed: 20, friction: 0.4, amplitude: 0.035, frequency: 0.5, lead_in: 0.5, duration: 6}
  - name: lane_change_high_low
    kind: lane_change
    speed: 20
    friction: {kind: lanes, boundaries: [1.75], mu: [0.8, 0.4]}
    lateral_offset: 3.5
    steer_period: 2.4
    lead_in: 0.5
  - {name: random_low, kind: random_steer, speed: 15, friction: 0.4, rms: 0.03, bandwidth: 1.0, lead_in: 0.5, duration: 6}
validation: {fraction: 0.25, block: 1.0}
noise:
  Fy: {std: 30}
  Mz: {std: 2}
  ay: {std: 0.05}
output:
  path: datasets/manoeuvres_small.parquet
