"""Fuzzing `vtirun simulate` (issue 12): a short plain-line run with its physical values
replaced by extremes either runs to a finite result (exit 0), fails numerically with
one message (exit 1), or is refused as bad input (exit 2) — never a traceback, never a
file holding NaN or inf, never a file left behind by a failure.

The run's length (speed, time step, distance) is not mutated here: those decide how
long a run takes, and the input fuzz test (test_fuzz.py) covers them through
`vtirun validate`. Every example runs a few hundred steps in this process, so the
compiled step loop is loaded once.
"""

import math
import signal

import h5py
import numpy as np
import pytest
import yaml
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.cli import app

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

runner = CliRunner()

#: dotted path -> SI unit of the value, for the values a user sets in a scenario
FIELDS = {
    "track.pads.vertical_stiffness": "N/m", "track.pads.damping.viscous": "N*s/m",
    "track.trackbed.both.stiffness": "N/m", "track.trackbed.both.damping.viscous": "N*s/m",
    "track.sleepers.mass": "kg", "track.sleepers.length": "m", "track.sleepers.spacing": "m",
    "vehicle.axle_load": "N", "vehicle.wheelsets.0.mass": "kg", "vehicle.wheel_radius": "m",
    "solver.gamma": "", "solver.beta": "", "solver.tolerance": "", "solver.max_iterations": "",
    "contact.young": "Pa", "contact.poisson": "",
}
EXTREMES = [0, -1, 1e-300, 1e-12, 1e12, 1e300, 1e308, "nan", "inf", "-inf", "1e400", True, "", [1, 2], {"a": 1}]


def base() -> dict:
    doc = plain_line(**{"solver.distance": 0.1, "track.sleepers.count": 16, "vehicle.start": 3.0})
    doc["output"] = {"histories": False}
    doc["solver"]["allow_conditionally_stable"] = True  # let unstable Newmark values reach the step loop
    return doc


def nominal(path: str) -> float:
    node = base()
    for key in path.split("."):
        node = node[int(key)] if isinstance(node, list) else node.get(key, {})
    return node if isinstance(node, (int, float)) and not isinstance(node, bool) else 1.0


def _set(doc: dict, path: str, value):
    node = doc
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if isinstance(node, list) else node.setdefault(key, {})
    node[keys[-1]] = value


values = st.one_of(st.sampled_from(EXTREMES), st.floats(-8, 8).map(lambda e: 10.0 ** e),
                   st.floats(allow_nan=True, allow_infinity=True))
mutation = st.tuples(st.sampled_from(sorted(FIELDS)), st.one_of(values, st.floats(1e-6, 1e6)),
                     st.booleans())


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


def check(tmp_path, doc: dict) -> int:
    """Run ``doc`` through the CLI and check the contract; returns the exit code."""
    scen, out = tmp_path / "s.yaml", tmp_path / "run.h5"
    out.unlink(missing_ok=True)
    scen.write_text(yaml.safe_dump(doc, sort_keys=False))
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)  # a hang guard, not a timing assertion
    try:
        res = runner.invoke(app, ["simulate", str(scen), "-o", str(out), "-q"])
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    if isinstance(res.exception, Hang):
        pytest.fail(f"hang: {yaml.safe_dump(doc)}")
    assert res.exit_code in (0, 1, 2), (res.exit_code, res.output, res.exception)
    assert res.exception is None or isinstance(res.exception, SystemExit), (res.exception, res.output)
    assert "Traceback" not in res.output
    leftovers = [p for p in tmp_path.iterdir() if p.name.startswith(".run.h5")]
    assert not leftovers, leftovers
    if res.exit_code == 0:
        with h5py.File(out) as f:
            bad = []
            f.visititems(lambda name, ds: bad.append(name) if isinstance(ds, h5py.Dataset) and ds.dtype.kind == "f"
                         and not np.all(np.isfinite(ds[()])) and not name.endswith(("first_closure_time",))
                         else None)
        assert not bad, f"exit 0 with non-finite {bad} for {yaml.safe_dump(doc)}"
    else:
        assert not out.exists()
        assert res.output.strip() and len(res.output.strip().splitlines()) <= 20
    return res.exit_code


def test_the_unmutated_base_runs(tmp_path):
    assert check(tmp_path, base()) == 0


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(st.lists(mutation, min_size=1, max_size=2))
def test_mutated_runs_keep_the_contract(tmp_path_factory, muts):
    doc = base()
    for path, value, scaled in muts:
        if scaled and isinstance(value, float) and math.isfinite(value) and value > 0:
            value = nominal(path) * value  # a plausible-looking value off by a factor
        _set(doc, path, value)
    hypothesis.event(f"exit {check(tmp_path_factory.mktemp('fuzz'), doc)}")


@pytest.mark.slow
@settings(max_examples=1000, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(mutation, min_size=1, max_size=3))
def test_mutated_runs_keep_the_contract_long(tmp_path_factory, muts):
    test_mutated_runs_keep_the_contract.hypothesis.inner_test(tmp_path_factory, muts)
