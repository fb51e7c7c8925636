"""The names and units of the 3-D contact quantities the step loop records, and the
order of the contact-table fields it reads. Plain data: the result and the file
layout use them without loading the compiled kernels.

Each tuple is the one declaration of its rows; the integer constants below are
generated from it (``OUTPUTS.index(name)``), so that the compiled code, which
freezes module-level integers, and every other file name a row the same way."""

from __future__ import annotations

#: order of the per-wheel quantities in the kernel's contact output (n_t, n_w, N_OUT)
OUTPUTS = ("normal_force", "contact_angle", "y_rail", "y_wheel", "rolling_radius", "longitudinal_force",
           "lateral_force", "longitudinal_creepage", "lateral_creepage", "spin", "lateral_creep_force", "peak_pressure",
           "wheelset_y", "wheelset_yaw", "gap", "semi_axis_a", "semi_axis_b", "spin_moment", "wheelset_pitch_rate")
OUTPUT_UNITS = ("N", "rad", "m", "m", "m", "N", "N", "", "", "1/m", "N", "Pa", "m", "rad", "m", "m", "m", "N*m",
                "rad/s")
N_OUT = len(OUTPUTS)

OUT_NORMAL_FORCE = OUTPUTS.index("normal_force")
OUT_CONTACT_ANGLE = OUTPUTS.index("contact_angle")
OUT_Y_RAIL = OUTPUTS.index("y_rail")
OUT_Y_WHEEL = OUTPUTS.index("y_wheel")
OUT_ROLLING_RADIUS = OUTPUTS.index("rolling_radius")
OUT_LONGITUDINAL_FORCE = OUTPUTS.index("longitudinal_force")
OUT_LATERAL_FORCE = OUTPUTS.index("lateral_force")
OUT_LONGITUDINAL_CREEPAGE = OUTPUTS.index("longitudinal_creepage")
OUT_LATERAL_CREEPAGE = OUTPUTS.index("lateral_creepage")
OUT_SPIN = OUTPUTS.index("spin")
OUT_LATERAL_CREEP_FORCE = OUTPUTS.index("lateral_creep_force")
OUT_PEAK_PRESSURE = OUTPUTS.index("peak_pressure")
OUT_WHEELSET_Y = OUTPUTS.index("wheelset_y")
OUT_WHEELSET_YAW = OUTPUTS.index("wheelset_yaw")
OUT_GAP = OUTPUTS.index("gap")
OUT_SEMI_AXIS_A = OUTPUTS.index("semi_axis_a")
OUT_SEMI_AXIS_B = OUTPUTS.index("semi_axis_b")
OUT_SPIN_MOMENT = OUTPUTS.index("spin_moment")
OUT_PITCH_RATE = OUTPUTS.index("wheelset_pitch_rate")

#: order of the table field indices the kernel is given (fi, (N_FIELDS,)): fi[F_GAP] is the
#: row of the contact table's packed array that holds the gap, and so on
FIELDS = ("gap", "angle", "radius", "y_rail", "y_wheel", "k_h", "ca", "cb", "c11", "c22", "c23", "c33",
          "gap2", "angle2", "k_h2", "y_rail2", "radius2", "ca2", "cb2", "c11_2", "c22_2", "c23_2", "c33_2")
N_FIELDS = len(FIELDS)

F_GAP = FIELDS.index("gap")
F_ANGLE = FIELDS.index("angle")
F_RADIUS = FIELDS.index("radius")
F_Y_RAIL = FIELDS.index("y_rail")
F_Y_WHEEL = FIELDS.index("y_wheel")
F_K_H = FIELDS.index("k_h")
F_CA = FIELDS.index("ca")
F_CB = FIELDS.index("cb")
F_C11 = FIELDS.index("c11")
F_C22 = FIELDS.index("c22")
F_C23 = FIELDS.index("c23")
F_C33 = FIELDS.index("c33")
F_GAP2 = FIELDS.index("gap2")
F_ANGLE2 = FIELDS.index("angle2")
F_K_H2 = FIELDS.index("k_h2")
F_Y_RAIL2 = FIELDS.index("y_rail2")
F_RADIUS2 = FIELDS.index("radius2")
#: the fields of each contact point's creep law (contact area constants, Kalker's C11..C33)
CREEP_FIELDS = ((FIELDS.index("ca"), FIELDS.index("cb"), FIELDS.index("c11"), FIELDS.index("c22"),
                 FIELDS.index("c23"), FIELDS.index("c33")),
                (FIELDS.index("ca2"), FIELDS.index("cb2"), FIELDS.index("c11_2"), FIELDS.index("c22_2"),
                 FIELDS.index("c23_2"), FIELDS.index("c33_2")))
