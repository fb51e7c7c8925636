"""The random trackbed field (vtirun.sweep.random_field) and its sweep axis: the sample
mean, COV, correlation length and cess-6ft correlation within tolerances taken from
their sampling distributions (4 standard errors, a fixed seed); a wrong correlation
length fails the same check; percentiles converge as samples grow; the axis and the
percentile table end to end."""

import numpy as np
import pytest
import yaml
from conftest import plain_line
from scipy import stats
from typer.testing import CliRunner

from vtirun.cli import app
from vtirun.post.settlement_table import case_percentiles, neighbour_difference
from vtirun.sweep.random_field import field_factor, lognormal_sigma

runner = CliRunner()

X = 0.6 * np.arange(40)  # sleepers [m]
LENGTH = 3.0  # correlation length [m], five sleeper spacings
COV, SIDES, M = 0.3, 0.6, 16000
Z = 4.0  # tolerance in standard errors: a false failure has odds of about 6e-5


@pytest.fixture(scope="module")
def factors():
    return field_factor(X, COV, LENGTH, "exponential", SIDES, seed=7, samples=M)


def _log_field(f: np.ndarray) -> np.ndarray:
    """The standard Gaussian field Y behind mean-one factors f."""
    s = lognormal_sigma(COV)
    return (np.log(f) + 0.5 * s**2) / s


def _lag_correlation(y: np.ndarray, lag: int) -> float:
    """Sample correlation across samples of Y at sleepers ``lag`` apart, same side, pooled."""
    a, b = y[:, :-lag, :].reshape(y.shape[0], -1), y[:, lag:, :].reshape(y.shape[0], -1)
    a, b = a - a.mean(axis=0), b - b.mean(axis=0)
    return float(np.mean((a * b).sum(axis=0) / np.sqrt((a * a).sum(axis=0) * (b * b).sum(axis=0))))


def _length_check(f: np.ndarray, claimed: float) -> tuple[float, float]:
    """The correlation length estimated at the lag ``claimed`` (where rho = 1/e for both
    kinds), and its tolerance: Z standard errors of L = -h / ln r for one pair of ends,
    SE(r) = (1 - rho^2) / sqrt(M), a bound for the pooled estimate."""
    lag = int(round(claimed / 0.6))
    r = _lag_correlation(_log_field(f), lag)
    estimate = -lag * 0.6 / np.log(r)
    rho = np.exp(-1.0)
    se = (1 - rho**2) / np.sqrt(f.shape[0]) * claimed / rho
    return estimate, Z * se


def test_sample_mean_within_its_standard_error(factors):
    """The grand mean of the factors is 1; its SE from the lognormal correlation of the ends."""
    s2 = lognormal_sigma(COV) ** 2
    corr = np.kron(np.exp(-np.abs(np.subtract.outer(X, X)) / LENGTH), [[1, SIDES], [SIDES, 1]])
    corr_k = (np.exp(s2 * corr) - 1) / (np.exp(s2) - 1)
    se = COV * np.sqrt(corr_k.mean() / M)
    assert abs(factors.mean() - 1.0) < Z * se


def test_sample_cov_within_its_standard_error(factors):
    """The per-end sample variance, pooled, is COV^2; SE of one end's sample variance
    sqrt((mu4 - v^2) / M) from the lognormal's fourth central moment (a bound for the pool)."""
    s2 = lognormal_sigma(COV) ** 2
    moment = [np.exp(k * (k - 1) * s2 / 2) for k in range(5)]  # E[K^k] of the mean-one lognormal
    mu4 = moment[4] - 4 * moment[3] + 6 * moment[2] - 3
    v = factors.reshape(M, -1).var(axis=0, ddof=1).mean()
    assert abs(v - COV**2) < Z * np.sqrt((mu4 - COV**4) / M)


def test_correlation_length_and_a_wrong_one_fails(factors):
    estimate, tol = _length_check(factors, LENGTH)
    assert abs(estimate - LENGTH) < tol
    assert tol < 0.1 * LENGTH  # tight enough to tell 25 % apart
    # the same check on a field of a 25 % longer correlation length fails
    longer = field_factor(X, COV, 1.25 * LENGTH, "exponential", SIDES, seed=7, samples=M)
    estimate, tol = _length_check(longer, LENGTH)
    assert abs(estimate - LENGTH) > tol


def test_gaussian_correlation_is_not_exponential():
    f = field_factor(X, COV, LENGTH, "gaussian", SIDES, seed=3, samples=M)
    estimate, tol = _length_check(f, LENGTH)  # rho(L) = 1/e for both kinds
    assert abs(estimate - LENGTH) < tol
    r_half = _lag_correlation(_log_field(f), 2)  # 1.2 m: exp(-0.16) gaussian, exp(-0.4) exponential
    se = (1 - np.exp(-0.32)) / np.sqrt(M)
    assert abs(r_half - np.exp(-0.16)) < Z * se


