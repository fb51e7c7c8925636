# A small design optimisation (vtirun optimise): rail-pad and trackbed stiffness under the
# freight wheelsets of plain_line_freight.yaml (Table 6.3) over its dipped joint, at two
# speeds. The vertical model has no under-sleeper-pad layer: the trackbed stiffness here
# stands for the USP and the ballast in series (1/k = 1/k_usp + 1/k_ballast). Two
# objectives, so the result is a Pareto front: P2 (the joint's low-frequency force, the
# worst of the two speeds) against the ballast energy (the settlement driver, weighted
# towards the usual 80 km/h). About a minute with -j 2:
#   vtirun optimise configs/optimise_pad_trackbed.yaml -o opt.h5 -j 2
#   vtirun table trials opt.h5; vtirun table forces opt.h5 --by case
name: pad and trackbed stiffness at a dipped joint
base: plain_line_freight.yaml
variables:
  - path: track.pads.vertical_stiffness
    name: pad_k
    range: {start: 30 kN/mm, stop: 1000 kN/mm, spacing: log}
  - path: track.trackbed.both.stiffness
    name: trackbed_k
    range: {start: 40 kN/mm, stop: 150 kN/mm, spacing: log}
cases:
  # from 18 m over 12 m: both wheelsets pass the joint at 26 m and the sleepers behind it
  - {name: 60kmh, weight: 1, set: {vehicle.speed: 60 km/h, vehicle.start: 18 m, solver.distance: 12 m}}
  - {name: 80kmh, weight: 2, set: {vehicle.speed: 80 km/h, vehicle.start: 18 m, solver.distance: 12 m}}
objectives:
  - {metric: P2, over_cases: max}
  - {metric: max_ballast_energy, over_cases: mean}
constraints:
  # a pad much softer than its support lets the rail roll and the fastening work loose
  - {name: pad/trackbed, expr: "pad_k / trackbed_k", min: 0.5}
  - {metric: max_displacement, max: 2 mm}
sampler: {kind: tpe, startup_trials: 8}
trials: 16
batch: 4
seed: 1
