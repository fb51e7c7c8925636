"""Ballast settlement laws as pure, vectorised functions.

Every law maps numpy arrays of quantities at the sleeper (bearer) ends, as a
vehicle-track interaction (VTI) run produces them, to the settlement of those
ends. It reads no file and keeps no state, so a long-term loop (thesis Fig.
3.20: VTI run -> settlement -> updated track geometry -> VTI run ...) can call it
on whole arrays.

Conventions shared by all laws
------------------------------
* Inputs and outputs are SI: forces N, displacements m, energies J,
  accelerations m/s^2, stiffness N/m; settlement is returned in m.
* Fitted constants keep the units of their source, so that the numbers can be
  checked against the thesis tables; each function converts its inputs to those
  units and its result back to metres, and its docstring says how.
* Peak quantities enter by their magnitude (``abs``), so the sign convention of
  the VTI model (downward positive or negative) does not matter.
* ``passes`` is the number N of load cycles (axle passes). A law "linear in
  passes" returns rate * N, so a loop may pass the increment dN directly; for
  the others (``LawInfo.linear_in_passes`` is False) take S(N + dN) - S(N).
* Outside the range in which a law's constants were derived, the law still
  returns the formula's value but emits a :class:`ValidityWarning`.

The numbers in brackets are the reference numbers of the thesis (I. Grossoni,
PhD thesis, University of Huddersfield, 2019), which cites:
[9] Grossoni (review), [83, 94, 95] Indraratna, [86] Fröhling, [88] Sato,
[92] Guérin, [93] Jeffs, [96] Thom, [97, 98] Cedex, [99] Steward,
[100] Shenton, [101] Selig, [108] Partington, [114] and [135] the sources of
the two Sato forms used in §3.4 and §7.3.

The registry :data:`LAWS` describes every law (inputs, default coefficients,
the signs the coefficients must have) so that a scenario file can name a law
and override its coefficients; :func:`law` looks a name up.
"""

from __future__ import annotations

import difflib
import math
import numbers
import warnings
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping, cast

import numpy as np

from vtirun.errors import InputError

__all__ = [
    "LAWS",
    "VOCABULARY",
    "LawInfo",
    "UnknownLawError",
    "ValidityWarning",
    "law",
]

#: The quantities a law may ask for, with their SI unit.
VOCABULARY: Mapping[str, str] = MappingProxyType({
    "displacement": "m",
    "velocity": "m/s",
    "acceleration": "m/s^2",
    "ballast_force": "N",
    "static_ballast_force": "N",
    "ballast_energy": "J",
    "dissipated_energy": "J",
    "trackbed_stiffness": "N/m",
    "axle_load": "N",
    "passes": "-",
})

MM = 1e-3  # m per mm
KJ = 1e3  # J per kJ
KPA = 1e3  # Pa per kPa
SECONDS_PER_YEAR = 365.25 * 86400.0

#: Bending stiffness of a 60E1 rail, E = 210 GPa, I = 3038.3 cm^4 [N m^2]
#: (the rail of the thesis's Chapter 7 model, Table 7.1).
EI_60E1 = 2.1e11 * 3038.3e-8

#: Soffit area of one bearer end [m^2]: half of a 2.50 m long bearer of the
#: 0.295 m width in Table 6.1. An assumption (the thesis gives no area); pass
#: the area of your bearer where a law needs a pressure.
BEARER_END_AREA = 0.5 * 2.50 * 0.295

#: Support modulus [N/m^2] of the thesis's reference track (Table 7.1:
#: 80 kN/mm per bearer end, bearers every 0.65 m), where Sato's impact
#: coefficient is normalised to 1.
REFERENCE_SUPPORT_MODULUS = 80e6 / 0.65


class ValidityWarning(UserWarning):
    """A law was evaluated outside the range in which its constants were derived."""


def _warn(message: str) -> None:
    # stacklevel 3: point at the caller of the law, not at this helper.
    warnings.warn(message, ValidityWarning, stacklevel=3)


def _magnitude(x) -> np.ndarray:
    return np.abs(np.asarray(x, dtype=float))


def _passes(passes, minimum: float = 0.0) -> np.ndarray:
    n = np.asarray(passes, dtype=float)
    if np.any(n < minimum):
        kind = "a logarithmic law needs passes >= 1" if minimum >= 1 else "passes must be >= 0"
        raise ValueError(f"{kind}; got min(passes) = {float(np.min(n))}")
    return n


def _nonzero_magnitude(x, name: str) -> np.ndarray:
    a = _magnitude(x)
    if np.any(a == 0):
        raise ValueError(f"{name} must be non-zero (it divides)")
    return a


def _force_ratio(ballast_force, static_ballast_force) -> np.ndarray:
    static = _nonzero_magnitude(static_ballast_force, "static_ballast_force")
    return _magnitude(ballast_force) / static


# ---------------------------------------------------------------------------
# Sato: power form, threshold form (Eq. 3.4, 3.5, Table 3.5) and Eq. 7.1
# ---------------------------------------------------------------------------

#: Table 3.5: b -> (a, c) of Sato's power form, Eq. 3.4.
SATO_POWER_SETS: Mapping[int, tuple[float, float]] = MappingProxyType({
    1: (1.403e-6, 0.33),
    2: (9.411e-9, 0.66),
    3: (4.382e-11, 1.40),
    4: (1.839e-13, 2.50),
})

#: Table 3.5: (ballast depth h_b [m], threshold P_th [kPa], factor e [-]) of Eq. 3.5.
SATO_THRESHOLD_BY_DEPTH: tuple[tuple[float, float, float], ...] = (
    (0.15, 37.5, 1.30),
    (0.20, 38.6, 1.14),
    (0.25, 39.6, 1.00),
    (0.30, 40.6, 0.88),
)


