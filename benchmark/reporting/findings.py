"""The ablation rounds' pre-registered comparisons, read against the stored runs.

Each round of ``ablations.yaml`` fixed, before it ran, which difference it would read and
what that difference would mean where its interval lies (the experiment's ``findings``).
This module recomputes each difference from the per-run scores of the ablation report (a
Welch 95 % interval of the difference of seed means) and states the outcome in the round's
own terms: "holds" when the interval lies where the round expected it (above 0, below 0,
or spanning 0), "opposite" when it lies on the other side, "not separated" when it
contains 0 (and "separated" when a reading needed it to and it does not). Nothing is
chosen after the fact: the reading text and the side are the round's, the numbers are
whatever the runs now say, so a finding moves (or stops holding) as seeds are added.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import pandas as pd

from benchmark.experiments.configs import Experiment, Finding, load_experiment
from benchmark.reporting.ablations import per_seed, welch_interval
from benchmark.reporting.results import display_name
from benchmark.reporting.stats import FINAL_WINDOW
from benchmark.reporting.tables import to_markdown

SECTION_KEY = "ablation findings"
"""The marked section of REPORT.md that holds the findings (refreshed on its own by
``bench report --only ablations``)."""
HOLDS, OPPOSITE, NOT_SEPARATED, NOT_READ = "holds", "opposite", "not separated", "not read"
SEPARATED = "separated"
"""The outcome of a finding that needs its interval to span 0 when it does not."""


def outcome(low: float, high: float, expect: str) -> str:
    """Where the interval ``[low, high]`` lies against 0, in a finding's terms."""
    if math.isnan(low) or math.isnan(high):
        return NOT_READ
    above, below = low > 0, high < 0
    if expect == "spans":
        return SEPARATED if above or below else HOLDS
    if (above and expect == "above") or (below and expect == "below"):
        return HOLDS
    if above or below:
        return OPPOSITE
    return NOT_SEPARATED


def _seed_values(scores: pd.DataFrame, finding: Finding, variant: str) -> pd.Series:
    runs = scores[(scores["variant"] == variant) & (scores["algo"] == finding.algorithm)]
    opponent = None if finding.opponent == "all" else finding.opponent
    return per_seed(runs, opponent, finding.metric)


def _percent(values: pd.Series) -> str:
    return f"{100 * values.mean():.0f}" if len(values) else "–"


def findings_table(scores: pd.DataFrame, findings: Sequence[Finding]) -> pd.DataFrame:
    """One row per finding: both sides' seed means, the difference with its Welch 95 %
    interval (only with 2 seeds or more on each side), and the outcome."""
    rows = []
    for finding in findings:
        ours = _seed_values(scores, finding, finding.variant)
        theirs = _seed_values(scores, finding, finding.against)
        if len(ours) >= 2 and len(theirs) >= 2:
            difference, low, high = welch_interval(ours.to_list(), theirs.to_list())
            delta = f"{100 * difference:+.0f} [{100 * low:+.0f}, {100 * high:+.0f}]"
        else:
            low = high = math.nan
            delta = "– (needs 2+ seeds each)"
        result = outcome(low, high, finding.expect)
        rows.append({
            "round": ", ".join(str(r) for r in finding.rounds),
            "algorithm": display_name(finding.algorithm),
            "measure": f"{finding.metric} % vs {finding.opponent}",
            "variant": f"`{finding.variant}` ({_percent(ours)} %, {len(ours)} seeds)",
            "against": f"`{finding.against}` ({_percent(theirs)} %, {len(theirs)} seeds)",
            "Δ (Welch 95 %)": delta,
            "expected": "spans 0" if finding.expect == "spans" else f"{finding.expect} 0",
            "outcome": result,
            "reading when it holds": finding.reading,
        })
    return pd.DataFrame(rows)


def findings_body(scores: pd.DataFrame, findings: Sequence[Finding]) -> list[str]:
    """The lines of the findings section: what it is, then the table (or why there is
    none)."""
    lines = ["### What the ablation rounds found about these learners", "",
             "Each row is a comparison an ablation round fixed, with where it needed the "
             "interval and what that would mean, before the round ran (`findings` in "
             "`paper_configs/experiments/ablations.yaml`; the rounds themselves are in "
             "[ablations.md](ablations.md) and docs/reading.md §9). Δ is the variant's seed "
             "mean minus the other's, each seed scored over its last "
             f"{FINAL_WINDOW:.0%} of checkpoints as in ablations.md, with a Welch 95 % "
             "interval recomputed from the stored runs at every report. Outcome: \"holds\" "
             "when the interval lies where the round expected it, \"opposite\" when on the "
             "other side of 0, \"not separated\" when it contains 0 (\"separated\" when a "
             "round needed it to and it does not), \"not read\" while a side has fewer "
             "than 2 seeds. These runs train under the ablation profile, not the "
             "figures' profile.", ""]
    if not findings:
        return lines + ["No findings are fixed yet.", ""]
    if scores.empty:
        return lines + ["Not read: no ablation runs are stored.", ""]
    return lines + [to_markdown(findings_table(scores, findings)), ""]


def findings_section(scores: pd.DataFrame, experiment: str = "ablations") -> str:
    """The findings section's body for ``experiment``'s findings, read on its runs'
    per-run ``scores`` (:func:`.ablations.run_scores`)."""
    config = load_experiment(experiment)
    assert isinstance(config, Experiment)
    return "\n".join(findings_body(scores, config.findings))


__all__ = ["SECTION_KEY", "findings_body", "findings_section", "findings_table", "outcome"]
