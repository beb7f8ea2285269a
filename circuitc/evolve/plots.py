"""Fitness curves in the style of the paper's Figs 6a-9a (matplotlib, Agg backend).

Each plot shows, per generation, the best penalty and the population's mean penalty; files
are written atomically (PNG or SVG by extension).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from circuitc import atomic


def _figure(width: float = 6.0, height: float = 4.0):
    # late: matplotlib costs start-up time and only drawing needs it
    import matplotlib

    matplotlib.use("Agg", force=False)
    # after use("Agg"), so the backend is chosen before the first figure
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    return fig, fig.add_subplot()


def _scale(ax, *series) -> None:
    """Use a log penalty axis when the curves span more than a decade (bump penalties make a
    population's mean hundreds of times its best)."""
    values = [v for ser in series for v in ser if v == v]
    if values and min(values) > 0 and max(values) / min(values) > 10:
        ax.set_yscale("log")
        ax.set_ylabel("penalty (lower is better, log scale)")


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".") or "png"
    with atomic.atomic_open(path, "wb") as handle:
        fig.savefig(handle, format=fmt, dpi=120, bbox_inches="tight")
    return path


def per_generation(log: Sequence[dict]) -> tuple[list[int], list[float], list[float]]:
    """Return (generations, best, mean) over all islands from a run's log rows."""
    gens: dict[int, list[dict]] = {}
    for row in log:
        gens.setdefault(int(row["generation"]), []).append(row)
    xs = sorted(gens)
    best = [min(float(r["best"]) for r in gens[g]) for g in xs]
    mean = []
    for g in xs:
        rows = gens[g]
        total = sum(float(r["mean"]) * int(r["size"]) for r in rows)
        mean.append(total / sum(int(r["size"]) for r in rows))
    return xs, best, mean


def _generation_axis(ax) -> None:
    """Label the x axis as generations, with whole-number ticks only."""
    # late: matplotlib costs start-up time and only drawing needs it
    from matplotlib.ticker import MaxNLocator

    ax.set_xlabel("generation")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def fitness_curve(log: Sequence[dict], path: str | Path, title: str = "") -> Path:
    """Plot one run's best and mean penalty per generation (and each island's best, thin)."""
    fig, ax = _figure()
    xs, best, mean = per_generation(log)
    islands = sorted({int(r["island"]) for r in log})
    if len(islands) > 1:
        for i in islands:
            rows = [r for r in log if int(r["island"]) == i]
            ax.plot([int(r["generation"]) for r in rows], [float(r["best"]) for r in rows], lw=0.6, alpha=0.5,
                    label=f"island {i} best")
    ax.plot(xs, mean, "--", color="tab:gray", label="population mean")
    ax.plot(xs, best, "-", color="black", lw=1.8, label="best")
    _generation_axis(ax)
    ax.set_ylabel("penalty (lower is better)")
    _scale(ax, best, mean)
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def experiment_curve(generations: Sequence[int], best: Sequence[float] | np.ndarray,
                     mean: Sequence[float] | np.ndarray, path: str | Path,
                     title: str = "", runs: int | None = None) -> Path:
    """Plot the best and mean penalty per generation averaged over runs (the paper's Fig. 6a)."""
    fig, ax = _figure()
    ax.plot(generations, mean, "--", color="tab:gray", label="population mean")
    ax.plot(generations, best, "-", color="black", lw=1.8, label="best")
    _generation_axis(ax)
    ax.set_ylabel("penalty (lower is better)")
    _scale(ax, best, mean)
    ax.set_title(title + (f" (mean of {runs} runs)" if runs else ""))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)