def _pressure_kpa(ballast_force, contact_area: float) -> np.ndarray:
    return _magnitude(ballast_force) / contact_area / KPA


def sato_power(ballast_force, passes, *, b: float = 1, a: float | None = None,
               c: float | None = None, contact_area: float = BEARER_END_AREA) -> np.ndarray:
    """Sato's power form, thesis Eq. 3.4: ``S_N = a * P_b**b * c * N``.

    Inputs: ballast_force [N], the peak bearer-ballast force at one bearer end;
    passes N [-]. Output: settlement [m].

    P_b is the bearer-ballast contact *pressure* (§3.4): P_b = F / contact_area,
    taken in kPa, and S_N is in mm (the thesis's unit of S_N); the result is
    multiplied by 1e-3 to give m. The thesis's glossary gives P_b and P_th in Pa,
    but then the thresholds of Table 3.5 (37.5-40.6) would be 40 Pa, a thousandth
    of any real sleeper pressure; in kPa they are a plausible onset of plastic
    behaviour below the 100-200 kPa of a loaded sleeper.

    Defaults (Table 3.5, from [114]): the four sets b = 1, 2, 3, 4 with
    a = 1.403e-6, 9.411e-9, 4.382e-11, 1.839e-13 and c = 0.33, 0.66, 1.40, 2.50
    (c was added by the thesis "to match the figures in the reference"). Give b
    alone to pick a set; give a and c to use your own. contact_area [m^2]
    defaults to :data:`BEARER_END_AREA` (an assumption, see there).

    Validity: the thesis notes (§3.4) that there are too few data to set the
    degradation rate a; the sets are those of [114], for ballast pressure as the
    only driver (Table 3.6).
    """
    if a is None or c is None:
        if b not in SATO_POWER_SETS:
            raise ValueError(f"Table 3.5 has sets for b = 1, 2, 3, 4 only, not b = {b}; "
                             "give a and c explicitly")
        a_table, c_table = SATO_POWER_SETS[b]  # type: ignore[index]  # b is a whole number here (checked just above)
        a = a_table if a is None else a
        c = c_table if c is None else c
    p = _pressure_kpa(ballast_force, contact_area)
    return a * p**b * c * _passes(passes) * MM


def sato_threshold(ballast_force, passes, *, d: float = 2.70e-10, ballast_depth: float = 0.30,
                   p_th: float | None = None, e: float | None = None,
                   contact_area: float = BEARER_END_AREA) -> np.ndarray:
    """Sato's threshold form, thesis Eq. 3.5: ``S_N = d * (P_b - P_th)**2 * e * N`` if P_b > P_th, else 0.

    Inputs: ballast_force [N] (peak, one bearer end); passes N [-]. Output:
    settlement [m].

    Units as :func:`sato_power`: P_b = F / contact_area and P_th in kPa, S_N in
    mm, times 1e-3 for m.

    Defaults (Table 3.5, [114]): d = 2.70e-10; P_th and e by ballast depth h_b:
    15 cm: 37.5 kPa, 1.30; 20 cm: 38.6, 1.14; 25 cm: 39.6, 1.00; 30 cm: 40.6,
    0.88. ballast_depth [m] defaults to 0.30 m, a usual UK depth; between the
    table's depths P_th and e are interpolated linearly. p_th [kPa] and e, when
    given, override the table.

    Validity: ballast depths 0.15-0.30 m; outside, a :class:`ValidityWarning`
    is emitted and the nearest row of the table is used.
    """
    depths, thresholds, factors = zip(*SATO_THRESHOLD_BY_DEPTH)
    if (p_th is None or e is None) and not depths[0] <= ballast_depth <= depths[-1]:
        _warn(f"Sato threshold law: ballast depth {ballast_depth} m is outside the "
              f"{depths[0]}-{depths[-1]} m of Table 3.5; the nearest row is used")
    if p_th is None:
        p_th = float(np.interp(ballast_depth, depths, thresholds))
    if e is None:
        e = float(np.interp(ballast_depth, depths, factors))
    excess = np.maximum(_pressure_kpa(ballast_force, contact_area) - p_th, 0.0)
    return d * excess**2 * e * _passes(passes) * MM


def sato_force(ballast_force, passes, *, a: float = 4.365, b: float = 5.276) -> np.ndarray:
    """The Sato form used in the thesis's Chapter 7, Eq. 7.1: ``S_N = a * P_b**b * N``.

    Inputs: ballast_force [N], the peak bearer-ballast contact force at one
    bearer end; passes N [-]. Output: settlement [m].

    Unit choice: the thesis states P_b in kN and S_N is in mm, but taken
    literally that gives 4.365 * 40**5.276 = 1.2e9 mm per pass for a 40 kN
    bearer force. Only with P_b in MN do the constants give rates of the order
    of Guérin's law, on whose axes Fig. 7.14-7.15 plot them (1e-8..1e-5 mm per
    pass for a 100-150 kN wheel on 20-150 kN/mm), so here P_b = F / 1e6 [MN] and S_N [mm] * 1e-3 -> m. (Equivalently: P_b in kN
    with a = 4.365 * 1e-3**5.276 = 6.5e-16.)

    Defaults: a = 4.365, b = 5.276 (Eq. 7.1, from [135]).

    Validity: the thesis applies it to wheel loads of 40-360 kN on trackbed
    stiffness 20-150 kN/mm per bearer end (Table 7.2); it rises with trackbed
    stiffness because the bearer force does (§7.3), unlike track experience.
    """
    p_mn = _magnitude(ballast_force) / 1e6
    return a * p_mn**b * _passes(passes) * MM


