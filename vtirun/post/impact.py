"""P1 and P2 impact forces from a wheel's contact-force history.

Definitions (the thesis §5.4.2 and Jenkins et al. 1974):

- the force is low-pass filtered with a zero-phase 4th-order Butterworth filter
  (``scipy.signal.sosfiltfilt``) at the cut-off, by default 280 Hz: 1.5 times the
  first track mode, so that what remains is the load that degrades the trackbed;
- t_e is the time the wheel passes the event (the joint, the crossing transfer);
- P1 is the largest *unfiltered* force in [t_e, t_e + p1_window]: the short,
  high-frequency (typically 400-1000 Hz) peak of the wheel against the rail mass,
  which the filter removes by design;
- P2 is the largest *filtered* force in [t_e, t_e + p2_window]: the load of the
  wheel, rail and sleepers moving together on the trackbed, the part below the
  cut-off that drives trackbed degradation. Its time shows which hump it is: a
  few milliseconds after P1 when the two are distinct; at very low or very high
  speed the humps merge and P2 falls within the P1 window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal


def lowpass(force: np.ndarray, dt: float, cutoff: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass of force (n,) or (n, m) along axis 0; dt [s], cutoff [Hz]."""
    nyquist = 0.5 / dt
    if cutoff >= nyquist:
        return np.array(force, float)
    sos = signal.butter(order, cutoff, fs=1.0 / dt, output="sos")
    return signal.sosfiltfilt(sos, force, axis=0)


def lowpass_at(t: np.ndarray, force: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    """:func:`lowpass` of samples (n,) or (n, m) at times t (n,) [s] that are whole
    multiples of dt [s] but need not be uniform (a multi-rate run): the samples are
    interpolated linearly onto the grid of dt, filtered there and read back at t, so
    that where the samples are every dt the result is that of :func:`lowpass`."""
    grid = np.rint(np.asarray(t, float) / dt).astype(np.int64)
    if grid.size < 2 or np.all(np.diff(grid) == 1):
        return lowpass(force, dt, cutoff)
    full = np.arange(grid[0], grid[-1] + 1)
    f = np.asarray(force, float)
    dense = np.interp(full, grid, f) if f.ndim == 1 else np.stack([np.interp(full, grid, c) for c in f.T], axis=1)
    return lowpass(dense, dt, cutoff)[grid - grid[0]]


@dataclass(frozen=True)
class Impact:
    """P1, P2 [N] and the times they occur [s] after the event time t_event [s]."""

    t_event: float
    p1: float
    t_p1: float
    p2: float
    t_p2: float


def impact(t: np.ndarray, raw: np.ndarray, filtered: np.ndarray, t_event: float,
           p1_window: float, p2_window: float) -> Impact:
    """P1/P2 of one wheel for the event at t_event; t, raw, filtered shape (n,).

    P1 (and P2) are NaN when the run ends before the end of their window.
    """
    nan = Impact(t_event, np.nan, np.nan, np.nan, np.nan)
    if t_event < t[0] or t_event + p1_window > t[-1]:
        return nan
    i0 = int(np.searchsorted(t, t_event))
    i1 = int(np.searchsorted(t, t_event + p1_window, side="right"))
    k1 = i0 + int(np.argmax(raw[i0:i1]))
    if t_event + p2_window > t[-1]:
        return Impact(t_event, float(raw[k1]), float(t[k1] - t_event), np.nan, np.nan)
    i2 = int(np.searchsorted(t, t_event + p2_window, side="right"))
    k2 = i0 + int(np.argmax(filtered[i0:i2]))
    return Impact(t_event, float(raw[k1]), float(t[k1] - t_event), float(filtered[k2]), float(t[k2] - t_event))
