"""Plots of an optimisation: objective history, Pareto front, parameter importance (PNG).

Plain arrays in, a labelled PNG out, as :mod:`vtirun.post.plots` (whose writer they use)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vtirun.post.plots import _save, plt


def history(trial: np.ndarray, value: np.ndarray, feasible: np.ndarray, best_so_far: np.ndarray, ylabel: str,
            title: str, path: Path) -> Path:
    """Each trial's objective (feasible filled, infeasible hollow) and the best so far."""
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(trial[feasible], value[feasible], "o", ms=4, label="feasible trial")
    if (~feasible).any():
        ax.plot(trial[~feasible], value[~feasible], "o", ms=4, mfc="none", color="grey", label="infeasible trial")
    ax.step(trial, best_so_far, where="post", color="C3", label="best feasible so far")
    ax.set_xlabel("trial")
    ax.set_ylabel(ylabel)
    return _save(fig, ax, path, title)


def pareto(x: np.ndarray, y: np.ndarray, front: np.ndarray, xlabel: str, ylabel: str, title: str,
           path: Path) -> Path:
    """Two objectives of every feasible trial, the non-dominated ones joined."""
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(x, y, "o", ms=4, color="grey", alpha=0.6, label="trial")
    order = np.argsort(x[front])
    ax.plot(x[front][order], y[front][order], "o-", color="C3", ms=5, label="Pareto front")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return _save(fig, ax, path, title)


def importance(names: list[str], values: np.ndarray, method: str, title: str, path: Path) -> Path:
    """A bar per design variable."""
    fig, ax = plt.subplots(figsize=(6, 1.2 + 0.5 * len(names)))
    ax.barh(names, np.nan_to_num(values), color="C0")
    ax.set_xlabel(f"importance ({method})")
    ax.set_ylabel("design variable")
    return _save(fig, ax, path, title)
