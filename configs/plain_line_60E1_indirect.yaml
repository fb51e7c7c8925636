# The indirect-fixing variant of configs/plain_line_60E1.yaml (direct fixing, 140 kN/mm
# pads): the same track, vehicle and run, with a baseplate at every rail seat (thesis
# §3.2, "indirect fastening": a hard EVA rail pad in series with a soft baseplate pad,
# Table 3.1). The pads are chosen so that in series they give the direct fixing's
# static stiffness, 600 x 180 / (600 + 180) = 138 kN/mm: comparing the two runs shows
# what the baseplate's own mass and its second resilient layer change.
# Assumed (not in the thesis): the rail pad 600 kN/mm (Table 3.1's hard pad); the
# baseplate pad 180 kN/mm (Table 3.1's 90-140 kN/mm per 140 x 140 mm pad, on a larger
# baseplate); a 12 kg cast baseplate 0.35 m across the track (its roll inertia is then
# mass * width^2 / 12); loss factors as the direct fixing's pads.
name: plain line 60E1, indirect fixing (baseplates)
track:
  rail: {type: 60E1}
  sleepers:
    spacing: 0.65 m
    count: 60
    mass: 285 kg
    length: 2.5 m
  pads:
    vertical_stiffness: 600 kN/mm
    damping: {loss_factor: 0.2, frequency: 300 Hz}
  baseplates:
    mass: 12 kg
    width: 0.35 m
    pad:
      vertical_stiffness: 180 kN/mm
      damping: {loss_factor: 0.2, frequency: 300 Hz}
  trackbed:
    both:
      stiffness: 80 kN/mm
      damping: {loss_factor: 0.5, frequency: 80 Hz}
vehicle:
  speed: 100 km/h
  start: 6 m
  axle_load: 200 kN
  wheelsets:
    - {x: 0 m, mass: 1500 kg}
excitation: {kind: smooth}
solver:
  time_step: 2e-5 s
  distance: 20 m
