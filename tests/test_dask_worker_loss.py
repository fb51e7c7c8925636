"""A sweep on a dask cluster of separate worker processes survives losing one (issue 15).

One of the two workers of a LocalCluster is SIGKILLed while it runs a case: the scheduler
gives its cases to the other worker (and to the one its nanny starts again), the sweep
completes with every case once, and the study is bit-identical to the same sweep with -j 1.
"""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest
import yaml
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.cli import app
from vtirun.io import study
from vtirun.sweep.execute import cases_of, load_sweep, run_sweep

distributed = pytest.importorskip("distributed")
N_CASES = 8


def _executing(dask_worker) -> int:
    return len(dask_worker.state.executing)


def _kill_a_busy_worker(client, out, killed: dict, stop: threading.Event):
    """Once a case is committed to ``out``, SIGKILL the process of a worker while it runs one."""
    pids = client.run(os.getpid)  # worker address -> pid
    deadline = time.monotonic() + 120
    while not stop.is_set() and time.monotonic() < deadline:
        try:
            done = len(study.read_cases(out).done()) if out.exists() else 0
        except Exception:  # noqa: BLE001 - the study is created by the sweep: not there yet
            done = 0
        busy = [w for w, n in client.run(_executing).items() if n and w in pids]
        if 1 <= done < N_CASES and busy:
            killed.update(worker=busy[0], pid=pids[busy[0]], done_before=done)
            os.kill(pids[busy[0]], signal.SIGKILL)
            return
        time.sleep(0.02)


def test_a_worker_killed_mid_sweep(tmp_path):
    # the fine step throughout: a case must last long enough for a worker to be caught running it
    base = plain_line(**{"solver.distance": 2.5, "track.sleepers.count": 24, "vehicle.start": 5.0,
                         "solver.coarse_time_step": "none"})
    axes = [{"path": "track.pads.vertical_stiffness", "values": [f"{60 + 20 * k} kN/mm" for k in range(N_CASES)]}]
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump({"name": "worker loss", "scenario": base, "axes": axes}, sort_keys=False))
    ls = load_sweep(path)
    cs = cases_of(ls)
    assert run_sweep(ls, cs, tmp_path / "j1.h5", jobs=1).ran == N_CASES
    out = tmp_path / "dask.h5"
    killed: dict = {}
    stop = threading.Event()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        killer = threading.Thread(target=_kill_a_busy_worker, args=(client, out, killed, stop), daemon=True)
        killer.start()
        try:
            report = run_sweep(ls, cs, out, backend="dask", scheduler=cluster.scheduler_address)
        finally:
            stop.set()
            killer.join(timeout=30)
        assert killed, "no worker was killed mid-sweep"
        assert killed["pid"] not in client.run(os.getpid).values()  # that process is gone
    assert report.ran == N_CASES and not report.failed, report
    t = study.read_cases(out)
    assert sorted(t.ids) == sorted({c.id for c in cs}) and len(t.ids) == N_CASES and len(t.done()) == N_CASES
    res = CliRunner().invoke(app, ["compare", str(out), str(tmp_path / "j1.h5"), "--rtol", "0", "--atol", "0"])
    assert res.exit_code == 0, res.output
