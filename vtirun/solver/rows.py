"""The numbered rows of the step kernel's envelope, event and status arrays, declared
once. Plain data (no compiled code is loaded).

Each tuple is the one declaration of its rows, in order; the integer constants are
generated from it (``ENVELOPES.index(name)``), and the compiled kernel freezes them,
so the kernel, the solver's result and the start values name a row the same way.
The 3-D contact outputs and table fields are declared the same way in
:mod:`vtirun.solver.contact_outputs`."""

from __future__ import annotations

import math

#: per sleeper end, (len(ENVELOPES), n_e): max displacement [m], max |velocity| [m/s],
#: max |acceleration| [m/s^2], max ballast force [N], max ballast energy F_b*z_b [J],
#: dissipated trackbed damper energy [J], max ballast power F_b*dz_b/dt [W]
ENVELOPES = ("max_displacement", "max_velocity", "max_acceleration", "max_ballast_force",
             "max_ballast_energy", "dissipated_energy", "max_ballast_power")
#: their start values: a maximum of a signed quantity starts at -inf, one of a magnitude
#: and the dissipated energy (an integral) at 0
ENVELOPE_START = (-math.inf, 0.0, 0.0, -math.inf, -math.inf, 0.0, -math.inf)
END_MAX_Z = ENVELOPES.index("max_displacement")
END_MAX_ZD = ENVELOPES.index("max_velocity")
END_MAX_ZDD = ENVELOPES.index("max_acceleration")
END_MAX_F = ENVELOPES.index("max_ballast_force")
END_MAX_ENERGY = ENVELOPES.index("max_ballast_energy")
END_DISSIPATED = ENVELOPES.index("dissipated_energy")
END_MAX_POWER = ENVELOPES.index("max_ballast_power")

#: per trackbed spring, (len(SUPPORT_ENVELOPES), n_sup): compression [m], dynamic force [N]
SUPPORT_ENVELOPES = ("max_compression", "min_compression", "max_force", "min_force")
SUPPORT_START = (-math.inf, math.inf, -math.inf, math.inf)
SUP_MAX_Z = SUPPORT_ENVELOPES.index("max_compression")
SUP_MIN_Z = SUPPORT_ENVELOPES.index("min_compression")
SUP_MAX_F = SUPPORT_ENVELOPES.index("max_force")
SUP_MIN_F = SUPPORT_ENVELOPES.index("min_force")

#: per rail pad, (1, n_p): max force [N]
PAD_ENVELOPES = ("max_force",)
PAD_START = (-math.inf,)
PAD_MAX_F = PAD_ENVELOPES.index("max_force")

#: per further observed combination (the bearers'), (2, n_o)
OBSERVED_ENVELOPES = ("max", "min")
OBSERVED_START = (-math.inf, math.inf)
OBS_MAX = OBSERVED_ENVELOPES.index("max")
OBS_MIN = OBSERVED_ENVELOPES.index("min")

#: per nonlinear trackbed spring, (n_j, len(EVENTS)): lift-offs, gap closures, the step
#: of the first closure (-1: never)
EVENTS = ("lift_offs", "closures", "first_closure")
EVENTS_START = (0, 0, -1)
EV_LIFT_OFFS = EVENTS.index("lift_offs")
EV_CLOSURES = EVENTS.index("closures")
EV_FIRST_CLOSURE = EVENTS.index("first_closure")

#: the kernel's failure status (len(STATUS),) int64: (code, wheel or wheelset, step)
STATUS = ("code", "wheel", "step")
ST_CODE = STATUS.index("code")
ST_WHEEL = STATUS.index("wheel")
ST_STEP = STATUS.index("step")
#: status codes: no failure, a wheelset found no rail surface (the wheel field is the
#: wheelset), a non-finite state (the wheel whose force it reached, or -1)
OK, CONTACT_LOST, NON_FINITE = 0, 1, 2
