"""Outputs of a tuning study: best_gains.toml, the held-out comparison and report.md.

The held-out comparison runs the tuned gains and the thesis's `simulation` and
`experiment` presets on draws the study never saw (the spec's `held_out`),
with the same objective, and reports mean and 95 % CI per gain set, the safe
stops, and the stability analysis of each set.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from app.haptics.tracking import AXES
from app.research.campaign_file import draw_config, draws
from app.research.runs import run
from app.research.stats import mean_ci
from app.research.tuning import MAE_SCALE, score
from app.research.tuning_file import TuningSpec
from app.research.workers import Executor

if TYPE_CHECKING:  # optuna is imported where it is used: `haptic-teleop` starts faster
    import optuna

    from app.research.stability import Analysis

COMPARED_PRESETS = ("simulation", "experiment")


def best_gains_toml(spec: TuningSpec, best: dict, value: float, trials: int) -> str:
    lines = [f"# Best gains of study `{spec.name}` ({trials} trials, objective {value:.6g}).",
             "# Use as a scenario's [controller] table, or its overrides alone.",
             "[controller]", f'name = "{spec.controller}"', f'preset = "{spec.preset}"', "",
             "[controller.overrides]"]
    lines += [f"{k} = {v:.8g}" for k, v in sorted(best.items())]
    return "\n".join(lines) + "\n"


def gain_sets(spec: TuningSpec, best: dict) -> dict[str, tuple[str, tuple]]:
    """label -> (preset, overrides) of the compared sets."""
    sets = {"tuned": (spec.preset, tuple(sorted(best.items())))}
    for p in COMPARED_PRESETS:
        sets[f"preset {p}"] = (p, ())
    return sets


def held_out_rows(spec: TuningSpec, best: dict, executor: Executor) -> dict[str, list[dict]]:
    sets = gain_sets(spec, best)
    configs, labels = [], {}
    for d in draws(spec.held_out):
        for label, (preset, overrides) in sets.items():
            c = draw_config(spec.task, d, spec.controller, preset, overrides)
            configs.append(c)
            labels[c.key] = label
    out: dict[str, list[dict]] = {label: [] for label in sets}
    for config, row in executor.map_unordered(run, configs):
        out[labels[config.key]].append(row)
    return out


def stability_of(spec: TuningSpec, preset: str, overrides: tuple) -> Analysis:
    from app.control.gains import GAIN_PRESETS
    from app.devices.description import DeviceDescription
    from app.research.stability import analyze, inertia_ratios
    from app.research.tuning import PERIOD_S

    kappas = inertia_ratios(DeviceDescription.default(), spec.task.nominal,
                            spec.task.nominal_file)
    gains = GAIN_PRESETS[preset].replace(**dict(overrides))
    return analyze(spec.controller, gains, PERIOD_S, kappas)


def comparison_table(spec: TuningSpec, best: dict, rows: dict[str, list[dict]]) -> list[str]:
    sets = gain_sets(spec, best)
    lines = ["| gain set | stability (decay 1/s) | runs | safe stops | objective [95 % CI] | "
             "sum MAE mm+mrad [95 % CI] | chattering N/s | RMS leg force N |",
             "|---|---|---|---|---|---|---|---|"]
    for label, rs in rows.items():
        a = stability_of(spec, *sets[label])
        ok = [r for r in rs if r["outcome"] == "ok"]
        lines.append(
            f"| {label} | {'stable' if a.stable else 'UNSTABLE'} ({a.decay_rate_per_s:+.2f}) | "
            f"{len(rs)} | {len(rs) - len(ok)} | "
            f"{mean_ci([score(r, spec.objective) for r in rs]).text()} | "
            f"{mean_ci([sum(r[f'mae_{x}'] for x in AXES) * MAE_SCALE for r in ok]).text()} | "
            f"{mean_ci([r['chattering_n_per_s'] for r in ok]).text()} | "
            f"{mean_ci([r['rms_tau_n'] for r in ok]).text()} |")
    return lines


def _draw(r: dict) -> tuple:
    return tuple(r[c] for c in ("faults", "payload_pct", "com_offset_mm", "leg_noise_counts",
                                "disturbance", "seed"))


def paired_table(spec: TuningSpec, rows: dict[str, list[dict]]) -> list[str]:
    """Tuned minus each preset, over the held-out draws both finished (paired 95 % CI)."""
    tuned = {_draw(r): r for r in rows["tuned"] if r["outcome"] == "ok"}
    lines = ["| tuned minus | draws | objective | sum MAE mm+mrad | chattering N/s | "
             "RMS leg force N |", "|---|---|---|---|---|---|"]
    metrics = (lambda r: score(r, spec.objective),
               lambda r: sum(r[f"mae_{x}"] for x in AXES) * MAE_SCALE,
               lambda r: r["chattering_n_per_s"], lambda r: r["rms_tau_n"])
    for label, rs in rows.items():
        if label == "tuned":
            continue
        pairs = [(tuned[_draw(r)], r) for r in rs if r["outcome"] == "ok" and _draw(r) in tuned]
        cells = []
        for f in metrics:
            ci = mean_ci([f(a) - f(b) for a, b in pairs])
            cells.append(ci.text() + (" *" if ci.excludes_zero() else ""))
        lines.append(f"| {label} | {len(pairs)} | " + " | ".join(cells) + " |")
    return lines + ["", "(* the 95 % CI excludes 0; negative = lower for the tuned gains; "
                    "a preset that safe-stopped on every draw has no pairs.)"]


def plot_history(path: Path, study: optuna.Study) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [(t.number, t.value) for t in study.trials if t.value is not None]
    fig, ax = plt.subplots(figsize=(7, 4))
    if done:
        xs = [n for n, _ in done]
        ys = [v for _, v in done]
        best, b = [], float("inf")
        for y in ys:
            b = min(b, y)
            best.append(b)
        ax.plot(xs, ys, "o", ms=3, label="trial")
        ax.plot(xs, best, "-", label="best so far")
        ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective")
    ax.set_title(f"Optimization history of `{study.study_name}`")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def importances(study: optuna.Study) -> dict[str, float]:
    """Parameter importances (PED-ANOVA: no extra dependency); empty with too few trials."""
    import optuna

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if len(done) < 3 or len(study.trials[0].params) < 1:
        return {}
    try:
        return optuna.importance.get_param_importances(
            study, evaluator=optuna.importance.PedAnovaImportanceEvaluator())
    except (ValueError, RuntimeError):
        return {}


def plot_importance(path: Path, values: dict[str, float]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 0.5 + 0.4 * max(1, len(values))))
    names = list(values)[::-1]
    ax.barh(names, [values[n] for n in names])
    ax.set_xlabel("importance (PED-ANOVA, normalized)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def report_markdown(spec: TuningSpec, study: optuna.Study, best: dict, comparison: list[str],
                    imp: dict[str, float]) -> str:
    import optuna

    states = [t.state for t in study.trials]
    rejected = sum(1 for t in study.trials if str(t.user_attrs.get("outcome", "")).startswith(
        "rejected"))
    stops = sum(1 for t in study.trials if str(t.user_attrs.get("outcome", "")).startswith(
        "safe-stop"))
    lines = [f"# Tuning study `{spec.name}`: {spec.controller}", "",
             f"{len(study.trials)} trials ({states.count(optuna.trial.TrialState.COMPLETE)} "
             f"complete, {states.count(optuna.trial.TrialState.PRUNED)} pruned; {rejected} "
             f"rejected by the stability analysis, {stops} safe stops); sampler "
             f"{spec.sampler}; base preset `{spec.preset}`; {len(draws(spec.training))} "
             f"training draws of {spec.task.duration:g} s ({spec.task.kind}).", "",
             "Objective: " f"{spec.objective.mae:g} x (sum of the six MAEs, mm and mrad) + "
             f"{spec.objective.chattering:g} x chattering (N/s) + {spec.objective.effort:g} x "
             f"RMS leg force (N); a safe stop or an unstable candidate scores "
             f"{spec.objective.failure:g}.", "",
             f"Best objective {study.best_value:.6g} (trial {study.best_trial.number}):", "",
             "| gain | tuned | range | " + " | ".join(f"`{p}`" for p in COMPARED_PRESETS) + " |",
             "|---|---|---|" + "---|" * len(COMPARED_PRESETS)]
    from app.control.gains import GAIN_PRESETS

    for g in spec.space:
        lines.append(f"| {g.name} | {best[g.name]:.5g} | {g.low:g}-{g.high:g}"
                     f"{' (log)' if g.log else ''} | "
                     + " | ".join(f"{getattr(GAIN_PRESETS[p], g.name)}" for p in COMPARED_PRESETS)
                     + " |")
    lines += ["", "![optimization history](history.png)", ""]
    if imp:
        lines += ["## Parameter importance", "", "| gain | importance |", "|---|---|"]
        lines += [f"| {k} | {v:.3f} |" for k, v in imp.items()]
        lines += ["", "![parameter importance](importance.png)", ""]
    lines += [f"## Held-out draws ({len(draws(spec.held_out))}, never seen by the study)", "",
              *comparison, ""]
    return "\n".join(lines)


def write_report(spec: TuningSpec, study: optuna.Study, out: Path,
                 executor: Executor) -> dict:
    best = dict(study.best_params)
    (out / "best_gains.toml").write_text(best_gains_toml(spec, best, study.best_value,
                                                         len(study.trials)))
    plot_history(out / "history.png", study)
    imp = importances(study)
    if imp:
        plot_importance(out / "importance.png", imp)
    rows = held_out_rows(spec, best, executor)
    comparison = comparison_table(spec, best, rows) + ["", "Paired over the same draws:",
                                                       "", *paired_table(spec, rows)]
    (out / "report.md").write_text(report_markdown(spec, study, best, comparison, imp))
    return {"best": best, "held_out": rows}
