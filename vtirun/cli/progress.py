"""Progress on the terminal that tells the truth: it counts the work actually done (time
steps of the running cases, blocks of the settlement loop), names the phase it is in
("building the model", "stepping", "writing"), and estimates the time left from the rate
of that work only, measured from the phase's first report — not from the start-up (model
building, compiling the step loop), which would make the first estimate too long and
every estimate after a burst too short.

:class:`Eta` is the estimate (a clock is injected, so it is tested without waiting);
:class:`Bar` shows it with rich on stderr when stderr is a terminal, and nothing else.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import Any, Callable


class Eta:
    """The time left in a phase of ``total`` units of work, from the rate since the
    phase's first report: None until a second report shows work done after it."""

    def __init__(self, total: float, clock: Callable[[], float] = time.monotonic):
        self.total, self.clock = float(total), clock
        self.first: tuple[float, float] | None = None
        self.last: tuple[float, float] | None = None

    def update(self, done: float) -> None:
        now = (self.clock(), float(done))
        if self.first is None:
            self.first = now
        self.last = now

    def remaining(self) -> float | None:
        """Seconds left [s], or None while the rate is unknown."""
        if self.first is None or self.last is None:
            return None
        (t0, d0), (t1, d1) = self.first, self.last
        if d1 >= self.total:
            return 0.0
        if d1 <= d0 or t1 <= t0:
            return None
        return (self.total - d1) * (t1 - t0) / (d1 - d0)


def clock_text(seconds: float | None) -> str:
    """'1:02:03', '4:05', or '-:--' when unknown."""
    if seconds is None:
        return "-:--"
    s = int(round(seconds))
    h, m = divmod(s, 3600)
    return f"{h}:{m // 60:02d}:{m % 60:02d}" if h else f"{m // 60}:{m % 60:02d}"


class Bar:
    """One progress line on stderr (if it is a terminal and not ``quiet``): the phase,
    a bar of the work done, the count, the time elapsed and the time left.

    ``phase(name)`` starts an indeterminate phase; ``phase(name, total, unit)`` one of
    ``total`` units; ``update(done)`` reports the work done in it; ``note(text)`` changes
    the text after the phase name (e.g. "2 cases running"). Safe to call from another
    thread (a sweep's listener)."""

    def __init__(self, quiet: bool = False, clock: Callable[[], float] = time.monotonic):
        self.enabled = not quiet and sys.stderr.isatty()
        self.clock = clock
        #: (phase name, start time) of every phase, for :meth:`durations`
        self.started: list[tuple[str, float]] = []
        self._lock = threading.Lock()
        self._eta: Eta | None = None
        self._name, self._unit, self._note = "", "", ""
        self._then: float | None = 0.0
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> Bar:
        if self.enabled:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self._progress = Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[count]}"),
                                      TimeElapsedColumn(), TextColumn("left {task.fields[left]}"), transient=True)
            self._progress.__enter__()
            self._task = self._progress.add_task("", total=None, count="", left="-:--")
        return self

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.__exit__(*exc)

    def phase(self, name: str, total: float | None = None, unit: str = "", then: float | None = 0.0) -> None:
        """Start a phase; ``then`` [s]: the time the work after this phase will take,
        added to its time left (None: unknown, so the time left is too)."""
        with self._lock:
            self.started.append((name, self.clock()))
            self._name, self._unit, self._note, self._then = name, unit, "", then
            self._eta = Eta(total) if total else None
            self._show(0.0)

    def durations(self) -> list[tuple[str, float]]:
        """(phase, seconds) of the phases so far, the last one up to now."""
        ends = [t for _, t in self.started[1:]] + [self.clock()]
        return [(name, end - start) for (name, start), end in zip(self.started, ends)]

    def retotal(self, total: float) -> None:
        """The work of the current phase, once better known (a sweep's cases report theirs)."""
        with self._lock:
            if self._eta is not None:
                self._eta.total = float(total)

    def note(self, text: str) -> None:
        with self._lock:
            self._note = text
            self._show(None)

    def update(self, done: float) -> None:
        with self._lock:
            if self._eta is not None:
                self._eta.update(done)
            self._show(done)

    def _show(self, done: float | None) -> None:
        if self._progress is None:
            return
        eta = self._eta
        fields: dict[str, Any] = {"description": f"{self._name}{': ' + self._note if self._note else ''}"}
        if eta is None:
            fields.update(total=None, count="", left="-:--")
        else:
            count = f"{done:,.0f} of {eta.total:,.0f} {self._unit}".strip() if done is not None else None
            left = eta.remaining()
            fields.update(total=eta.total, left=clock_text(None if left is None or self._then is None else
                                                           left + self._then))
            if done is not None:
                fields.update(completed=done, count=count)
        self._progress.update(self._task, **fields)


