# Vehicle manoeuvres driven by the two-track model (Pasterkamp Sec. 5.2.1) with the TVD3 Magic
# Formula tyre at each wheel: the kind of data the thesis designed its final network on
# (Sec. 5.4.5: slaloms, a frequency sweep and lane changes on roads of mu 0.8 and 0.4).
# Open-loop steering (the road-wheel angle, positive = left) at constant speed; the road is a
# friction map in earth axes (the car starts at X = Y = 0 heading along +X; Y is to the left).
# Long format: one row per time step and wheel (FL, FR, RL, RR); select the right front
# wheel, the thesis's instrumented one, with wheel == FR (or `wheels: [FR]` here).
#   ga-nas dataset make configs/datasets/manoeuvres.yaml --force
#   ga-nas dataset info datasets/manoeuvres.parquet
kind: manoeuvres
name: manoeuvres
description: >-
  Mid-size FWD car, TVD3 tyres: slaloms, sweeps, lane changes, random steering and circles on
  mu 0.8 / 0.4 roads, mu-split and changing surfaces; the thesis's test set (Sec. 5.4.5) as test.
seed: 1997
vehicle: builtin:midsize_fwd      # ga_nas/data/vehicles/midsize_fwd.yaml, or a path to your own file
rate: 100                         # Hz: RK4 step and sample rate
wheels: [FL, FR, RL, RR]

manoeuvres:
  # ---- the thesis's test set (Sec. 5.4.5, Figs. 5.29-5.32)
  - {name: slalom_high, kind: slalom, split: test, speed: 20, friction: 0.8,
     amplitude: 0.035, frequency: 0.5, duration: 20}
  - {name: slalom_low, kind: slalom, split: test, speed: 20, friction: 0.4,
     amplitude: 0.035, frequency: 0.5, duration: 20}
  - {name: sweep_low, kind: sweep, split: test, speed: 20, friction: 0.4,
     amplitude: 0.03, frequency_start: 0.2, frequency_end: 1.5, duration: 30}
  - name: lane_changes_high_low   # from the high-friction lane to the low one and back, twice
    kind: lane_change
    split: test
    speed: 20
    friction: {kind: lanes, boundaries: [1.75], mu: [0.8, 0.4]}
    lateral_offset: 3.5           # m, as ISO 3888-1: 3.5 m over a transition of 48 m at 20 m/s
    steer_period: 2.4             # s
    n_changes: 4
    hold: 2.0                     # s in the other lane
    duration: 18

  # ---- training (a seeded fifth of each, in 2 s blocks, is validation)
  - {name: slalom_high_slow, kind: slalom, speed: 20, friction: 0.8, amplitude: 0.05, frequency: 0.3, duration: 20}
  - {name: slalom_low_fast, kind: slalom, speed: 20, friction: 0.4, amplitude: 0.03, frequency: 0.8, duration: 20}
  - {name: slalom_medium, kind: slalom, speed: 25, friction: 0.6, amplitude: 0.03, frequency: 0.6, duration: 20}
  - {name: sweep_high, kind: sweep, speed: 20, friction: 0.8, amplitude: 0.04,
     frequency_start: 0.2, frequency_end: 1.5, duration: 30}
  - {name: double_lane_change_high, kind: lane_change, speed: 22, friction: 0.8,
     lateral_offset: 3.5, steer_period: 2.0, n_changes: 2, hold: 1.2}
  - {name: double_lane_change_low, kind: lane_change, speed: 18, friction: 0.4,
     lateral_offset: 3.5, steer_period: 2.6, n_changes: 2, hold: 1.5}
  - name: lane_changes_low_high   # from a low-friction lane to a high one and back
    kind: lane_change
    speed: 20
    friction: {kind: lanes, boundaries: [1.75], mu: [0.4, 0.8]}
    lateral_offset: 3.5
    steer_period: 2.4
    n_changes: 2
    hold: 2.0
  - name: slalom_mu_split         # left wheels on mu 0.8, right wheels on mu 0.4
    kind: slalom
    speed: 20
    friction: {kind: lanes, boundaries: [0.0], mu: [0.4, 0.8]}
    amplitude: 0.02
    frequency: 0.4
    duration: 15
  - {name: random_high, kind: random_steer, speed: 20, friction: 0.8, rms: 0.025, bandwidth: 1.0, duration: 40}
  - {name: random_low, kind: random_steer, speed: 15, friction: 0.4, rms: 0.03, bandwidth: 1.0, duration: 40}
  - name: random_changing_surface # the surface changes along the road
    kind: random_steer
    speed: 20
    friction: {kind: segments, boundaries: [150, 300, 450], mu: [0.8, 0.4, 0.7, 0.5]}
    rms: 0.025
    bandwidth: 0.8
    duration: 30
  - {name: circle_high, kind: constant_steer, speed: 15, friction: 0.8, steer: 0.06, ramp_time: 2, duration: 12}
  - {name: circle_low, kind: constant_steer, speed: 15, friction: 0.4, steer: -0.05, ramp_time: 2, duration: 12}
  - {name: ramp_steer_high, kind: ramp_steer, speed: 20, friction: 0.8, steer_rate: 0.004, duration: 25}
  - {name: ramp_steer_low, kind: ramp_steer, speed: 20, friction: 0.4, steer_rate: -0.003, duration: 25}

validation: {fraction: 0.2, block: 2.0}

# Measurement errors of the measured signals (labels alpha, mu, mu_u stay clean).
noise:
  Fy: {std: 30}                   # N
  Mz: {std: 2}                    # N m
  Fz: {std: 30}                   # N
  Fx: {std: 20}                   # N
  gamma: {std: 0.0005}            # rad
  ay: {std: 0.05}                 # m/s^2
  yaw_rate: {std: 0.002}          # rad/s
  steer: {std: 0.0005}            # rad
sensor_bias:                      # an offset per manoeuvre and sensor (calibration)
  Fy: {std: 20}                   # N
  Mz: {std: 1}                    # N m
  ay: {std: 0.03}                 # m/s^2

output:
  path: datasets/manoeuvres.parquet
