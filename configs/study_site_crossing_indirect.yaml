# The indirect-fixing variant of configs/study_site_crossing.yaml (vertical model; direct
# fixing there, 70 kN/mm pads), for comparing the two fixings (Paper B): every bearer
# carries the rails on baseplates, a hard rail pad (500 kN/mm) in series with a soft
# baseplate pad (80 kN/mm), 69 kN/mm together, close to the direct file's 70 kN/mm.
# thesis §3.2 ("indirect fastening", Table 3.1): hard (EVA) rail pads over very soft
# baseplate pads are the UK's indirect fixing (there used with 60E1 crossings; the study
# site itself, 56E1, is fixed directly). Assumed (not in the thesis): these stiffnesses,
# a 12 kg cast baseplate 0.35 m across the track (roll inertia mass * width^2 / 12).
# Everything else, and its assumptions, as in configs/study_site_crossing.yaml.
name: study site crossing on baseplates, Mark IV at 33 m/s (Table 6.9)
track:
  rail: {type: 56E1}
  rail_sections:
    - rail: right
      stations:
        - {x: 14.2 m}
        - {x: 15.0 m, mass: 90 kg/m, area: 115 cm^2, i_vertical: 4500 cm^4}
        - {x: 18.5 m, mass: 110 kg/m, area: 140 cm^2, i_vertical: 6000 cm^4}
        - {x: 20.0 m}
  six_foot_side: right
  sleepers:
    spacing: 0.71 m
    count: 45
    mass: [335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg,
           335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 394 kg,
           394 kg, 394 kg, 394 kg, 394 kg, 394 kg, 394 kg, 394 kg, 394 kg, 335 kg, 335 kg,
           335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg, 335 kg,
           335 kg, 335 kg, 335 kg, 335 kg, 335 kg]
    length: 2.75 m
  pads:
    vertical_stiffness: 500 kN/mm
    damping: {loss_factor: 0.3, frequency: 300 Hz}
  baseplates:
    mass: 12 kg
    width: 0.35 m
    pad:
      vertical_stiffness: 80 kN/mm
      damping: {loss_factor: 0.3, frequency: 300 Hz}
  trackbed:
    cess:
      stiffness:
        table:
          x: [14.2 m, 14.91 m, 15.62 m, 16.33 m, 17.04 m, 17.75 m, 18.46 m, 19.17 m]
          value: [22.9 kN/mm, 23.1 kN/mm, 21.1 kN/mm, 18.2 kN/mm, 20.4 kN/mm, 44.8 kN/mm, 9.8 kN/mm, 22.9 kN/mm]
      damping: {loss_factor: 1.0, frequency: 60 Hz}
    six_foot:
      stiffness:
        table:
          x: [14.2 m, 14.91 m, 15.62 m, 16.33 m, 17.04 m, 17.75 m, 18.46 m, 19.17 m]
          value: [22.9 kN/mm, 28.1 kN/mm, 28.1 kN/mm, 13.8 kN/mm, 6.4 kN/mm, 26.6 kN/mm, 16.6 kN/mm, 22.9 kN/mm]
      damping: {loss_factor: 1.0, frequency: 60 Hz}
  rail_damping: {ratios: [0.01, 0.01], frequencies: [100 Hz, 2000 Hz]}
vehicle:
  speed: 33 m/s
  start: 6 m
  axle_load: 110 kN
  wheelsets:
    - {x: 0 m, mass: 1850 kg}
    - {x: -2.6 m, mass: 1850 kg}
  bogies:
    - x: -1.3 m
      mass: 2469 kg
      wheelsets: [0, 1]
      primary: {stiffness: 1.035 kN/mm, damping: 5 kN*s/m, half_span: 1.0 m}
  car_body:
    mass: 17150 kg
    secondary: {stiffness: 0.484 kN/mm, damping: 10 kN*s/m, half_span: 1.0 m}
excitation:
  kind: crossing
  rail: right
  transfer: 16.55 m
  wing_angle: 4 mrad
  wing_length: 0.4 m
  nose_length: 0.3 m
solver:
  time_step: 2e-5 s
  distance: 20 m
# Settlement (Chapter 8): Eq. 8.1 with the thesis's A1, A2, A3 drives the long-term
# loop; Guerin and Eq. 7.2 are reported alongside. The traffic is an assumption
# (the thesis gives none): 60 trains a day of a Class 91 + 9 Mark IV + DVT set,
# taken as 48 axles of the modelled Mark IV axle.
settlement:
  laws:
    - {name: energy_total_dynamic}
    - {name: guerin}
    - {name: energy_total}
  traffic:
    - {trains_per_day: 60, axles_per_train: 48}
  long_term:
    target_days: 365
    first_block_mgt: 2
    max_increment: 0.5 mm