def step_progress(bar: Bar, prefix: str = "", then: float | None = 0.0) -> Callable[[int, int], None]:
    """The progress callback of a run (done, total in time steps) for ``bar``: the
    "stepping" phase from the first report on (the start-up before it is a phase of
    its own), then "post-processing" once the last step is done; ``then`` as for
    :meth:`Bar.phase`."""
    started = False

    def report(done: int, total: int) -> None:
        nonlocal started
        if not started:
            bar.phase(f"{prefix}stepping", total, "steps", then)
            started = True
        bar.update(done)
        if done >= total:
            bar.phase(f"{prefix}post-processing")

    return report


def blocks_left(passes: float, target: float, last_block: float, growth: float) -> int:
    """About how many more blocks the settlement loop runs from ``passes`` to ``target``
    when each block is ``growth`` times the last (``last_block`` passes): a lower bound,
    as the loop shortens a block whose settlement increment would be too large."""
    import math

    left = target - passes
    if left <= 0:
        return 0
    if last_block <= 0:
        return 1
    if growth <= 1 + 1e-9:
        return math.ceil(left / last_block - 1e-9)
    return max(1, math.ceil(math.log(1 + left * (growth - 1) / (last_block * growth)) / math.log(growth) - 1e-9))


class SettleProgress:
    """The settlement loop on a :class:`Bar`: each block is one VTI run, shown by its
    steps; the time left is that run's plus the blocks still to come (:func:`blocks_left`)
    at the mean time of a block so far (unknown until the first block ends)."""

    def __init__(self, bar: Bar, growth: float, clock: Callable[[], float] = time.monotonic):
        self.bar, self.growth, self.clock = bar, growth, clock
        self.block, self.passes, self.start = 1, 0.0, clock()
        self.more: int | None = None
        self.then: float | None = None
        self._start_block()

    def _start_block(self) -> None:
        of = f" of about {self.block + self.more - 1}" if self.more is not None else ""
        label = f"block {self.block}{of}: "
        self._report = step_progress(self.bar, label, self.then)
        self.bar.phase(f"{label}starting the VTI run")

    def steps(self, done: int, total: int) -> None:
        self._report(done, total)

    def block_done(self, passes: float, target: float) -> None:
        per_block = (self.clock() - self.start) / self.block
        self.more = blocks_left(passes, target, passes - self.passes, self.growth)
        self.then = max(self.more - 1, 0) * per_block
        self.block, self.passes = self.block + 1, passes
        if self.more:
            self._start_block()


def estimated_steps(sc) -> float | None:
    """The time steps of a scenario's run, from its solver block: its duration, or its
    distance at the vehicle's (or the travelling load's) speed; None if neither tells."""
    sv = sc.solver
    if sv.duration is not None:
        return sv.duration / sv.time_step
    speed = sc.vehicle.speed if sc.vehicle is not None else getattr(sc.load, "speed", 0.0)
    return sv.distance / (speed * sv.time_step) if sv.distance and speed else None


class SweepProgress:
    """A sweep on a :class:`Bar`, counted in time steps: those of the finished cases
    and of the running ones (read from the files they write, vtirun.io.progress_files,
    every ``poll`` seconds by a thread of this process), out of the steps of all cases
    (each case's own count once it reports, estimated from its scenario before)."""

    def __init__(self, bar: Bar, estimates: dict[str, float | None], folder: str, poll: float = 0.5,
                 name: str = "sweep"):
        known = [v for v in estimates.values() if v]
        mean = sum(known) / len(known) if known else 1.0
        self.bar, self.folder, self.poll = bar, folder, poll
        self.estimates = {k: v or mean for k, v in estimates.items()}
        self.mean, self.n_cases = mean, len(estimates)
        self.resumed, self.finished, self.started, self._first = 0, 0, False, True
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self.name = name  # the phase's name: a sweep, an optimisation
        bar.phase(f"{name}: starting the workers", self._total(), "steps")

    def __enter__(self) -> SweepProgress:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    def _total(self, reported: dict[str, tuple[int, int]] | None = None) -> float:
        reported = reported or {}
        return sum(reported[k][1] if k in reported else v for k, v in self.estimates.items())

    def cases_done(self, done: int, total: int) -> None:
        """run_sweep's progress: ``done`` of ``total`` cases finished (with those of an
        earlier run, which are counted at the mean steps of a case)."""
        if self._first:  # run_sweep reports the cases already done before it runs any
            self.resumed, self._first = done, False
        else:
            self.finished = done - self.resumed
        self.update()

    def update(self) -> None:
        from vtirun.io.progress_files import read_all

        reported = read_all(self.folder)
        total = self._total(reported)
        done = self.resumed * self.mean + sum(min(d, t) for d, t in reported.values())
        running = sum(1 for d, t in reported.values() if d < t)
        if reported and not self.started:  # the rate is measured from the first steps on
            self.bar.phase(self.name, total, "steps")
            self.started = True
        self.bar.retotal(total)
        self.bar.note(f"{self.resumed + self.finished} of {self.n_cases} cases done, {running} running")
        self.bar.update(done)

    def _watch(self) -> None:
        while not self._stop.wait(self.poll):
            self.update()
