"""Cross-sections of a rail (or wheel) along the track, as read from a slices file
(:func:`vtirun.io.slices.read_slices`) or designed (:mod:`vtirun.profiles.parametric_crossing`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtirun.profiles.polyline import Profile, ProfileError


@dataclass(frozen=True, eq=False)
class SliceSet:
    """Cross-sections along the track: positions x (m,) [m], strictly
    increasing, and one Profile per position; ``source`` the slices file."""

    x: np.ndarray
    profiles: tuple[Profile, ...]
    source: Path | None = None

    def __post_init__(self):
        x = np.array(self.x, dtype=float)
        profiles = tuple(self.profiles)
        if x.ndim != 1 or x.size != len(profiles) or x.size == 0:
            raise ProfileError(f"a slice set needs one position per profile, got {x.size} "
                               f"positions and {len(profiles)} profiles", self.source)
        bad = np.flatnonzero(np.diff(x) <= 0.0)
        if bad.size:
            i = int(bad[0])
            raise ProfileError(f"slice positions must increase: slice {i + 2} at x = {x[i + 1]:.6g} m "
                               f"follows x = {x[i]:.6g} m", self.source)
        x.setflags(write=False)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "profiles", profiles)

    def __len__(self) -> int:
        return len(self.profiles)

    def __iter__(self):
        return iter(zip(self.x, self.profiles))

    def __repr__(self) -> str:
        return (f"SliceSet({len(self)} slices, x {self.x[0]:.4g}..{self.x[-1]:.4g} m, "
                f"source={str(self.source)!r})")
