# The spec of manoeuvres_v1.csv / manoeuvres_v1.json: a manoeuvre dataset written by ga-nas
# before the typed sidecar (commit 6bdf35c); kept to prove such sidecars keep loading.
kind: manoeuvres
name: manoeuvres_v1
description: one short slalom, right front wheel, for the sidecar test
seed: 3
vehicle: builtin:midsize_fwd
rate: 10
substeps: 5
wheels: [FR]
manoeuvres:
  - {name: slalom, kind: slalom, speed: 20, friction: 0.8, amplitude: 0.035, frequency: 0.5, lead_in: 0.5, duration: 2}
validation: {fraction: 0.25, block: 1.0}
noise:
  Fy: {std: 30}
