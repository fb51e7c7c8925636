"""Traffic: axle passes per day and per million gross tonnes (MGT)."""

from __future__ import annotations

from dataclasses import dataclass

G = 9.80665  # standard gravity [m/s^2]
DAYS_PER_YEAR = 365.25
KG_PER_MGT = 1e9  # one million (metric) gross tonnes [kg]


@dataclass(frozen=True)
class Traffic:
    """Axle passes per day [1/day] and the tonnage they carry [kg/day]."""

    passes_per_day: float
    tonnes_per_day: float

    @property
    def passes_per_mgt(self) -> float:
        return self.passes_per_day * KG_PER_MGT / self.tonnes_per_day if self.tonnes_per_day > 0 else 0.0

    def passes(self, days: float = 0.0, mgt: float = 0.0) -> float:
        """Passes in ``days`` days plus those carrying ``mgt`` MGT."""
        return days * self.passes_per_day + mgt * self.passes_per_mgt


def item_traffic(it, axle_load: float) -> Traffic:
    """One traffic item's passes and tonnage per day: (trains_per_day, axles_per_train)
    carry ``axle_load`` [N] (that of the item's vehicle); (mgt_per_year, axle_load [N])
    their own. ``it``: an object with those attributes (None where not given)."""
    if it.trains_per_day is not None:
        n = it.trains_per_day * it.axles_per_train
        return Traffic(n, n * axle_load / G)
    kg = it.mgt_per_year * KG_PER_MGT / DAYS_PER_YEAR
    return Traffic(kg / (it.axle_load / G), kg)


def combine(items, modelled_axle_load: float, axle_loads=None) -> Traffic:
    """Sum traffic items: trains carry the modelled axle load [N], or ``axle_loads[j]``
    [N] (one per item, that of item j's vehicle) when given; tonnage its own.

    ``items``: objects with the attributes of :func:`item_traffic`.
    Raises ValueError when the total is zero passes.
    """
    loads = [modelled_axle_load] * len(items) if axle_loads is None else list(axle_loads)
    parts = [item_traffic(it, p) for it, p in zip(items, loads)]
    passes = sum(t.passes_per_day for t in parts)
    if passes <= 0:
        raise ValueError("the traffic gives zero axle passes")
    return Traffic(passes, sum(t.tonnes_per_day for t in parts))


@dataclass(frozen=True)
class Mix(Traffic):
    """A traffic of several vehicle types: the totals (as :class:`Traffic`) and each
    type's own passes and tonnage per day in ``parts``, named by ``names``."""

    parts: tuple[Traffic, ...] = ()
    names: tuple[str, ...] = ()

    @classmethod
    def of(cls, parts, names) -> Mix:
        """The mix of ``parts`` (one Traffic per type); ValueError for zero passes in all."""
        passes = sum(p.passes_per_day for p in parts)
        if passes <= 0:
            raise ValueError("the traffic gives zero axle passes")
        return cls(passes, sum(p.tonnes_per_day for p in parts), tuple(parts), tuple(names))

    def split(self, days: float = 0.0, mgt: float = 0.0) -> list[float]:
        """Each type's passes [-] in ``days`` days plus its part of the mix's passes carrying
        ``mgt`` MGT: they sum to :meth:`passes`."""
        span = days + (mgt * KG_PER_MGT / self.tonnes_per_day if mgt else 0.0)
        return [p.passes_per_day * span for p in self.parts]


def mix_of(items, of_item, names, axle_loads: list[float]) -> Mix:
    """Passes and tonnage of each vehicle type: the sum of its traffic items (``of_item``:
    the type of each), trains carrying the type's mean static axle load ``axle_loads[type]``
    [N]. ValueError for zero passes."""
    parts = []
    for t in range(len(names)):
        each = [item_traffic(it, axle_loads[t]) for it, k in zip(items, of_item) if k == t]
        parts.append(Traffic(sum(p.passes_per_day for p in each), sum(p.tonnes_per_day for p in each)))
    return Mix.of(parts, names)