def test_cess_and_six_foot_correlated_by_the_factor(factors):
    y = _log_field(factors)
    r = np.mean([np.corrcoef(y[:, s, 0], y[:, s, 1])[0, 1] for s in range(X.size)])
    assert abs(r - SIDES) < Z * (1 - SIDES**2) / np.sqrt(M)


def test_deterministic_per_sample():
    a = field_factor(X, COV, LENGTH, "exponential", SIDES, seed=5, samples=6)
    b = field_factor(X, COV, LENGTH, "exponential", SIDES, seed=5, samples=range(3, 8))
    np.testing.assert_array_equal(a[3:], b[:3])  # sample k is the same whatever the number drawn
    assert not np.allclose(a, field_factor(X, COV, LENGTH, "exponential", SIDES, seed=6, samples=6))


def test_percentiles_converge_as_samples_grow():
    """P5, P50, P95 of K across samples: within Z standard errors of the exact lognormal
    quantiles at every size (SE = sqrt(q (1 - q) / M) / pdf), and the error falls with M."""
    q = (5.0, 50.0, 95.0)
    s = lognormal_sigma(COV)
    exact = stats.lognorm.ppf(np.array(q) / 100, s=s, scale=np.exp(-0.5 * s**2))
    f = field_factor(X, COV, LENGTH, "exponential", SIDES, seed=11, samples=6400).reshape(6400, -1)
    errors = []
    for m in (100, 400, 1600, 6400):
        got = case_percentiles(f[:m], q)  # (3, n_ends)
        se = np.sqrt(np.array(q) / 100 * (1 - np.array(q) / 100) / m) / stats.lognorm.pdf(
            exact, s=s, scale=np.exp(-0.5 * s**2))
        assert np.all(np.abs(got[:, 0] - exact) < Z * se)
        errors.append(np.mean(np.abs(got - exact[:, None])))
    assert errors[-1] < 0.25 * errors[0] and all(b < a for a, b in zip(errors, errors[1:]))


def test_neighbour_difference():
    s = np.array([[1.0, 2.0, 4.0, 2.5, 3.0, 2.0]])  # sleepers 0..2, [left, right]
    np.testing.assert_allclose(neighbour_difference(s), [[3.0, 0.5, 1.0, 0.5]])


def _sweep(tmp_path, field: dict, path: str = "track.trackbed") -> tuple:
    base = plain_line(**{"solver.time_step": 4e-5, "settlement": {
        "laws": [{"name": "guerin"}], "traffic": [{"trains_per_day": 40, "axles_per_train": 20}]}})
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    sweep = {"name": "field", "base": "base.yaml", "axes": [{"path": path, "name": "trackbed", "random_field": field}]}
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(sweep))
    return tmp_path / "sweep.yaml", tmp_path / "study.h5"


def test_sweep_axis_and_percentile_table(tmp_path):
    field = {"samples": 4, "cov": 0.3, "correlation_length": "3 m", "side_correlation": 0.5, "seed": 2}
    sweep, study = _sweep(tmp_path, field)
    listed = runner.invoke(app, ["sweep", str(sweep), "--list", "--format", "csv"])
    assert listed.exit_code == 0 and "sample 3" in listed.output
    res = runner.invoke(app, ["sweep", str(sweep), "-o", str(study)])
    assert res.exit_code == 0, res.output
    again = runner.invoke(app, ["sweep", str(sweep), "--list", "--format", "csv"])
    assert again.output == listed.output  # the same seed gives the same cases
    res = runner.invoke(app, ["table", "settlement", "--percentiles", "5", "50", "95", str(study)])
    assert res.exit_code == 0, res.output
    assert "guerin P50 [mm]" in res.output and "Differential settlement" in res.output
    csv = runner.invoke(app, ["table", "settlement", "--percentiles", "5", "50", "95", str(study),
                              "--table", "neighbours", "--format", "csv"])
    rows = [r.split(",") for r in csv.output.strip().splitlines()]
    assert rows[0][:3] == ["sleeper", "next", "side"]
    vals = np.array([[float(v) if v else np.nan for v in r[3:6]] for r in rows[1:]])
    ok = np.isfinite(vals).all(axis=1)
    assert ok.sum() >= 4 and np.all(np.diff(vals[ok], axis=1) >= 0)  # P5 <= P50 <= P95


@pytest.mark.parametrize(("field", "path", "message"), [
    ({"samples": 2, "cov": 0.3, "correlation_length": "3 m"}, "track.pads", "its path is track.trackbed"),
    ({"samples": 2, "cov": -0.3, "correlation_length": "3 m"}, "track.trackbed", "cov"),
    ({"samples": 2, "cov": 0.3, "correlation_length": "3 kg"}, "track.trackbed", "correlation_length"),
])
def test_bad_field_exits_2_naming_the_axis(tmp_path, field, path, message):
    sweep, _ = _sweep(tmp_path, field, path)
    res = runner.invoke(app, ["sweep", str(sweep), "--list"])
    assert res.exit_code == 2 and "axes[0]" in res.output and message in res.output, res.output