def sato_growth(ballast_force, acceleration, trackbed_stiffness, *, a: float,
                tonnage_rate: float, speed: float, rail_factor: float = 1.0,
                subgrade_factor: float = 1.0, alpha: float = 0.31, beta: float = 0.98,
                gamma: float = 1.10, delta: float = 0.21, epsilon: float = 0.26,
                contact_area: float = BEARER_END_AREA,
                rail_bending_stiffness: float = EI_60E1,
                sleeper_spacing: float = 0.65) -> np.ndarray:
    """Sato's rate of growth of track irregularities, thesis Eq. 3.6-3.8.

    ``S = a * T**alpha * V**beta * M**gamma * L**delta * P**epsilon`` [mm/100 days]
    with the structure factor ``M = P_b * y_s'' * I`` (Eq. 3.7) and the impact
    coefficient ``I ~ 1 / sqrt(EI * k)`` (Eq. 3.8).

    Inputs (per bearer end, from the VTI run): ballast_force [N] (peak; P_b =
    F / contact_area), acceleration [m/s^2] (peak bearer acceleration y_s''),
    trackbed_stiffness [N/m] per bearer end. Output: growth of the track
    irregularity in m per 100 days (the thesis's mm/100 days times 1e-3). It is
    a track-quality rate, not a settlement per pass (Table 3.6).

    Scenario coefficients (SI): tonnage_rate [kg/s] -> T = rate * 1 year / 1e9
    [MGT/year]; speed [m/s] -> V = 3.6 * speed [km/h]; rail_factor L (1 for
    CWR, 10 for jointed rail); subgrade_factor P (1 good, 10 bad subgrade).

    Structure factor, as built here from VTI outputs: M = P_b[kPa] *
    y_s''[m/s^2] * I, where Eq. 3.8 gives I only up to a constant, so it is
    normalised to 1 on the thesis's reference track (Table 7.1: 60E1 rail,
    80 kN/mm per bearer end every 0.65 m):
    I = sqrt(EI_60E1 * k_ref / (EI * k)), k = trackbed_stiffness /
    sleeper_spacing [N/m^2], k_ref = 80e6 / 0.65 N/m^2.

    Defaults: alpha, beta, gamma, delta, epsilon = 0.31, 0.98, 1.10, 0.21,
    0.26 (Sato [88], quoted in §3.4). The correction factor a has no default:
    the thesis gives no value and it depends on the units of M chosen above;
    it must be calibrated (e.g. to recorded track-quality data).

    Validity: L and P between 1 and 10 (a :class:`ValidityWarning` otherwise);
    derived by Sato for track quality on Japanese lines, not for settlement.
    """
    for name, value in (("rail_factor", rail_factor), ("subgrade_factor", subgrade_factor)):
        if not 1.0 <= value <= 10.0:
            _warn(f"Sato growth law: {name} = {value} is outside Sato's range 1..10")
    k = _nonzero_magnitude(trackbed_stiffness, "trackbed_stiffness") / sleeper_spacing
    impact = np.sqrt(EI_60E1 * REFERENCE_SUPPORT_MODULUS / (rail_bending_stiffness * k))
    structure = _pressure_kpa(ballast_force, contact_area) * _magnitude(acceleration) * impact
    tonnage = tonnage_rate * SECONDS_PER_YEAR / 1e9
    speed_kmh = 3.6 * speed
    growth_mm = (a * tonnage**alpha * speed_kmh**beta * structure**gamma
                 * rail_factor**delta * subgrade_factor**epsilon)
    return growth_mm * MM


# ---------------------------------------------------------------------------
# Guérin and Fröhling (Tables 3.2 and 3.3)
# ---------------------------------------------------------------------------

def guerin(displacement, passes, *, const1: float = 1.44e-6, const2: float = 2.51) -> np.ndarray:
    """Guérin's rate law, Table 3.2: ``dS_N/dN = const1 * d_b,max**const2``; returns rate * N.

    Inputs: displacement [m], the peak bearer (ballast) displacement at one
    bearer end; passes N [-]. Output: settlement [m] after N passes at that
    displacement.

    Units: d in mm and dS/dN in mm per pass (d [m] * 1e3 -> mm; result * 1e-3
    -> m). The thesis does not state them; with d in mm a 1.4 mm crossing-bearer
    displacement (Table 8.1) gives 3.2e-6 mm per pass, about 1 mm per 100 days
    on a busy line, a plausible top-level growth, which Guérin's law matches best
    of the literature laws (§8.3); with d in um the same bearer would settle
    0.1 mm per pass.

    Defaults: const1 = 1.44e-6, const2 = 2.51 (Table 3.2, Guérin [92]).

    Validity: derived from one-third scale ballast-box tests simulating 20 t
    axles at 250 km/h (30 Hz loading, §3.3.1), for the second, linear phase of
    settlement; the thesis gives no displacement range.
    """
    d_mm = _magnitude(displacement) / MM
    return const1 * d_mm**const2 * _passes(passes) * MM


#: Trackbed stiffness range [N/m] for which Fröhling's Table 3.3 constants are
#: valid (§3.3.2: 60-132 kN/mm; §7.3 says 60-130).
FROHLING_STIFFNESS_RANGE = (60e6, 132e6)
_FROHLING_TABLE = (194.0, -1.96, 1.34)


