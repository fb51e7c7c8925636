# The indirect-fixing variant of configs/parametric_crossing.yaml (3-D contact; direct
# fixing there, 70 kN/mm pads): the bearers of the crossing panel, sleepers 17 to 29
# (x = 12.07 to 20.59 m, the nose tip at 16.32 m), carry the rails on baseplates; the
# plain-line sleepers either side keep the direct fixing, on rail pads of 500 kN/mm
# (a hard pad, as under the baseplates). Under a baseplate a hard rail pad (500 kN/mm)
# sits in series with a soft baseplate pad (80 kN/mm), 69 kN/mm together, close to the
# direct variant's 70 kN/mm; laterally 800 and 800 kN/mm give its 400 kN/mm (dampers
# likewise). thesis §3.2 ("indirect fastening", Table 3.1): UK crossings of 60E1 rail are
# usually fixed indirectly, with hard (EVA) rail pads and very soft baseplate pads.
# Assumed (not in the thesis): the stiffnesses above, a 12 kg cast baseplate 0.35 m
# across the track (roll inertia mass * width^2 / 12); everything else as in
# configs/parametric_crossing.yaml.
name: parametric 1:9.25 crossing on baseplates, Mark IV at 33 m/s, facing (3-D contact)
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
    lateral_stiffness: 800 kN/mm
    lateral_damping: 480 kN*s/m
  baseplates:
    sleepers: [17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29]
    mass: 12 kg
    width: 0.35 m
    pad:
      vertical_stiffness: 80 kN/mm
      damping: {loss_factor: 0.3, frequency: 300 Hz}
      lateral_stiffness: 800 kN/mm
      lateral_damping: 480 kN*s/m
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
    design: {n: 9.25, topping: 5 mm, topping_length: 0.3 m, flangeway: 41 mm, nose_tip: 0.12 m}
    position: 16.2 m
    hand: RH
    direction: facing
excitation: {kind: smooth}
solver:
  time_step: 2e-5 s
  distance: 20 m
