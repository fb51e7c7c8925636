# configs/study_site_thesis.yaml (the study site as the thesis modelled it: its header
# states the assumptions A1-A5) over the measured slices of a UK 56E1 1:9.25 cast
# crossing (../shared/data/uk_crossing, not shipped with vtirun: this scenario needs that
# folder), as configs/uk_crossing_facing.yaml. Table 6.9's rail-pad lateral stiffness
# (60 kN/mm) and trackbed lateral stiffness (40 kN/mm); its lateral trackbed damping
# ("25% of the values in Table 6.8", which are stiffnesses) is read as Table 5.3's
# 240 kN*s/m. The wheel is S1002 (the thesis's UK profile is not available here), and the
# crossing is 1:9.25 where the site's is 1:13. `python scripts/study_site_thesis.py --3d`
# runs it with one variant per assumption.
name: study site as the thesis modelled it on the UK 1:9.25 crossing slices, facing (3-D contact)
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
    lateral_stiffness: 60 kN/mm       # Table 6.9
    lateral_damping: 240 kN*s/m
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
    lateral: {stiffness: 40 kN/mm, damping: 240 kN*s/m}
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
      primary: {stiffness: 1.035 kN/mm, damping: 5 kN*s/m, half_span: 1.0 m,
                lateral_stiffness: 1.8 kN/mm, longitudinal_stiffness: 1.8 kN/mm}
  car_body:
    mass: 17150 kg
    secondary: {stiffness: 0.484 kN/mm, damping: 10 kN*s/m, half_span: 1.0 m}
contact:
  model: profiles
  wheel: S1002
  rail: 56E1
  inclination: "1:20"
  gauge: 1435 mm
  back_to_back: 1360 mm
  friction: 0.4
  crossing:
    slices: ../../shared/data/uk_crossing/uk_crossing.slcs
    position: 16.28 m          # the data's transfer (x = 0.27 m) at the study site's 16.55 m
    hand: RH
    direction: facing
excitation: {kind: smooth}
solver:
  time_step: 2e-5 s
  distance: 20 m