def frohling(trackbed_stiffness, ballast_force, static_ballast_force, passes, *,
             const1: float = 194.0, const2: float = -1.96, const3: float = 1.34,
             const4: float = 1.0) -> np.ndarray:
    """Fröhling's law, Table 3.3: ``S_N = [const1 + const2 * (K_s/const3) * (P_dyn/P_sta)]**const4 * ln N``.

    Inputs: trackbed_stiffness K_s [N/m] per bearer end; ballast_force [N] and
    static_ballast_force [N] at that end, whose ratio stands for Fröhling's
    dynamic-to-static load ratio P_dyn/P_sta (Table 3.6: "dynamic wheel load
    w.r.t. nominal"); passes N >= 1. Output: settlement [m].

    Units: K_s in kN/mm (N/m * 1e-6), S_N in mm (result * 1e-3 -> m). With
    these the bracket vanishes at K_s = -const1 * const3 / const2 = 132.6 kN/mm
    for P_dyn/P_sta = 1, the 132 the thesis quotes (§3.3.2 writes "kN/m", a
    slip for kN/mm). Above it the bracket, and with const4 = 1 the settlement,
    is negative: the "reversal trend" with no physical meaning. A negative
    bracket with a non-integer const4 gives NaN.

    Defaults: const1 = 194, const2 = -1.96, const3 = 1.34 (Table 3.3, Fröhling
    [86]). const4 is missing from the thesis's Table 3.3; 1 is a placeholder,
    to be replaced by Fröhling's value.

    Validity: the Table 3.3 constants hold for 60-132 kN/mm; with them, a
    stiffness outside that range emits a :class:`ValidityWarning` (below
    60 kN/mm the thesis finds the output still reasonable). A non-positive
    bracket always emits one. In-situ data of a 26 t axle line (Table 3.4).
    Note that, with const2 < 0 inside the bracket, a larger dynamic ratio
    *lowers* the prediction.
    """
    k = np.asarray(trackbed_stiffness, dtype=float)
    ratio = _force_ratio(ballast_force, static_ballast_force)
    n = _passes(passes, minimum=1.0)
    low, high = FROHLING_STIFFNESS_RANGE
    if (const1, const2, const3) == _FROHLING_TABLE and np.any((k < low) | (k > high)):
        _warn(f"Fröhling law: trackbed stiffness outside {low / 1e6:g}-{high / 1e6:g} kN/mm, "
              "the range of the Table 3.3 constants (min "
              f"{np.min(k) / 1e6:g}, max {np.max(k) / 1e6:g} kN/mm)")
    bracket = const1 + const2 * (k / 1e6 / const3) * ratio
    bad = bracket <= 0
    if np.any(bad):
        # say which of the two factors put it there: the stiffness or the load ratio
        ratio_b = np.broadcast_to(ratio, bracket.shape)[bad]
        k_b = np.broadcast_to(k, bracket.shape)[bad] / 1e6
        worst = int(np.argmin(bracket[bad]))
        k_limit = -const1 * const3 / const2
        why = (f"the trackbed stiffness {k_b[worst]:.4g} kN/mm is above {k_limit:.4g} kN/mm"
               if k_b[worst] > k_limit else
               f"the load ratio P_dyn/P_sta = {ratio_b[worst]:.3g} at K_s = {k_b[worst]:.4g} kN/mm is above "
               f"{k_limit / k_b[worst]:.3g} (the bracket vanishes where K_s * P_dyn/P_sta = {k_limit:.4g} kN/mm)")
        _warn(f"Fröhling law: the bracket const1 + const2*(K_s/const3)*(P_dyn/P_sta) is <= 0 at "
              f"{int(np.count_nonzero(bad))} point(s), so the settlement there is negative or undefined: "
              f"at the lowest, {why}")
    with np.errstate(invalid="ignore"):
        s_mm = bracket**const4 * np.log(n)
    return s_mm * MM


# ---------------------------------------------------------------------------
# Energy laws: Eq. 7.2, Eq. 8.1 and the dissipated-energy variant
# ---------------------------------------------------------------------------

def energy_total(ballast_energy, passes, *, A1: float = 1e-3, A2: float = 2.5) -> np.ndarray:
    """The thesis's energy law, Eq. 7.2: ``S_N = A1 * N * E_b,max**A2``.

    Inputs: ballast_energy [J], the peak energy transmitted to the ballast at
    one bearer end per pass (§7.1: the product of bearer-ballast force and
    bearer displacement); passes N [-]. Output: settlement [m].

    Unit choice: E in kJ (J * 1e-3), S_N in mm (* 1e-3 -> m). The glossary
    gives E_b,max in N m, but with E in J the law gives 0.001 * 25**2.5 = 3 mm
    per pass for a typical 25 J, a million times Guérin's rate; in kJ it gives
    1e-8..1e-5 mm per pass for a 100-150 kN wheel on 20-150 kN/mm, the band of
    Guérin's and Sato's predictions it was tuned to lie in (§7.3). kJ also makes Eq. 7.2 and Eq. 8.1 agree at
    E = 19 J, a realistic ballast energy (with J they would agree only at 0.02 J).

    Defaults: A1 = 0.001, A2 = 2.5 (§7.3, tuned "between the Guérin's and the
    Sato's prediction").

    Validity: tuned on the thesis's 2-D plain-line model (wheel loads
    40-210 kN, trackbed 20-150 kN/mm per bearer end, 100 km/h; Tables 7.2,
    7.4); not validated against measurements (§9.2).
    """
    e_kj = _magnitude(ballast_energy) / KJ
    return A1 * _passes(passes) * e_kj**A2 * MM


def energy_total_dynamic(ballast_energy, ballast_force, static_ballast_force, passes, *,
                         A1: float = 1.935e-5, A2: float = 1.5, A3: float = 5.0) -> np.ndarray:
    """The energy law with the dynamic ballast force ratio, Eq. 8.1.

    ``S_N = A1 * N * E_b,max**A2 * (F_b,max / F_b,stat)**A3``

    Inputs: ballast_energy [J] (peak, per pass), ballast_force F_b,max [N]
    (peak), static_ballast_force F_b,stat [N] (under the static wheel load), all
    at one bearer end; passes N [-]. Output: settlement [m].

    Units as :func:`energy_total`: E in kJ, S_N in mm (-> m); the force ratio is
    dimensionless.

    Defaults: A1 = 1.935e-5, A2 = 1.5, A3 = 5 (§8.2, best fit to the
    track-recording (TRC) data of the study crossing).

    Validity: calibrated against one UK crossing (cast crossing, Mark IV coach
    traffic, §8.2); §9.2 asks for laboratory and further site validation. The
    fifth power makes it very sensitive to the force ratio.
    """
    e_kj = _magnitude(ballast_energy) / KJ
    ratio = _force_ratio(ballast_force, static_ballast_force)
    return A1 * _passes(passes) * e_kj**A2 * ratio**A3 * MM


