# A traffic mix on the plain line of Table 7.1 (thesis §8.2): Mark IV coaches hauled
# by a Class 91 locomotive, and some freight. The modelled vehicle is the Mark IV
# coach (Table 6.9: 110 kN static axle load, 1850 kg unsprung mass, 33 m/s); the
# Class 91 carries a 32% higher axle load on a comparable unsprung mass (§8.2; the
# 1850 kg is assumed, as the thesis gives only "comparable"); the freight wagon is
# that of plain_line_freight.yaml (24 t, 80 km/h), read from that file. Each vehicle
# type runs its own VTI simulation and the settlement combines by the law's rule:
#   vtirun simulate configs/plain_line_traffic_mix.yaml -o mix.h5 -j 2
#   vtirun table settlement mix.h5
name: plain line traffic mix (Class 91 + Mark IV, freight)
track:
  rail: {type: 60E1}
  sleepers: {spacing: 0.65 m, count: 60, mass: 285 kg, length: 2.5 m}
  pads:
    vertical_stiffness: 140 kN/mm
    damping: {loss_factor: 0.2, frequency: 300 Hz}
  trackbed:
    both:
      stiffness: 80 kN/mm
      damping: {loss_factor: 0.5, frequency: 80 Hz}
vehicle:                                  # Mark IV coach bogie (Table 6.9)
  speed: 33 m/s
  start: 8 m
  axle_load: 110 kN
  wheelsets:
    - {x: 0 m, mass: 1850 kg}
    - {x: -2.8 m, mass: 1850 kg}
excitation:
  kind: dipped_joint
  position: 20 m
  dip_angle: 4 mrad
  half_length: 0.5 m
solver:
  time_step: 2e-5 s
  distance: 20 m
settlement:
  laws:
    - {name: energy_total_dynamic}
    - {name: guerin}
    - {name: frohling}
  traffic:
    - {name: Mark IV, trains_per_day: 60, axles_per_train: 36}      # nine coaches, the modelled vehicle
    - name: Class 91
      trains_per_day: 60
      axles_per_train: 4
      vehicle:
        speed: 33 m/s
        start: 8 m
        axle_load: 145 kN                  # 32% above the Mark IV (§8.2)
        wheelsets:
          - {x: 0 m, mass: 1850 kg}
          - {x: -3.35 m, mass: 1850 kg}    # Class 91 wheelset spacing (§6.1)
    - {name: freight, mgt_per_year: 2, axle_load: 24 t, vehicle: plain_line_freight.yaml}
