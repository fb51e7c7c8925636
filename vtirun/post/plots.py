"""Plots of runs, studies and receptances, written as PNG files (matplotlib, Agg backend).

Each function takes plain arrays or a RunSummary/Result and a path, labels its axes
with units, and stores the axis labels in the PNG's metadata (keys "xlabel",
"ylabel") so that a test or a script can check what a file shows.
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vtirun.io.files import write_atomically  # noqa: E402


def _save(fig, ax, path, title: str):
    """Save to ``path`` (a file name or a binary file object) and return it. The title
    goes above the figure's top panel (above all panels when there are several; ``ax``
    labels the metadata)."""
    axes = fig.get_axes()
    # a long title (a study's name and what is plotted) wraps instead of running off the figure
    width = int(fig.get_figwidth() * 10)
    shown = "\n".join(textwrap.wrap(title, width)) if len(title) > width else title
    if len(axes) > 1:
        fig.suptitle(shown)
    else:
        ax.set_title(shown)
    for a in axes:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
    fig.tight_layout()
    meta = {"Title": title, "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel()}
    try:
        if isinstance(path, (str, os.PathLike)):  # a file is written whole or not at all
            write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png", metadata=meta))
        else:
            fig.savefig(path, dpi=110, format="png", metadata=meta)
    finally:
        plt.close(fig)
    return path


def _events(ax, xs):
    for x in sorted(set(np.round(np.asarray(xs, float), 6))):
        ax.axvline(x, color="0.5", ls="--", lw=0.8)


def contact_force(result, wheel: int, path: Path) -> Path:
    """Raw and filtered contact force of one wheel against distance, P1 and P2 marked."""
    fig, ax = plt.subplots(figsize=(8, 4))
    x = result.wheel_x[:, wheel]
    ax.plot(x, result.contact_force[:, wheel] / 1e3, lw=0.6, color="0.6", label="raw")
    ax.plot(x, result.contact_force_filtered[:, wheel] / 1e3, lw=1.2, label=f"low-pass {result.filter_cutoff:g} Hz")
    rows = result.impact_wheel == wheel
    x0 = result.wheel_x[0, wheel]
    v = (result.wheel_x[-1, wheel] - x0) / max(result.time[-1], 1e-12)
    for xe, p1, t1, p2, t2 in zip(result.impact_x[rows], result.p1[rows], result.t_p1[rows], result.p2[rows],
                                  result.t_p2[rows]):
        ax.plot(xe + v * t1, p1 / 1e3, "v", color="C3", label="P1")
        ax.plot(xe + v * t2, p2 / 1e3, "o", color="C2", label="P2")
    _events(ax, result.impact_x[rows])
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("contact force [kN]")
    return _save(fig, ax, path, f"{result.name}: wheel {wheel}")


def spectrum(result, wheel: int, path: Path) -> Path:
    """Amplitude spectrum of the dynamic part of a wheel's contact force (Fig. 5.19)."""
    t = result.time
    dt = float(np.min(np.diff(t)))
    # a multi-rate run's steps vary: the spectrum of the force on the grid of its fine step
    f = np.interp(np.arange(t[0], t[-1] + 0.5 * dt, dt), t, result.contact_force[:, wheel])
    f = f - f.mean()
    amp = 2 * np.abs(np.fft.rfft(f * np.hanning(f.size))) / f.size
    freq = np.fft.rfftfreq(f.size, dt)
    fig, ax = plt.subplots(figsize=(8, 4))
    keep = freq <= 2000
    ax.plot(freq[keep], amp[keep] / 1e3)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("force amplitude [kN]")
    return _save(fig, ax, path, f"{result.name}: contact force spectrum, wheel {wheel}")


