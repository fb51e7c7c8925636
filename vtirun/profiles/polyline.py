"""One wheel or rail cross-section as a (y, z) polyline: the :class:`Profile`.

Coordinates follow vtirun's axes (thesis Fig. 5.2, :mod:`vtirun.model.track`):
x forward, **y to the right of the direction of travel, z downward**, so a
higher running surface has a *smaller* z. Lengths are in metres.

A single wheel or rail is normally held in its *local profile frame*, which
is parallel to the track frame and describes the **right-hand** wheel or rail:

* +y points to the field side (away from the track centre), so the flange
  of a wheel and the gauge face of a rail lie at negative y;
* wheels: origin at the taping line (nominal rolling circle), y = 0, z = 0;
  the flange back is at y = -70 mm, the flange tip at z ~ +28 mm and the
  field side of the tread at z < 0 (smaller radius). The rolling radius at
  y is ``r0 + z(y)`` for a wheel of taping-line radius r0;
* rails: origin at the top of the head on its centreline before any
  inclination, so an upright rail has its crown at z = 0 and its faces at
  z > 0.

The left-hand side is the mirror image (:meth:`Profile.mirror`);
:mod:`vtirun.profiles.track` moves local profiles into the track frame. This
is also the frame of SIMPACK profiles after SIMPACK's own processing and of
CONTACT rail slices (see the readers), so files of those formats need no
further conversion.

The points of a profile are ordered by strictly increasing y: z is a
function of y (a graph), which is what a lateral contact search needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator

from vtirun.errors import InputError
from vtirun.profiles import geometry
from vtirun.units import parse_inclination  # noqa: F401  (the profiles take it from here)

KINDS = ("wheel", "rail")

# A cubic through the points is not determined by fewer than four of them.
MIN_POINTS = 4

# Curvatures [1/m] below this are rounding noise on a straight section.
STRAIGHT_CURVATURE = 1e-6


class ProfileError(InputError, ValueError):
    """A profile that cannot be used. From a file the message reads
    ``FILE:LINE: problem`` (or ``FILE: problem``), like vtirun's scenario errors;
    ``path`` and ``line`` keep the location."""

    def __init__(self, message: str, path=None, line: int | None = None):
        self.path = None if path is None else Path(path)
        self.line = line
        self.reason = message
        if path is None:
            super().__init__(message)
        elif line is None:
            super().__init__(f"{path}: {message}")
        else:
            super().__init__(f"{path}:{line}: {message}")


def excerpt(text: str, limit: int = 40) -> str:
    """A short quote of a line from a file, for messages (never the whole line)."""
    from vtirun.units import excerpt as _excerpt

    return _excerpt(text, limit)


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail cross-section: points (y[i], z[i]) [m], shapes (n,), n >= 4.

    ``kind`` is ``"wheel"`` or ``"rail"``; ``name`` a label; ``source`` the file
    it was read from, if any. y increases strictly; z is downward positive (see
    the module docstring for the frame). The arrays are read-only copies;
    operations return new profiles.
    """

    y: np.ndarray
    z: np.ndarray
    kind: str
    name: str = ""
    source: Path | None = None

    def __post_init__(self):
        y = np.array(self.y, dtype=float)
        z = np.array(self.z, dtype=float)
        label = self.name or self.kind
        if self.kind not in KINDS:
            raise ProfileError(f"profile {label!r}: kind must be one of {KINDS}, got {self.kind!r}")
        if y.ndim != 1 or y.shape != z.shape:
            raise ProfileError(f"profile {label!r}: y and z must be 1-D of equal length, "
                               f"got shapes {y.shape} and {z.shape}")
        if y.size < MIN_POINTS:
            raise ProfileError(f"profile {label!r}: {y.size} points, at least {MIN_POINTS} needed")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ProfileError(f"profile {label!r}: coordinates must be finite")
        bad = np.flatnonzero(np.diff(y) <= 0.0)
        if bad.size:
            i = int(bad[0])
            raise ProfileError(f"profile {label!r}: y must increase strictly, but point {i + 1} "
                               f"(y = {y[i + 1]:.6g} m) does not follow point {i} (y = {y[i]:.6g} m)")
        y.setflags(write=False)
        z.setflags(write=False)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)
        if self.source is not None:
            object.__setattr__(self, "source", Path(self.source))

    def __len__(self) -> int:
        return self.y.size

    def __repr__(self) -> str:
        src = f", source={str(self.source)!r}" if self.source else ""
        return (f"Profile({self.kind}, {self.name!r}, {len(self)} points, "
                f"y {self.y[0]:.4f}..{self.y[-1]:.4f} m{src})")

    # -- interpolation ---------------------------------------------------------

    @cached_property
    def _pchip(self) -> PchipInterpolator:
        return PchipInterpolator(self.y, self.z, extrapolate=False)

    @cached_property
    def _cubic(self) -> CubicSpline:
        return CubicSpline(self.y, self.z, bc_type="not-a-knot", extrapolate=False)

    def at(self, y, method: str = "pchip"):
        """z [m] at lateral positions y [m] (scalar or array; same shape back).

        ``"pchip"`` (default) is the monotone-safe piecewise cubic: it never
        overshoots, which matters next to near-vertical faces and flangeways;
        ``"cubic"`` is the C2 cubic spline through the points (smooth second
        derivative, may overshoot at sharp corners); ``"linear"`` joins the
        points. Outside [y[0], y[-1]] the result is NaN: a profile says nothing
        beyond its ends.
        """
        y = np.asarray(y, dtype=float)
        if method == "pchip":
            out = self._pchip(y)
        elif method == "cubic":
            out = self._cubic(y)
        elif method == "linear":
            out = np.interp(y, self.y, self.z, left=np.nan, right=np.nan)
        else:
            raise ValueError(f"method must be 'pchip', 'cubic' or 'linear', got {method!r}")
        return float(out) if out.ndim == 0 else out

    def slope(self, y):
        """dz/dy [-] at y [m] from the cubic spline (NaN outside the profile)."""
        out = self._cubic(np.asarray(y, dtype=float), 1)
        return float(out) if np.ndim(out) == 0 else out

    def curvature(self, y):
        """Signed curvature [1/m] of the polyline at y [m]: z'' / (1 + z'^2)^(3/2)
        from the cubic spline, in the profile's own axes.

        Positive where the section bends toward +z (down) on both sides, as a
        rail crown does; a wheel tread that is convex toward the rail has a
        *negative* value. :meth:`transverse_radius` turns this into the
        convex-positive radius of the body that Hertz contact wants. Measured
        points carry noise that second derivatives amplify: smooth or resample
        them first.
        """
        y = np.asarray(y, dtype=float)
        d1 = self._cubic(y, 1)
        d2 = self._cubic(y, 2)
        out = d2 / (1.0 + d1 * d1) ** 1.5
        return float(out) if out.ndim == 0 else out

    def transverse_radius(self, y):
        """Local transverse radius [m] of the body at y [m], the sign as in
        :func:`vtirun.contact.hertz.wheel_rail_contact`: positive where the
        surface is convex (rail crown R300 -> +0.3), negative where concave (a
        wheel's flange root or hollow tread), ``inf`` where straight (a cone).

        The material of a rail lies at larger z, that of a wheel at smaller z,
        so the convex sign is +curvature for rails and -curvature for wheels.
        Curvatures below ``STRAIGHT_CURVATURE`` (radius beyond 1000 km) count
        as straight.
        """
        k = np.asarray(self.curvature(y), dtype=float)
        if self.kind == "wheel":
            k = -k
        # A spline through collinear points has rounding-level curvature.
        straight = np.abs(k) < STRAIGHT_CURVATURE
        out = np.where(straight, np.inf, 1.0 / np.where(straight, 1.0, k))
        return float(out) if out.ndim == 0 else out

    def rolling_radius(self, y, nominal_radius: float):
        """Rolling radius [m] of a wheel at y [m]: ``nominal_radius + z(y)``,
        nominal_radius being the radius at the taping line (z = 0)."""
        if self.kind != "wheel":
            raise ValueError(f"rolling_radius is for wheel profiles, {self.name!r} is a {self.kind}")
        return nominal_radius + self.at(y)

    def resample(self, y, method: str = "pchip") -> "Profile":
        """The profile at new lateral positions y (m,) [m], increasing and inside
        [y[0], y[-1]]; see :meth:`at` for the methods."""
        y = np.asarray(y, dtype=float)
        z = self.at(y, method)
        if np.any(np.isnan(z)):
            raise ProfileError(f"profile {self.name!r}: resampling positions must lie in "
                               f"[{self.y[0]:.6g}, {self.y[-1]:.6g}] m")
        return replace(self, y=y, z=z)

    # -- rigid motions ---------------------------------------------------------

    def translate(self, dy: float = 0.0, dz: float = 0.0) -> "Profile":
        """The profile moved by dy [m] to the right and dz [m] down."""
        return replace(self, y=self.y + dy, z=self.z + dz)

    def mirror(self, about: float = 0.0) -> "Profile":
        """The mirror image in the vertical plane y = ``about`` [m]: a right-hand
        profile becomes the left-hand one. Point order is reversed so that y
        still increases."""
        return replace(self, y=(2.0 * about - self.y)[::-1], z=self.z[::-1])

    def rotate(self, angle: float, about=(0.0, 0.0), *, as_graph: bool = False) -> "Profile":
        """The profile rotated by ``angle`` [rad] about the point ``about`` (y, z) [m].

        A positive angle tilts the top surface to face -y, i.e. toward the track
        centre for a right-hand profile: the field side (+y) rises (z falls) and
        the gauge side drops. This is the sense of a rail inclined inward.

        A rotation can turn a steep face vertical or overhanging, and then z is
        no longer a function of y. By default that raises :class:`ProfileError`.
        With ``as_graph=True`` the ends that fold back are cut off and a face
        that became vertical is steepened to dy/dz = 1:1000 so the section stays
        a graph (see :func:`vtirun.profiles.geometry.as_graph`).
        """
        c, s = math.cos(angle), math.sin(angle)
        y0, z0 = float(about[0]), float(about[1])
        dy, dz = self.y - y0, self.z - z0
        y = y0 + c * dy + s * dz
        z = z0 - s * dy + c * dz
        if as_graph:
            y, z = geometry.as_graph(y, z)
        elif np.any(np.diff(y) <= 0.0):
            raise ProfileError(f"profile {self.name!r}: rotating by {angle:.4g} rad makes a face "
                               "vertical or overhanging, so z is no longer a function of y "
                               "(use as_graph=True to trim and steepen it)")
        return replace(self, y=y, z=z)

    def incline(self, inclination, about=(0.0, 0.0), *, as_graph: bool = False) -> "Profile":
        """The profile inclined by ``inclination`` ('1:20', '1:40', 'none' or a
        slope), i.e. rotated by atan(slope) as in :meth:`rotate`: a right-hand
        rail inclined toward the track centre, the standard rail inclination."""
        slope = parse_inclination(inclination)
        if slope == 0.0:
            return self
        return self.rotate(math.atan(slope), about, as_graph=as_graph)

    # -- landmarks -------------------------------------------------------------

    def highest_point(self) -> tuple[float, float]:
        """(y, z) [m] of the point with the smallest z (the top of a rail head)."""
        i = int(np.argmin(self.z))
        return float(self.y[i]), float(self.z[i])