#: Placeholder coefficient of :func:`energy_dissipated`: A1 of Eq. 7.2 times
#: (2/pi)**2.5 = 3.234e-4, see there.
DISSIPATED_A1 = 1e-3 * (2.0 / math.pi) ** 2.5


def energy_dissipated(dissipated_energy, passes, *, A1: float = DISSIPATED_A1,
                      A2: float = 2.5) -> np.ndarray:
    """Settlement driven by the energy dissipated in the trackbed: ``S_N = A1 * N * E_d**A2``.

    Not in the thesis: §7.2 and §9.2 leave it as further work, observing that
    only the dissipated part of the energy transmitted to the sub-structure is
    associated with material degradation. The form is Eq. 7.2's with the
    dissipated energy per pass as the driver.

    Inputs: dissipated_energy E_d [J], the energy dissipated in the trackbed
    at one bearer end during one pass (e.g. the integral of damper force times
    velocity over the pass); passes N [-]. Output: settlement [m].

    Units as :func:`energy_total`: E_d in kJ, S_N in mm (-> m).

    Defaults: A2 = 2.5 as Eq. 7.2. A1 = 3.234e-4 is a PLACEHOLDER to be
    calibrated against measured settlement. It was chosen so that the law
    gives the same rate as Eq. 7.2 on the thesis's reference trackbed, loss
    factor eta = 0.5 (Table 7.1), under a harmonic load cycle of amplitude X:
    there the transmitted energy (force times displacement at the peak) is
    E_b = k X^2 and the hysteretic loss per cycle E_d = pi * eta * k X^2 =
    (pi/2) E_b, so A1 * (pi/2 E_b)**2.5 = 0.001 * E_b**2.5 requires
    A1 = 0.001 * (2/pi)**2.5. On any other damping the two laws differ, which is
    the point of the variant.

    Validity: none established (no calibration data).
    """
    e_kj = _magnitude(dissipated_energy) / KJ
    return A1 * _passes(passes) * e_kj**A2 * MM


def power_product(A: float, exponents: Mapping[str, float], inputs: Mapping[str, Any]) -> np.ndarray:
    """A user-defined law: ``S_N = A * N * prod_i x_i**p_i``.

    ``inputs`` maps names of :data:`VOCABULARY` to arrays in SI units and must
    contain "passes" (N) and every name of ``exponents`` (p_i). ``A`` carries the
    units that make the result metres: [m / prod(unit_i**p_i)] per pass. The
    x_i enter by magnitude. Lets a scenario file define a new law without code,
    e.g. Guérin's law is A = 1e-3 * 1.44e-6 * 1e3**2.51, exponents
    {"displacement": 2.51}.
    """
    allowed = [name for name in VOCABULARY if name != "passes"]
    unknown = [name for name in exponents if name not in allowed]
    if unknown:
        raise ValueError(f"power_product: unknown input name(s) {unknown}; "
                         f"known: {', '.join(allowed)}")
    missing = [name for name in ("passes", *exponents) if name not in inputs]
    if missing:
        raise ValueError(f"power_product: missing input(s) {missing}")
    s = A * _passes(inputs["passes"])
    for name, p in exponents.items():
        s = s * _magnitude(inputs[name]) ** p
    return np.asarray(s, dtype=float)


# ---------------------------------------------------------------------------
# Cycle-count laws of Tables 3.2 and 3.3, for comparison.
# They depend on N only (some on the first-cycle settlement S_1); S in mm.
# ---------------------------------------------------------------------------

def shenton(passes, *, s1: float, const: float = 0.2) -> np.ndarray:
    """Shenton [100], tri-axial tests (Table 3.2): ``S_N = S_1 * (1 + const * log10 N)``.

    Inputs: passes N >= 1. s1: settlement after the first cycle [m] (no default).
    Output [m]. Default const = 0.2. Validity: dry ballast, 10-30 t axles,
    0.1-30 Hz (§3.3.1).
    """
    return s1 * (1.0 + const * np.log10(_passes(passes, minimum=1.0)))


def selig_lab(passes, *, const1: float = 4.3, const2: float = 0.17) -> np.ndarray:
    """Selig [101], tri-axial and box tests (Table 3.2): ``S_N = const1 * N**const2`` [mm].

    Inputs: passes N. Output [m] (mm * 1e-3). Defaults 4.3, 0.17. Validity:
    0.22-21.8 kN cycles on a timber bearer segment (35 t axle, §3.3.1).
    """
    return const1 * _passes(passes) ** const2 * MM


def steward_lab(passes, *, s1: float, const: float = 0.35) -> np.ndarray:
    """Steward [99], reduced-scale box tests (Table 3.2): ``S_N = S_1 * (1 + const * ln N)``.

    Inputs: passes N >= 1; s1 [m], first-cycle settlement (no default). Output
    [m]. Default const = 0.35 (0.63 for uncompacted ballast). Validity: half
    timber bearer, 30 t axle equivalent.
    """
    return s1 * (1.0 + const * np.log(_passes(passes, minimum=1.0)))


