"""Figures of `reproduce`: Figure 5 and plots like the thesis's Figures 8-11 (PNG, Agg)."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np

from app.haptics.tracking import AXES, TrackingResult

_UNITS = ("m", "m", "m", "rad", "rad", "rad")


def _pyplot() -> ModuleType:
    """matplotlib.pyplot on the file-only Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_fig5(path: Path, t: np.ndarray, series: dict, starts: tuple[float, ...],
              t_max: float = 2.0) -> None:
    """Figure 5: s(t) of each law, one panel per start."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(starts), figsize=(11, 4))
    m = t <= t_max
    for j, (ax, s0) in enumerate(zip(axes, starts)):
        for law, s in series.items():
            ax.plot(t[m], s[m, j], label=law)
        ax.set_title(f"{'ab'[j]}) s(0) = {s0:g}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("s")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _decimate(r: TrackingResult, step: int = 10) -> slice:
    return slice(None, None, step)


def plot_table(out: Path, table: str, results: dict[str, TrackingResult]) -> list[Path]:
    """Tracking and error per axis (Fig. 8/10), leg forces (Fig. 9/11), x3_hat vs true x3."""
    plt = _pyplot()
    paths = []
    first = next(iter(results.values()))
    k = _decimate(first)
    t = first.t[k]

    fig, axes = plt.subplots(6, 2, figsize=(13, 15), sharex=True)
    for i, axis in enumerate(AXES):
        ax_track, ax_err = axes[i]
        ax_track.plot(t, first.x_d[k, i], "k--", lw=1, label="reference")
        for name, r in results.items():
            ax_track.plot(t, r.x_true[k, i], lw=1, label=name)
            ax_err.plot(t, r.error[k, i], lw=1, label=name)
        ax_track.set_ylabel(f"{axis} ({_UNITS[i]})")
        ax_err.set_ylabel(f"error {axis} ({_UNITS[i]})")
        for ax in (ax_track, ax_err):
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    axes[-1, 1].set_xlabel("time (s)")
    fig.suptitle(f"{table}: tracking and error per axis")
    fig.tight_layout()
    paths.append(out / f"{table}_tracking.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, axes = plt.subplots(len(results), 6, figsize=(18, 3 * len(results)), sharex=True,
                             squeeze=False)
    for row, (name, r) in enumerate(results.items()):
        for leg in range(6):
            ax = axes[row, leg]
            ax.plot(t, r.tau_applied[k, leg], lw=0.8)
            ax.set_title(f"{name}: leg {leg + 1}", fontsize=9)
            ax.grid(alpha=0.3)
        axes[row, 0].set_ylabel("leg force (N)")
    for leg in range(6):
        axes[-1, leg].set_xlabel("time (s)")
    fig.tight_layout()
    paths.append(out / f"{table}_leg_forces.png")
    fig.savefig(paths[-1], dpi=80)
    plt.close(fig)

    observed = {n: r for n, r in results.items() if np.any(r.x3_hat)}
    if observed and first.has_truth:
        fig, axes = plt.subplots(6, len(observed), figsize=(5 * len(observed), 14),
                                 sharex=True, squeeze=False)
        for col, (name, r) in enumerate(observed.items()):
            x3 = r.true_lumped_disturbance()
            for i, axis in enumerate(AXES):
                ax = axes[i, col]
                ax.plot(t, x3[k, i], color="0.6", lw=1, label="true x3")
                ax.plot(t, r.x3_hat[k, i], lw=0.8, label="x3_hat")
                ax.set_ylabel(f"{axis} (per s^2)")
                ax.grid(alpha=0.3)
            axes[0, col].set_title(name)
            axes[0, col].legend(fontsize=8)
            axes[-1, col].set_xlabel("time (s)")
        fig.tight_layout()
        paths.append(out / f"{table}_observer.png")
        fig.savefig(paths[-1], dpi=80)
        plt.close(fig)
    return paths
