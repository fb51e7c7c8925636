"""The names and units of the 3-D contact quantities the step loop records, and the
order of the contact-table fields it reads. Plain data: the result and the file
layout use them without loading the compiled kernels."""

from __future__ import annotations

#: order of the per-wheel quantities in the kernel's contact output (n_t, n_w, N_OUT)
OUTPUTS = ("normal_force", "contact_angle", "y_rail", "y_wheel", "rolling_radius", "longitudinal_force",
           "lateral_force", "longitudinal_creepage", "lateral_creepage", "spin", "lateral_creep_force", "peak_pressure",
           "wheelset_y", "wheelset_yaw", "gap", "semi_axis_a", "semi_axis_b", "spin_moment")
OUTPUT_UNITS = ("N", "rad", "m", "m", "m", "N", "N", "", "", "1/m", "N", "Pa", "m", "rad", "m", "m", "m", "N*m")
N_OUT = len(OUTPUTS)
#: order of the table field indices the kernel is given (fi)
FIELDS = ("gap", "angle", "radius", "y_rail", "y_wheel", "k_h", "ca", "cb", "c11", "c22", "c23", "c33",
          "gap2", "angle2", "k_h2", "y_rail2")
