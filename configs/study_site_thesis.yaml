# The thesis's study site (§6.1-6.5, Tables 6.1, 6.8, 6.9) as its model must have been
# built to give its Table 6.8 agreement with the geophones (Table 6.7). Vertical model;
# the same track over the measured crossing slices is configs/uk_crossing_thesis.yaml.
# Down line, Zone 2, right-hand crossing, 56E1 rail, 001E concrete bearers at 0.71 m
# (0.295 x 0.165 m, 2500 kg/m^3: 335 kg at 2.75 m, 394 kg for the long bearers),
# rail pads 70 kN/mm (loss factor 0.3), trackbed loss factor 1.0, Mark IV coach at
# 33 m/s: unsprung 1850 kg, bogie 2469 kg, half of the 34300 kg body, primary 1.035 and
# secondary 0.484 kN/mm, 110 kN axles. Bearers 2-7 of the thesis are sleepers 21-26.
#
# Assumptions (effect on the cess peak displacement at bearers 2-7, and on P1/P2, from
# `python scripts/study_site_thesis.py`; figures in notes/issue-13-progress.md):
# A1 Table 6.8 is the ballast alone and the USP is in series with it. §6.3.2 says the
#    reference 22.9 kN/mm already contains the USP, but then no model of this track gives
#    Table 6.7's 1.21 mm at the reference bearer: a Winkler beam (56E1, 0.71 m, pads
#    70 kN/mm) on 22.9 kN/mm ends puts 0.90 mm under a 55 kN wheel; on 22.9 and 53.5 in
#    series (16.0 kN/mm) it puts 1.20 mm. Effect: see the header figures below.
# A2 The measured peak is read at vtirun's sleeper-end spring (L/sqrt(12) from the centre);
#    the geophone's place on the bearer is not given (±10% at a rigid bearer's end).
# A3 Rigid bearers with the adjacent track's roll stiffness on the long bearers (§6.5).
# A4 One bogie (two axles) instead of the four axles under which the peak was taken
#    (§6.3.2); measured +0.0..0.3% (notes/issue-13-diagnosis.md).
# A5 The crossing is a prescribed vertical wheel trajectory (dip angles and lengths, and
#    the casting's section properties, are illustrative, not the thesis's).
# Loss factors are converted to viscous damping at 300 Hz (pads) and 60 Hz (trackbed).
name: study site as the thesis modelled it, Mark IV at 33 m/s (Tables 6.1, 6.8, 6.9)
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
    # A3: rigid bearers; the long bearers (19-27) carry the adjacent track as roll
    # stiffness only (§6.2.3: "when the rigid model is used the roll additional is
    # sufficient"), sum k_i d_i^2 over the adjacent 3.24 m part's two ends (d = 0.685 and
    # 2.555 m from the joint, its ends taken equal to this bearer's, 6ft nearer the joint)
    adjacent_track:
      roll_stiffness: [0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m,
                       0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m,
                       112226 kN*m, 112226 kN*m, 113984 kN*m, 107443 kN*m, 93816 kN*m, 99113 kN*m,
                       167537 kN*m, 60022 kN*m, 112226 kN*m,
                       0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m,
                       0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m, 0 kN*m]
  pads:
    vertical_stiffness: 70 kN/mm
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
    # A1: Table 6.8 read as the ballast's stiffness K0, with the 53.5 kN/mm USP (§6.3.2)
    # in series under every end (see the header)
    usp: 53.5 kN/mm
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
