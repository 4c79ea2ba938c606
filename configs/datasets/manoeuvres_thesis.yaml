# The thesis's vehicle experiment at the level of the signals the car measures (Pasterkamp
# Sec. 5.4.1-5.4.5): the two-track model (Sec. 5.2.1) with the TVD3 Magic Formula tyre drives
# manoeuvres on two road surfaces of mu 0.8 and 0.4 (Sec. 5.4.5: "approximately 0.4 and 0.8"),
# and the MacPherson suspension model (ga_nas.vehicle.suspension) turns the right front
# wheel's tyre forces into the six candidate inputs of Sec. 5.4.5 (the five signals of the right
# wheel's sensors of Sec. 5.4.1 and the left wheel's wishbone angle):
#   steer_wheel      steering-wheel angle [rad]
#   wishbone         the right wheel's wishbone sway angle [rad]
#   wishbone_other   the left wheel's wishbone angle [rad] (the anti-roll bar)
#   kingpin_Fx/Fy    forces at the gauged lower ball joint, wheel-carrier axes [N]
#   link_force       axial force in the steering link [N]
# The labels alpha, mu_u and mu are the tyre's (clean). Test set: Sec. 5.4.4 / Figs. 5.19-5.22
# (and 5.29-5.32): slaloms on high and on low friction, a slalom of increasing steering
# frequency on low friction, lane changes between a high- and a low-friction lane.
# Residuals as the thesis (Sec. 3.3.3): the residual side force and moment do not scale with mu.
#   ga-nas dataset make configs/datasets/manoeuvres_thesis.yaml --force
kind: manoeuvres
name: manoeuvres_thesis
description: >-
  Mid-size FWD car, TVD3 tyres (residuals as the thesis), MacPherson suspension sensors of the
  right front wheel; slaloms, sweeps, lane changes, random steering and circles on mu 0.8 / 0.4
  roads; the thesis's test set (Sec. 5.4.4) as test.
seed: 1997
vehicle: builtin:midsize_fwd
tyre: {residuals: thesis, utilisation: lateral}   # Sec. 3.3.3 residuals; mu_u = Fy / (mu Fz), Eq. 3.22
rate: 100                         # Hz: RK4 step and sample rate (the runs keep every 10th: 10 Hz)
wheels: [FR]                      # the thesis instrumented the right front wheel only
suspension: true
camber: roll                      # the tyre's camber from the roll camber coefficient (Eqs. 5.8-5.9), as the runs
                                  # of docs/thesis_comparison.md; kinematic: the suspension kinematics' camber
                                  # (issue 19; what it changes: docs/thesis_comparison.md, "Issue 19")

manoeuvres:
  # ---- the thesis's test set (Sec. 5.4.4, Figs. 5.19-5.22)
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
    lateral_offset: 3.5
    steer_period: 2.4             # s
    n_changes: 4
    hold: 2.0                     # s in the other lane
    duration: 18

  # ---- training and validation (a seeded fifth of each, in 2 s blocks, is validation)
  - {name: slalom_high_slow, kind: slalom, speed: 20, friction: 0.8, amplitude: 0.05, frequency: 0.3, duration: 20}
  - {name: slalom_high_fast, kind: slalom, speed: 22, friction: 0.8, amplitude: 0.03, frequency: 0.8, duration: 20}
  - {name: slalom_low_slow, kind: slalom, speed: 18, friction: 0.4, amplitude: 0.045, frequency: 0.3, duration: 20}
  - {name: slalom_low_fast, kind: slalom, speed: 20, friction: 0.4, amplitude: 0.03, frequency: 0.8, duration: 20}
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
  - {name: circle_high, kind: constant_steer, speed: 15, friction: 0.8, steer: 0.06, ramp_time: 2, duration: 12}
  - {name: circle_low, kind: constant_steer, speed: 15, friction: 0.4, steer: -0.05, ramp_time: 2, duration: 12}
  - {name: ramp_steer_high, kind: ramp_steer, speed: 20, friction: 0.8, steer_rate: 0.004, duration: 25}
  - {name: ramp_steer_low, kind: ramp_steer, speed: 20, friction: 0.4, steer_rate: -0.003, duration: 25}

validation: {fraction: 0.2, block: 2.0}

# Measurement errors of the sensors (labels alpha, mu, mu_u stay clean). wishbone_other is the
# left wheel's wishbone sensor and carries its errors.
noise:
  steer_wheel: {std: 0.002}       # rad (0.1 deg: the steering-wheel potentiometer)
  wishbone: {std: 0.0005}         # rad (magneto-resistive potentiometer)
  kingpin_Fx: {std: 30}           # N (strain-gauge half bridges)
  kingpin_Fy: {std: 30}           # N
  link_force: {std: 10}           # N (load cell)
  Fy: {std: 30}                   # N   (the tyre signals, for comparison runs on ideal signals)
  Mz: {std: 2}                    # N m
  Fz: {std: 30}                   # N
  Fx: {std: 20}                   # N
  ay: {std: 0.05}                 # m/s^2
sensor_bias:                      # an offset per manoeuvre and sensor (calibration)
  steer_wheel: {std: 0.005}       # rad
  wishbone: {std: 0.001}          # rad
  kingpin_Fx: {std: 20}           # N
  kingpin_Fy: {std: 20}           # N
  link_force: {std: 10}           # N

output:
  path: datasets/manoeuvres_thesis.parquet
