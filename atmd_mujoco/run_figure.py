"""`run`'s figure beside its summary (summary.png): the roof displacement history of every run and the profile of
peak floor displacements, one colour and line style per controller (colours.py: the recording's)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .colours import style_of
from .io import atomic_savefig
from .results import RunSummary


def write_run_figure(path: Path, runs: list[tuple[RunSummary, object]], title: str, n_floors: int) -> Path:
    """runs: (summary, Histories) pairs; the roof history at every step, the profile from each summary's
    peak_displacement_m."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    order = [s.controller for s, _ in runs]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [2.3, 1]})
    floors = np.arange(1, n_floors + 1)
    for summary, hist in runs:
        name = summary.controller
        style = style_of(name, order).mpl
        ax1.plot(hist.t, 100 * hist.disp[:, n_floors - 1], label=name, **{**style, "lw": 0.6 * style["lw"]})
        ax2.plot(100 * np.asarray(summary.response.peak_displacement_m[:n_floors]), floors, marker="o", ms=2.5,
                 label=name, **style)
    ax1.set(xlabel="time (s)", ylabel="roof displacement (cm)", title=title)
    ax1.axhline(0.0, color="k", lw=0.4)
    ax2.set(xlabel="peak floor displacement (cm)", ylabel="floor", title="peak displacement profile")
    ax2.set_yticks(floors if n_floors <= 12 else floors[::max(1, n_floors // 10)])
    ax2.set_xlim(left=0.0)
    for ax in (ax1, ax2):
        ax.grid(True, lw=0.3, alpha=0.6)
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, frameon=False)
    fig.tight_layout()
    atomic_savefig(fig, Path(path))
    plt.close(fig)
    return Path(path)