def jeffs(passes, *, const1: float = 90.0, const2: float = 0.006, const3: float = 0.00015,
          const4: float = 12.5, const5: float = 0.000015) -> np.ndarray:
    """Jeffs [93], box tests (Table 3.2), two branches [mm].

    ``S_N = const1 + const2 * log10 N + const3 * N`` for N < 200000,
    ``S_N = const4 + const5 * N`` for N >= 200000.

    Inputs: passes N >= 1. Output [m]. Defaults 90, 0.006, 0.00015, 12.5,
    0.000015 (Table 3.2). As printed the branches do not meet: 120.03 mm just
    below N = 200000, 15.5 mm at it, so some constant is likely mis-transcribed;
    use for comparison only. Validity: 32.5-50 t axles, 6 and 10 Hz.
    """
    n = _passes(passes, minimum=1.0)
    early = const1 + const2 * np.log10(n) + const3 * n
    late = const4 + const5 * n
    return np.where(n < 200000, early, late) * MM


def indraratna_power(passes, *, s1: float, const: float = 0.106) -> np.ndarray:
    """Indraratna [83, 94, 95], large-scale rig (Table 3.2): ``S_N = S_1 * N**const``.

    Inputs: passes N; s1 [m] (no default). Output [m]. Default const = 0.106.
    Validity: 25 t axle, 15 Hz, timber bearer (§3.3.1).
    """
    return s1 * _passes(passes) ** const


def indraratna_log(passes, *, s1: float, const1: float = 0.43, const2: float = 1.6) -> np.ndarray:
    """Indraratna [83, 94, 95] (Table 3.2): ``S_N = S_1 * (1 + const1 * ln N + 0.5 * const2 * (ln N)**2)``.

    The table prints "ln N^2"; read as (ln N)^2, the form of Indraratna's
    model (ln(N^2) = 2 ln N would merely add to const1). Inputs: passes N >= 1;
    s1 [m] (no default). Output [m]. Defaults 0.43, 1.6.
    """
    ln_n = np.log(_passes(passes, minimum=1.0))
    return s1 * (1.0 + const1 * ln_n + 0.5 * const2 * ln_n**2)


def thom(passes) -> np.ndarray:
    """Thom [96], Nottingham full-scale box (Table 3.2): ``S_N = (log10 N - 2.4)**2`` [mm].

    Inputs: passes N >= 1. Output [m]. No constants. Validity: only above
    N = 10**2.4 = 251, where the parabola starts rising; below it the formula
    falls with N and a :class:`ValidityWarning` is emitted. 4-94 kN at 3 Hz.
    """
    n = _passes(passes, minimum=1.0)
    if np.any(n < 10**2.4):
        _warn("Thom law: N < 10**2.4 = 251, where (log10 N - 2.4)**2 decreases with N")
    return (np.log10(n) - 2.4) ** 2 * MM


def cedex_bituminous(passes, *, const1: float = 0.07, const2: float = 0.1625) -> np.ndarray:
    """Cedex [97, 98] track box with bituminous sub-ballast (Table 3.2): ``S_N = const1 * N**const2`` [mm].

    Inputs: passes N. Output [m]. Defaults 0.07, 0.1625. Validity: Spanish
    high-speed construction, 300-360 km/h loading (7-40 Hz).
    """
    return const1 * _passes(passes) ** const2 * MM


def cedex(passes, *, const3: float = 0.85, const4: float = 0.18) -> np.ndarray:
    """Cedex [97, 98] track box, granular sub-ballast (Table 3.2): ``S_N = const3 * N**const4`` [mm].

    Inputs: passes N. Output [m]. Defaults 0.85, 0.18.
    """
    return const3 * _passes(passes) ** const4 * MM


def partington(passes, *, const1: float = 0.29, const2: float = 1.77) -> np.ndarray:
    """Partington [108], BR rolling-load rig (Table 3.3): ``S_N = const1 * (log10 N)**const2`` [mm].

    Inputs: passes N >= 1. Output [m]. Defaults 0.29, 1.77 (0.38, 1.71 for the
    high-load vehicle). Validity: 1000 passes over a 0.10 rad dipped joint.
    """
    return const1 * np.log10(_passes(passes, minimum=1.0)) ** const2 * MM


def steward_in_situ(passes, *, s1: float, const: float = 0.29) -> np.ndarray:
    """Steward [99], four test sites (Table 3.3): ``S_N = S_1 * (1 + const * log10 N)``.

    Inputs: passes N >= 1; s1 [m] (no default). Output [m]. Default 0.29.
    """
    return s1 * (1.0 + const * np.log10(_passes(passes, minimum=1.0)))


def selig_in_situ(passes, *, const1: float = 0.0035, const2: float = 0.21) -> np.ndarray:
    """Selig [101], FAST test track (Table 3.3): ``S_N = const1 * N**const2`` [mm].

    Inputs: passes N. Output [m]. Defaults 0.0035, 0.21. As printed it gives
    0.06 mm after 1e6 cycles, 700 times less than Selig's laboratory law; the
    unit of const1 is probably not mm.
    """
    return const1 * _passes(passes) ** const2 * MM


# ---------------------------------------------------------------------------
# Registry
# ---------------------------------------------------------------------------

_SIGN_TESTS: Mapping[str, Callable[[float], bool]] = MappingProxyType({
    "positive": lambda v: v > 0,
    "negative": lambda v: v < 0,
    "nonnegative": lambda v: v >= 0,
    "any": lambda v: True,
})


class UnknownLawError(InputError, KeyError):
    """An unknown settlement-law name; the message lists the known ones."""

    def __str__(self) -> str:
        # KeyError would print the message with quotes around it.
        return str(self.args[0]) if self.args else ""


def _suggestion(name: str, candidates) -> str:
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


