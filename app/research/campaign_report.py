"""`summary.md` and the plots of a campaign, from its rows.

Per controller: mean and 95 % CI of each metric over the runs that finished
(`ok`), the count of safe stops, and, against a reference controller, the
paired differences over the draws both ran (every controller meets the same
draws, so a paired CI is the fair comparison).
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from app.research.runs import METRIC_NAMES
from app.research.stats import MeanCI, mean_ci, wilson

DRAW_COLUMNS = ("faults", "payload_pct", "com_offset_mm", "leg_noise_counts", "disturbance",
                "seed", "preset", "overrides")


def by_controller(rows: list[dict]) -> dict[str, list[dict]]:
    out = defaultdict(list)
    for r in rows:
        out[r["controller"]].append(r)
    return dict(out)


def _draw_key(r: dict) -> tuple:
    return tuple(r[c] for c in DRAW_COLUMNS)


def paired(rows: list[dict], reference: str, other: str, metric: str) -> MeanCI:
    """CI of metric(reference) - metric(other) over the draws both finished."""
    ref = {_draw_key(r): r[metric] for r in rows if r["controller"] == reference
           and r["outcome"] == "ok"}
    diffs = [ref[_draw_key(r)] - r[metric] for r in rows if r["controller"] == other
             and r["outcome"] == "ok" and _draw_key(r) in ref]
    return mean_ci(diffs)


def summary_markdown(name: str, rows: list[dict], total: int,
                     reference: str = "proposed") -> str:
    groups = by_controller(rows)
    lines = [f"# Campaign `{name}`: {len(rows)} of {total} runs", "",
             "Mean and 95 % confidence interval (Student's t) over the runs that finished; "
             "safe stops are counted, not averaged.", ""]
    lines += ["## Safe stops", "", "| controller | runs | safe stops | rate [95 % CI, Wilson] |",
              "|---|---|---|---|"]
    for c, rs in groups.items():
        stops = sum(r["outcome"] != "ok" for r in rs)
        p, lo, hi = wilson(stops, len(rs))
        lines.append(f"| {c} | {len(rs)} | {stops} | {p:.3f} [{lo:.3f}, {hi:.3f}] |")
    lines.append("")
    for metric in METRIC_NAMES:
        lines += [f"## {metric}", "", "| controller | runs | safe stops | mean [95 % CI] |",
                  "|---|---|---|---|"]
        for c, rs in groups.items():
            ok = [r[metric] for r in rs if r["outcome"] == "ok"]
            stops = sum(r["outcome"] != "ok" for r in rs)
            lines.append(f"| {c} | {len(rs)} | {stops} | {mean_ci(ok).text()} |")
        lines.append("")
    if reference in groups and len(groups) > 1:
        lines += [f"## Paired differences: {reference} minus each other controller", "",
                  "Over the draws both finished; negative = lower for "
                  f"{reference}. * marks a CI that excludes 0.", "",
                  "| metric | " + " | ".join(c for c in groups if c != reference) + " |",
                  "|---|" + "---|" * (len(groups) - 1)]
        for metric in METRIC_NAMES:
            cells = []
            for c in groups:
                if c == reference:
                    continue
                ci = paired(rows, reference, c, metric)
                cells.append(ci.text() + (" *" if ci.excludes_zero() else ""))
            lines.append(f"| {metric} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def plot_boxes(path: Path, rows: list[dict]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = by_controller(rows)
    n = len(METRIC_NAMES)
    cols = 4
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4 * cols, 3 * ((n + 3) // 4)))
    for ax, metric in zip(axes.flat, METRIC_NAMES):
        data = [[v for v in (r[metric] for r in rs if r["outcome"] == "ok") if np.isfinite(v)]
                for rs in groups.values()]
        ax.boxplot([d if d else [np.nan] for d in data], tick_labels=list(groups))
        ax.set_title(metric, fontsize=9)
        ax.tick_params(axis="x", labelrotation=30, labelsize=7)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _bins(values: np.ndarray, n: int = 5) -> tuple[np.ndarray, list[str]]:
    levels = np.unique(values[np.isfinite(values)])
    if len(levels) <= n:
        idx = np.searchsorted(levels, values)
        return idx, [f"{v:.3g}" for v in levels]
    edges = np.linspace(levels[0], levels[-1], n + 1)
    idx = np.clip(np.digitize(values, edges[1:-1]), 0, n - 1)
    return idx, [f"{(a + b) / 2:.3g}" for a, b in zip(edges[:-1], edges[1:])]


def plot_heatmap(path: Path, rows: list[dict], metric: str, x: str, y: str,
                 controller: str | None = None) -> Path:
    """Mean `metric` over bins of factors x and y (one controller: the first, by default)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    controller = controller or rows[0]["controller"]
    rs = [r for r in rows if r["controller"] == controller and r["outcome"] == "ok"]
    xs = np.array([float(r[x]) for r in rs])
    ys = np.array([float(r[y]) for r in rs])
    vs = np.array([float(r[metric]) for r in rs])
    ix, xl = _bins(xs)
    iy, yl = _bins(ys)
    grid = np.full((len(yl), len(xl)), np.nan)
    for j in range(len(yl)):
        for i in range(len(xl)):
            m = (ix == i) & (iy == j) & np.isfinite(vs)
            if m.any():
                grid[j, i] = vs[m].mean()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(xl)), xl)
    ax.set_yticks(range(len(yl)), yl)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"{metric}, {controller} (mean per cell)")
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
