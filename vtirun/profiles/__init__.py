"""Wheel and rail cross-section profiles: (y, z) polylines, readers, built-ins.

Coordinates are vtirun's: y to the right of the direction of travel, z
DOWNWARD (a higher surface has a smaller z), metres. Single wheels and rails
are held as the right-hand one in a local frame (+y to the field side; wheel
origin at the taping line, rail origin at the crown top); see
:mod:`vtirun.profiles.polyline` for the details and :mod:`vtirun.profiles.track`
for placing them in the track frame.

* :class:`Profile`, :class:`ProfileError`, :func:`parse_inclination`
* :class:`SliceSet` (profiles along x); the file readers are in :mod:`vtirun.io`
  (``simpack.read_simpack`` .prw/.prr, ``profile_text.read_text`` two columns,
  ``slices.read_slices`` .slcs/.slcw)
* built-ins: :func:`s1002`, :func:`conical_wheel`, :func:`rail_head` (60E1, 56E1)
* :func:`running_surfaces` (wing rail and nose in one slice)
* :class:`TrackLayout`, :func:`gauge_point`, :func:`place_rails`, :func:`place_wheels`
* :class:`Crossing` (slices interpolated along x), :class:`CrossingDesign` and
  :func:`parametric_crossing` (a crossing from its design parameters)
"""

from vtirun.profiles.conical import conical_wheel
from vtirun.profiles.crossing import Crossing
from vtirun.profiles.parametric_crossing import CrossingDesign, parametric_crossing
from vtirun.profiles.polyline import Profile, ProfileError, parse_inclination
from vtirun.profiles.rails import RAIL_HEADS, RailHead, rail_head
from vtirun.profiles.s1002 import s1002
from vtirun.profiles.segments import running_surfaces
from vtirun.profiles.sliceset import SliceSet
from vtirun.profiles.track import Sides, TrackLayout, gauge_point, place_rails, place_wheels

__all__ = [
    "Profile", "ProfileError", "parse_inclination",
    "SliceSet",
    "s1002", "conical_wheel", "rail_head", "RailHead", "RAIL_HEADS",
    "running_surfaces",
    "TrackLayout", "Sides", "gauge_point", "place_rails", "place_wheels",
    "Crossing", "CrossingDesign", "parametric_crossing",
]
