"""The tetherfly benchmark protocol: fixed scenario suites on held-out seeds, reward-free
metrics, statistics with intervals, ``evaluate`` and ``compare``.

- :mod:`.suites`: the scenario suites (``SUITES``) and the protocol version;
- :mod:`.seeds`: the held-out evaluation seeds and the training seeds' check;
- :mod:`.metrics`: the metrics, the core's flight metrics of each episode (``episode_row``),
  ``METRICS``, how each is aggregated, and ``EpisodeLog``, what the figures draw;
- :mod:`.stats`: success with Wilson intervals, IQMs with stratified bootstrap intervals,
  probabilities of improvement and performance profiles (rliable);
- :mod:`.policies` and :mod:`.sb3_models`: the policies it runs (``load_policy``);
- :mod:`.rollout`: one native batch per scenario group, ``evaluate`` and ``compare``;
- :mod:`.provenance`: versions and commit; :mod:`.report`: tables, JSON and CSV;
  :mod:`.plots`: the flights and the performance profiles.

The definitions, the rules and the seed ranges are in ``docs/benchmark.md``.

>>> from tetherfly.benchmark import evaluate
>>> results = evaluate("reference", suite="paper")  # doctest: +SKIP
>>> results["total"]["success_rate"]  # doctest: +SKIP
1.0
"""

from __future__ import annotations

from tetherfly.benchmark.metrics import (
    LANDING_METRICS,
    METRICS,
    METRICS_BY_KEY,
    EpisodeLog,
    Metric,
    episode_row,
)
from tetherfly.benchmark.plots import plot_comparison, plot_profiles, policy_colors
from tetherfly.benchmark.policies import (
    LoadedPolicy,
    check_actions,
    check_spaces,
    load_policy,
    make_policy,
    policy_entries,
)
from tetherfly.benchmark.provenance import provenance_record
from tetherfly.benchmark.report import (
    IMPROVEMENT_METRICS,
    LANDING_TABLE_METRICS,
    README_METRICS,
    TABLE_METRICS,
    format_cell,
    format_comparison,
    format_interval,
    format_table,
    readme_table,
    table_rows,
    write_results,
)
from tetherfly.benchmark.rollout import compare, evaluate, run_config, run_group
from tetherfly.benchmark.sb3_models import find_vecnormalize
from tetherfly.benchmark.seeds import HELD_OUT_SEED_START, check_training_seeds, is_held_out
from tetherfly.benchmark.stats import (
    DEFAULT_REPS,
    improvement_over,
    iqm_interval,
    performance_profile,
    probability_of_improvement,
    summarize,
    wilson_interval,
)
from tetherfly.benchmark.suites import (
    METRICS_VERSION,
    PROTOCOL_SEMVER,
    README_SUITES,
    SUITE_TASKS,
    SUITES,
    TASKS,
    get_suite,
    model_version,
    protocol_version,
)
from tetherfly.policy import BatchPolicy

__all__ = [
    "DEFAULT_REPS",
    "HELD_OUT_SEED_START",
    "IMPROVEMENT_METRICS",
    "LANDING_METRICS",
    "LANDING_TABLE_METRICS",
    "METRICS",
    "METRICS_BY_KEY",
    "METRICS_VERSION",
    "PROTOCOL_SEMVER",
    "README_METRICS",
    "README_SUITES",
    "SUITES",
    "SUITE_TASKS",
    "TABLE_METRICS",
    "TASKS",
    "BatchPolicy",
    "EpisodeLog",
    "LoadedPolicy",
    "Metric",
    "check_actions",
    "check_spaces",
    "check_training_seeds",
    "compare",
    "episode_row",
    "evaluate",
    "find_vecnormalize",
    "format_cell",
    "format_comparison",
    "format_interval",
    "format_table",
    "get_suite",
    "improvement_over",
    "iqm_interval",
    "is_held_out",
    "load_policy",
    "make_policy",
    "model_version",
    "performance_profile",
    "plot_comparison",
    "plot_profiles",
    "policy_colors",
    "policy_entries",
    "probability_of_improvement",
    "protocol_version",
    "provenance_record",
    "readme_table",
    "run_config",
    "run_group",
    "summarize",
    "table_rows",
    "wilson_interval",
    "write_results",
]
