# Settlement under trackbed scatter on the plain line of Table 7.1: eight random
# fields of trackbed stiffness along the panel, lognormal about the base 80 kN/mm
# per sleeper end, COV 0.3, exponential correlation of ln K over 3 m (about five
# sleeper spacings), cess and 6ft ends correlated 0.7. One case per field; the
# percentiles across the cases per sleeper end and for the differential settlement
# between neighbouring sleepers (about a minute with -j 2):
#   vtirun sweep configs/random_trackbed_sweep.yaml -o scatter.h5 -j 2
#   vtirun table settlement --percentiles 5 50 95 scatter.h5 --law guerin --law energy_total
name: plain line, random trackbed stiffness
base: plain_line_60E1.yaml
axes:
  - path: track.trackbed
    name: trackbed
    random_field:
      samples: 8
      cov: 0.3
      correlation_length: 3 m
      correlation: exponential             # exp(-d/L) of ln K; or gaussian: exp(-(d/L)^2)
      side_correlation: 0.7
      seed: 1                              # mean: omitted, so each end's base value (80 kN/mm)