@dataclass(frozen=True)
class LawInfo:
    """What a caller needs to use a law without reading its code.

    name: the registry key. func: the law. inputs: the VOCABULARY names it
    takes as arrays. defaults: coefficient -> default (None: derived from
    another coefficient, see the law's docstring). required: coefficients
    without a default. signs: coefficient -> "positive" | "negative" |
    "nonnegative" | "any". linear_in_passes: True if S is rate * N.
    output: what the law returns. source: the thesis's equation/table and reference.
    variadic_inputs: the law takes a mapping of inputs (power_product).
    """

    name: str
    func: Callable[..., np.ndarray]
    inputs: tuple[str, ...]
    defaults: Mapping[str, Any] = field(default_factory=dict, compare=False)
    signs: Mapping[str, str] = field(default_factory=dict, compare=False)
    required: tuple[str, ...] = ()
    linear_in_passes: bool = True
    output: str = "settlement [m] after `passes` passes"
    source: str = ""
    variadic_inputs: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "defaults", MappingProxyType(dict(self.defaults)))
        object.__setattr__(self, "signs", MappingProxyType(dict(self.signs)))
        unknown_inputs = set(self.inputs) - set(VOCABULARY)
        bad_signs = {s for s in self.signs.values() if s not in _SIGN_TESTS}
        stray = set(self.signs) - set(self.coefficient_names)
        if unknown_inputs or bad_signs or stray:
            raise ValueError(f"LawInfo {self.name!r}: inputs {unknown_inputs or ''} "
                             f"signs {bad_signs or ''} {stray or ''} not understood")

    @property
    def coefficient_names(self) -> tuple[str, ...]:
        return tuple(self.defaults) + tuple(self.required)

    def check_coefficients(self, coefficients: Mapping[str, Any]) -> None:
        """Raise ValueError for an unknown coefficient name or a value of the wrong sign."""
        for key, value in coefficients.items():
            if key not in self.coefficient_names:
                raise ValueError(f"law {self.name!r} has no coefficient {key!r}"
                                 f"{_suggestion(key, self.coefficient_names)} "
                                 f"(its coefficients: {', '.join(self.coefficient_names)})")
            sign = self.signs.get(key)
            if sign is None or value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"coefficient {key!r} of law {self.name!r} must be a number, "
                                 f"got {value!r}")
            if not _SIGN_TESTS[sign](cast(float, value)):
                raise ValueError(f"coefficient {key!r} of law {self.name!r} must be {sign}, "
                                 f"got {value!r}")

    def coefficients(self, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The defaults updated with ``overrides``, checked; every required one must be given."""
        overrides = dict(overrides or {})
        self.check_coefficients(overrides)
        missing = [k for k in self.required if k not in overrides]
        if missing:
            raise ValueError(f"law {self.name!r} needs coefficient(s) {', '.join(missing)}, "
                             "which have no default")
        merged = {k: v for k, v in self.defaults.items() if v is not None}
        merged.update({k: v for k, v in overrides.items() if v is not None})
        return merged

    def evaluate(self, inputs: Mapping[str, Any],
                 overrides: Mapping[str, Any] | None = None) -> np.ndarray:
        """Call the law on ``inputs`` (VOCABULARY name -> array) with checked coefficients."""
        coefficients = self.coefficients(overrides)
        if self.variadic_inputs:
            return self.func(inputs=inputs, **coefficients)
        missing = [k for k in self.inputs if k not in inputs]
        if missing:
            raise ValueError(f"law {self.name!r} needs input(s) {', '.join(missing)}")
        return self.func(**{k: inputs[k] for k in self.inputs}, **coefficients)


def _registry(*infos: LawInfo) -> Mapping[str, LawInfo]:
    return MappingProxyType({info.name: info for info in infos})


_POS = "positive"
_NONNEG = "nonnegative"

LAWS: Mapping[str, LawInfo] = _registry(
    LawInfo("sato_power", sato_power, ("ballast_force", "passes"),
            defaults={"b": 1, "a": None, "c": None, "contact_area": BEARER_END_AREA},
            signs={"a": _POS, "b": _POS, "c": _POS, "contact_area": _POS},
            source="Sato power form, Eq. 3.4, Table 3.5 [114]"),
    LawInfo("sato_threshold", sato_threshold, ("ballast_force", "passes"),
            defaults={"d": 2.70e-10, "ballast_depth": 0.30, "p_th": None, "e": None,
                      "contact_area": BEARER_END_AREA},
            signs={"d": _POS, "ballast_depth": _POS, "p_th": _NONNEG, "e": _POS,
                   "contact_area": _POS},
            source="Sato threshold form, Eq. 3.5, Table 3.5 [114]"),
    LawInfo("sato_force", sato_force, ("ballast_force", "passes"),
            defaults={"a": 4.365, "b": 5.276}, signs={"a": _POS, "b": _POS},
            source="Sato form of Eq. 7.1 [135]"),
    LawInfo("sato_growth", sato_growth, ("ballast_force", "acceleration", "trackbed_stiffness"),
            defaults={"rail_factor": 1.0, "subgrade_factor": 1.0, "alpha": 0.31, "beta": 0.98,
                      "gamma": 1.10, "delta": 0.21, "epsilon": 0.26,
                      "contact_area": BEARER_END_AREA, "rail_bending_stiffness": EI_60E1,
                      "sleeper_spacing": 0.65},
            required=("a", "tonnage_rate", "speed"),
            signs={"a": _POS, "tonnage_rate": _POS, "speed": _POS, "rail_factor": _POS,
                   "subgrade_factor": _POS, "alpha": _NONNEG, "beta": _NONNEG,
                   "gamma": _NONNEG, "delta": _NONNEG, "epsilon": _NONNEG,
                   "contact_area": _POS, "rail_bending_stiffness": _POS,
                   "sleeper_spacing": _POS},
            linear_in_passes=False,
            output="growth of track irregularity [m per 100 days]",
            source="Sato track-quality growth, Eq. 3.6-3.8 [88]"),
    LawInfo("guerin", guerin, ("displacement", "passes"),
            defaults={"const1": 1.44e-6, "const2": 2.51},
            signs={"const1": _POS, "const2": _POS},
            source="Guérin, Table 3.2 [92]"),
    LawInfo("frohling", frohling,
            ("trackbed_stiffness", "ballast_force", "static_ballast_force", "passes"),
            defaults={"const1": 194.0, "const2": -1.96, "const3": 1.34, "const4": 1.0},
            signs={"const1": _POS, "const2": "negative", "const3": _POS, "const4": _POS},
            linear_in_passes=False,
            source="Fröhling, Table 3.3 [86] (const4 not in the thesis: placeholder 1)"),
    LawInfo("energy_total", energy_total, ("ballast_energy", "passes"),
            defaults={"A1": 1e-3, "A2": 2.5}, signs={"A1": _POS, "A2": _POS},
            source="thesis energy law, Eq. 7.2"),
    LawInfo("energy_total_dynamic", energy_total_dynamic,
            ("ballast_energy", "ballast_force", "static_ballast_force", "passes"),
            defaults={"A1": 1.935e-5, "A2": 1.5, "A3": 5.0},
            signs={"A1": _POS, "A2": _POS, "A3": _NONNEG},
            source="thesis energy law with dynamic force ratio, Eq. 8.1"),
    LawInfo("energy_dissipated", energy_dissipated, ("dissipated_energy", "passes"),
            defaults={"A1": DISSIPATED_A1, "A2": 2.5}, signs={"A1": _POS, "A2": _POS},
            source="dissipated-energy variant of Eq. 7.2 (further work, §7.2, §9.2); "
                   "A1 is a placeholder"),
    LawInfo("power_product", power_product, ("passes",),
            required=("A", "exponents"), signs={"A": _POS},
            variadic_inputs=True,
            source="user-defined power product S = A N prod x_i^p_i"),
    LawInfo("shenton", shenton, ("passes",), defaults={"const": 0.2}, required=("s1",),
            signs={"const": _POS, "s1": _POS}, linear_in_passes=False,
            source="Shenton, Table 3.2 [100]"),
    LawInfo("selig_lab", selig_lab, ("passes",), defaults={"const1": 4.3, "const2": 0.17},
            signs={"const1": _POS, "const2": _POS}, linear_in_passes=False,
            source="Selig laboratory, Table 3.2 [101]"),
    LawInfo("steward_lab", steward_lab, ("passes",), defaults={"const": 0.35},
            required=("s1",), signs={"const": _POS, "s1": _POS}, linear_in_passes=False,
            source="Steward laboratory, Table 3.2 [99]"),
    LawInfo("jeffs", jeffs, ("passes",),
            defaults={"const1": 90.0, "const2": 0.006, "const3": 0.00015, "const4": 12.5,
                      "const5": 0.000015},
            signs={f"const{i}": _NONNEG for i in range(1, 6)}, linear_in_passes=False,
            source="Jeffs, Table 3.2 [93]"),
    LawInfo("indraratna_power", indraratna_power, ("passes",), defaults={"const": 0.106},
            required=("s1",), signs={"const": _POS, "s1": _POS}, linear_in_passes=False,
            source="Indraratna power form, Table 3.2 [83, 94, 95]"),
    LawInfo("indraratna_log", indraratna_log, ("passes",),
            defaults={"const1": 0.43, "const2": 1.6}, required=("s1",),
            signs={"const1": _NONNEG, "const2": _NONNEG, "s1": _POS}, linear_in_passes=False,
            source="Indraratna logarithmic form, Table 3.2 [83, 94, 95]"),
    LawInfo("thom", thom, ("passes",), linear_in_passes=False, source="Thom, Table 3.2 [96]"),
    LawInfo("cedex_bituminous", cedex_bituminous, ("passes",),
            defaults={"const1": 0.07, "const2": 0.1625},
            signs={"const1": _POS, "const2": _POS}, linear_in_passes=False,
            source="Cedex, bituminous sub-ballast, Table 3.2 [97, 98]"),
    LawInfo("cedex", cedex, ("passes",), defaults={"const3": 0.85, "const4": 0.18},
            signs={"const3": _POS, "const4": _POS}, linear_in_passes=False,
            source="Cedex, Table 3.2 [97, 98]"),
    LawInfo("partington", partington, ("passes",), defaults={"const1": 0.29, "const2": 1.77},
            signs={"const1": _POS, "const2": _POS}, linear_in_passes=False,
            source="Partington, Table 3.3 [108]"),
    LawInfo("steward_in_situ", steward_in_situ, ("passes",), defaults={"const": 0.29},
            required=("s1",), signs={"const": _POS, "s1": _POS}, linear_in_passes=False,
            source="Steward in situ, Table 3.3 [99]"),
    LawInfo("selig_in_situ", selig_in_situ, ("passes",),
            defaults={"const1": 0.0035, "const2": 0.21},
            signs={"const1": _POS, "const2": _POS}, linear_in_passes=False,
            source="Selig in situ, Table 3.3 [101]"),
)


def law(name: str) -> LawInfo:
    """The registry entry of ``name``; UnknownLawError (a KeyError) lists the known names."""
    try:
        return LAWS[name]
    except (KeyError, TypeError):
        pass
    hint = _suggestion(str(name).lower(), LAWS) if isinstance(name, str) else ""
    raise UnknownLawError(f"unknown settlement law {name!r}{hint or '.'} "
                          f"Known laws: {', '.join(LAWS)}")
