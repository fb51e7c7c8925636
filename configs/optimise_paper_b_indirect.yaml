# The thesis's design optimisation (Paper B) as configs/optimise_paper_b_direct.yaml, for the
# INDIRECT fixing: the crossing panel's bearers (sleepers 17-29) carry the rails on cast
# baseplates (configs/parametric_crossing_indirect.yaml): a hard rail pad on the baseplate
# and a soft baseplate pad under it (§3.2: EVA rail pads over rubber-bonded-cork baseplate
# pads). Ranges: thesis Table 3.1's dynamic stiffness, medium-to-hard rail pads 300-1300 kN/mm
# and baseplate pads 20-140 kN/mm. The plain sleepers either side share the rail pad (vtirun
# has one rail-pad stiffness per track). Same cases and objectives as the direct study.
#   vtirun optimise configs/optimise_paper_b_indirect.yaml -o paper_b_indirect.h5 -j 2
# About 20 minutes with -j 2 on the 2-core machine (32 trials x 4 cases).
name: Paper B, indirect fixing - rail pad and baseplate pad
base: parametric_crossing_indirect.yaml
variables:
  - path: track.pads.vertical_stiffness
    name: rail_pad_k
    range: {start: 300 kN/mm, stop: 1300 kN/mm, spacing: log}
  - path: track.baseplates.pad.vertical_stiffness
    name: baseplate_pad_k
    range: {start: 20 kN/mm, stop: 140 kN/mm, spacing: log}
cases:
  - {name: facing_100kmh, set: {vehicle.speed: 100 km/h, vehicle.start: 10 m, solver.distance: 10 m}}
  - {name: facing_120kmh, set: {vehicle.speed: 120 km/h, vehicle.start: 10 m, solver.distance: 10 m}}
  - name: trailing_100kmh
    set: {vehicle.speed: 100 km/h, vehicle.start: 10 m, solver.distance: 10 m, contact.crossing.direction: trailing}
  - name: trailing_120kmh
    set: {vehicle.speed: 120 km/h, vehicle.start: 10 m, solver.distance: 10 m, contact.crossing.direction: trailing}
objectives:
  - {metric: P1, over_cases: max}
  - {metric: max_ballast_energy, over_cases: max}
constraints:
  - {metric: static_deflection, max: 2 mm}
sampler: {kind: tpe, startup_trials: 8}
trials: 32
batch: 4
seed: 1
