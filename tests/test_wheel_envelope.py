"""The contact table as the wheel's circle meets the rail along x
(vtirun.contact.wheel_envelope), against closed forms of a rigid circle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtirun.contact.wheel_envelope import wheel_envelope

R = 0.46  # rolling radius [m]


def table(gap_of_x, x, n_fields=3):
    """packed (n_fields, 2, n_x, 1): row 0 the gap, row 1 the position x itself (to see
    where each value was taken from), row 2 a constant."""
    packed = np.zeros((n_fields, 2, x.size, 1))
    packed[0, :, :, 0] = gap_of_x(x)
    packed[1, :, :, 0] = x
    packed[2] = 7.0
    return packed


def test_a_step_up_becomes_the_circle_rolling_onto_its_edge():
    """A blunt nose tip standing h proud at x0: the circle first touches its edge
    sqrt(2 R h - h^2) before it and its centre then rises as R - sqrt(R^2 - d^2)."""
    h, x0 = 1.3e-3, 0.0
    x = np.round(np.arange(-0.1, 0.05, 1e-3), 9)
    packed = table(lambda x: np.where(x < x0, 0.0, -h), x)
    out = wheel_envelope(packed, x, R, n_point=3)
    d = x0 - x
    expected = np.where(x >= x0, -h, np.minimum(0.0, -h + R - np.sqrt(np.maximum(R * R - d * d, 0.0))))
    assert out[0, :, :, 0] == pytest.approx(np.broadcast_to(expected, (2, x.size)), abs=1e-15)
    reach = math.sqrt(2 * R * h - h * h)
    assert reach == pytest.approx(0.0346, abs=1e-4)
    touching = x[(out[0, 0, :, 0] < 0.0) & (x < x0)]
    assert touching[0] == pytest.approx(-reach, abs=1e-3)
    # where it touches ahead, the contact is the edge's: every other field comes from x0
    assert np.all(out[1, 0, (x < x0) & (out[0, 0, :, 0] < 0.0), 0] == x0)
    assert np.all(out[2] == 7.0)


def test_a_ramp_is_met_ahead_of_the_centre_and_lower_by_r_s_squared_over_two():
    s = 0.01
    x = np.arange(-0.1, 0.1, 5e-4)
    out = wheel_envelope(table(lambda x: -s * x, x), x, R, n_point=3)
    inner = (x > -0.05) & (x < 0.05)
    lowered = -s * x[inner] - out[0, 0, inner, 0]
    assert lowered == pytest.approx(R * (math.sqrt(1 + s * s) - 1.0), abs=2e-7)  # 23 um, to the grid's resolution
    ahead = out[1, 0, inner, 0] - x[inner]
    assert ahead == pytest.approx(s * R / math.sqrt(1 + s * s), abs=5e-4)


def test_a_gap_constant_along_x_is_left_as_it_is():
    x = np.linspace(-1.0, 1.0, 41)
    packed = table(lambda x: np.full(x.shape, 2e-4), x)
    assert np.array_equal(wheel_envelope(packed, x, R, n_point=3), packed)


def test_positions_without_contact_stay_without_and_are_never_chosen():
    x = np.round(np.arange(-0.05, 0.05, 1e-3), 9)
    packed = table(lambda x: np.where(x < 0.0, 0.0, -1e-3), x)
    packed[0, :, 60, 0] = np.nan                   # no contact at x = 0.010 m
    out = wheel_envelope(packed, x, R, n_point=3)
    assert np.isnan(out[0, :, 60, 0]).all()
    assert np.all(out[1, :, :, 0][np.isfinite(out[0, :, :, 0])] != x[60])
    with pytest.raises(ValueError, match="radius"):
        wheel_envelope(packed, x, 0.0, n_point=3)


def test_the_second_point_moves_with_the_first():
    x = np.round(np.arange(-0.05, 0.02, 1e-3), 9)
    packed = np.concatenate([table(lambda x: np.where(x < 0.0, 0.0, -1e-3), x)] * 2)
    packed[3] += 5e-4                              # the second point's gap: 0.5 mm above the first
    out = wheel_envelope(packed, x, R, n_point=3, second=3)
    assert out[3] - out[0] == pytest.approx(np.full(out[0].shape, 5e-4), abs=1e-15)
    assert np.array_equal(out[4], out[1])


def test_a_ramp_on_a_coarse_table_is_met_between_its_positions():
    """Positions 10 mm apart on a 1 % ramp: the circle touches s R = 4.6 mm ahead, between
    two positions. The lowest point over the interpolated rail is found there, so the gap
    is the closed form's to 1e-8 m, not up to h^2 / (8 R) = 27 um too high."""
    s, h = 0.01, 0.01
    x = np.arange(-0.2, 0.2 + h / 2, h)
    out = wheel_envelope(table(lambda x: -s * x, x), x, R, n_point=3)
    inner = (x > -0.1) & (x < 0.1)
    lowered = -s * x[inner] - out[0, 0, inner, 0]
    assert lowered == pytest.approx(R * (math.sqrt(1 + s * s) - 1.0), abs=1e-8)
    # the other fields are the interpolated rail's at the touching point
    assert out[1, 0, inner, 0] - x[inner] == pytest.approx(s * R, abs=2e-5)