def trajectory(result, wheel: int, path: Path) -> Path:
    """The wheel's vertical position and the rail under it, against distance (down positive)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    x = result.wheel_x[:, wheel]
    ax.plot(x, result.wheel_z[:, wheel] * 1e3, label="wheel")
    ax.plot(x, result.rail_z[:, wheel] * 1e3, label="rail under the wheel")
    ax.plot(x, (result.rail_z[:, wheel] + result.irregularity[:, wheel]) * 1e3, lw=0.8, label="rail surface")
    ax.invert_yaxis()
    _events(ax, result.impact_x[result.impact_wheel == wheel])
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("vertical position, down [mm]")
    return _save(fig, ax, path, f"{result.name}: wheel {wheel} trajectory")


def _per_side(summary, values: np.ndarray, scale: float, ylabel: str, title: str, path: Path,
              events=()) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    for j, side in enumerate(summary.side_names()):
        ax.plot(summary.sleeper_x, values[j::2] * scale, "o-", ms=3, label=side)
    _events(ax, events)
    ax.set_xlabel("sleeper position x [m]")
    ax.set_ylabel(ylabel)
    return _save(fig, ax, path, f"{summary.name}: {title}")


def sleeper_displacement(summary, path: Path) -> Path:
    return _per_side(summary, summary.envelopes["max_displacement"], 1e3, "max displacement [mm]",
                     "sleeper-end displacement envelope", path, summary.impact_x)


def ballast(summary, path: Path) -> Path:
    """Ballast force and energy along the panel (two panels)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for j, side in enumerate(summary.side_names()):
        a1.plot(summary.sleeper_x, summary.envelopes["max_ballast_force"][j::2] / 1e3, "o-", ms=3, label=side)
        a2.plot(summary.sleeper_x, summary.envelopes["max_ballast_energy"][j::2], "o-", ms=3, label=side)
    a1.set_ylabel("max ballast force [kN]")
    a2.set_xlabel("sleeper position x [m]")
    a2.set_ylabel("max ballast energy [J]")
    return _save(fig, a2, path, f"{summary.name}: ballast force and energy")


def trackbed_stiffness(summary, path: Path) -> Path:
    return _per_side(summary, summary.envelopes["trackbed_stiffness"], 1e-6, "trackbed stiffness [kN/mm]",
                     "trackbed stiffness per sleeper end", path, summary.impact_x)


def settlement(summary, rates_by_law: dict[str, np.ndarray], unit: str, path: Path) -> Path:
    """Settlement rate along the panel per law (the larger of the two ends)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, r in rates_by_law.items():
        ax.semilogy(summary.sleeper_x, np.maximum(r[0::2], r[1::2]) * 1e3, "o-", ms=3, label=label)
    _events(ax, summary.impact_x)
    ax.set_xlabel("sleeper position x [m]")
    ax.set_ylabel(f"settlement [mm {unit}]")
    return _save(fig, ax, path, f"{summary.name}: settlement rate along the panel")


def settle_history(h, path: Path, most_lines: int = 6) -> Path:
    """What the long-term loop produced (h: a :class:`~vtirun.result.SettleHistory`):
    settlement along the loaded span after some blocks and at the end (top; the larger
    of a sleeper's two ends), and the largest and differential settlement against time
    with the tamping marked (bottom)."""
    from vtirun.post.settle_history import differential, largest

    fig, (top, low) = plt.subplots(2, 1, figsize=(8, 7))
    keep = h.loaded().reshape(-1, 2).any(axis=1)
    x = h.last.sleeper_x[keep]
    picks = sorted(set(np.linspace(0, h.n_blocks - 1, min(most_lines, h.n_blocks)).round().astype(int)))
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(picks)))
    for b, c in zip(picks, colours):
        s = h.settlement[b].reshape(-1, 2)[keep].max(axis=1) * 1e3
        top.plot(x, s, "o-", ms=3, color=c, label=f"after block {b + 1}: {h.days[b]:.0f} d, {h.mgt[b]:.3g} MGT")
    top.set_xlabel("sleeper position x [m]")
    top.set_ylabel("settlement, down [mm]")
    days = np.r_[0.0, h.days]  # the loop starts from the unsettled track
    low.plot(days, np.r_[0.0, largest(h)] * 1e3, "o-", ms=3, label="largest")
    low.plot(days, np.r_[0.0, differential(h)] * 1e3, "s-", ms=3, label="differential (neighbouring sleepers)")
    for d in h.days[h.tamped]:
        low.axvline(d, color="C3", ls=":", lw=1)
    if h.tamped.any():
        low.plot([], [], color="C3", ls=":", label="tamped")
    low.set_xlabel("time [d]")
    low.set_ylabel("settlement [mm]")
    return _save(fig, low, path, f"{h.name}: settlement over {h.n_blocks} blocks ({h.law} law)")


def receptance_curve(freqs: np.ndarray, magnitude: np.ndarray, label: str, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.semilogy(freqs, magnitude, label=label)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("receptance [m/N]")
    return _save(fig, ax, path, f"receptance: {label}")


def study_quantity(x: np.ndarray, y: np.ndarray, xlabel: str, ylabel: str, title: str, path: Path,
                   groups: dict[str, np.ndarray] | None = None) -> Path:
    """A per-case quantity against a swept parameter (one line per group)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, sel in (groups or {"": np.ones(x.size, bool)}).items():
        order = np.argsort(x[sel])
        ax.plot(x[sel][order], y[sel][order], "o-", ms=4, label=name or None)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return _save(fig, ax, path, title)
