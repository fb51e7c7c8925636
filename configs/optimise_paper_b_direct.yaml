# The thesis's design optimisation (Paper B, "Optimisation of support stiffness at railway
# crossings"; thesis §1 and §3.2) on the study-site vehicle and track over the parametric
# 1:9.25 crossing (configs/parametric_crossing.yaml, 3-D contact), DIRECT fixing: the rail
# pad and an under-sleeper pad (track.trackbed.usp, in series with the Table 6.8 trackbed).
# Both travelling directions at two speeds; P1 (contact stress, plastic flow, RCF) against the
# largest ballast energy (the thesis's settlement driver, Eq. 8.1), each the worst of the four
# cases: a Pareto front (P2 falls with P1 as the rail pad softens, no trade-off between them).
# Ranges: thesis Table 3.1's dynamic pad stiffness (soft 80-200, medium 600-1300 kN/mm);
# USPs of 20-150 kN/mm per bearer end (the site's 53.5). Assumed: 100 and 120 km/h, the
# run from 10 m over 10 m (both wheelsets pass the nose and the bearers after it).
#   vtirun optimise configs/optimise_paper_b_direct.yaml -o paper_b_direct.h5 -j 2
#   vtirun table trials paper_b_direct.h5; vtirun report paper_b_direct.h5 -o direct.html
# About 20 minutes with -j 2 on the 2-core machine (32 trials x 4 cases).
name: Paper B, direct fixing - rail pad and USP
base: parametric_crossing.yaml
variables:
  - path: track.pads.vertical_stiffness
    name: rail_pad_k
    range: {start: 80 kN/mm, stop: 1300 kN/mm, spacing: log}
  - path: track.trackbed.usp
    name: usp_k
    range: {start: 20 kN/mm, stop: 150 kN/mm, spacing: log}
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
  # a rail pad much softer than what is under it lets the rail roll and the fastening work loose
  - {name: pad/usp, expr: "rail_pad_k / usp_k", min: 1.0}
  - {metric: static_deflection, max: 2 mm}
sampler: {kind: tpe, startup_trials: 8}
trials: 32
batch: 4
seed: 1
