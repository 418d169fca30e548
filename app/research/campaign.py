"""Running a campaign: every run of its file, resumable, then the summary and plots.

Each run is keyed by the hash of its resolved `RunConfig`; finished runs are
stored as they come back (`ResultsStore`), so running the same command again
skips them: an interrupted campaign resumes and loses at most the runs in
flight. Outputs in the directory: results.parquet, summary.md, boxplots.png,
heatmap.png (when the file asks for one), campaign.toml (a copy of the file).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from app.research.campaign_file import CampaignSpec, expand
from app.research.campaign_report import plot_boxes, plot_heatmap, summary_markdown
from app.research.progress import ProgressBar
from app.research.results_store import ResultsStore
from app.research.runs import run
from app.research.workers import Executor


def run_campaign(spec: CampaignSpec, out: Path, executor: Executor,
                 stream: TextIO | None = None,
                 log: Callable[[str], None] = print) -> list[dict]:
    """Run what is not yet finished; write the outputs; return the rows (campaign order)."""
    out = Path(out)
    store = ResultsStore(out)
    configs = expand(spec)
    keys = [c.key for c in configs]
    finished = store.finished()
    todo = [c for c in configs if c.key not in finished]
    if len(set(keys)) != len(keys):
        log(f"campaign {spec.name}: {len(keys) - len(set(keys))} duplicate runs "
            "(identical configurations) are run once")
        seen, unique = set(), []
        for c in todo:
            if c.key not in seen:
                seen.add(c.key)
                unique.append(c)
        todo = unique
    log(f"campaign {spec.name}: {len(set(keys))} runs, {len(set(keys)) - len(todo)} already "
        f"done, {len(todo)} to run on {executor.workers} worker(s)")
    bar = ProgressBar(len(set(keys)), stream, already=len(set(keys)) - len(todo))
    try:
        for config, row in executor.map_unordered(run, todo):
            store.append(config.key, row)
            bar.advance()
    finally:
        write_outputs(spec, out, store, keys)
    return store.rows(list(dict.fromkeys(keys)))


def write_outputs(spec: CampaignSpec, out: Path, store: ResultsStore, keys: list[str]) -> None:
    unique = list(dict.fromkeys(keys))
    store.merge(unique)
    rows = store.rows(unique)
    if Path(spec.source).is_file() and Path(spec.source).resolve() != (out / "campaign.toml"
                                                                        ).resolve():
        shutil.copyfile(spec.source, out / "campaign.toml")
    (out / "summary.md").write_text(summary_markdown(spec.name, rows, len(unique)))
    if rows:
        plot_boxes(out / "boxplots.png", rows)
        if spec.heatmap is not None:
            h = spec.heatmap
            plot_heatmap(out / "heatmap.png", rows, h.metric, h.x, h.y)
