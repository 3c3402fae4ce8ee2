"""The benchmark's statistics, as the field reports them (Agarwal et al., "Deep Reinforcement
Learning at the Edge of the Statistical Precipice", NeurIPS 2021), computed with their library,
``rliable``, on a table of episodes x metrics (whatever computed the per-episode values).

The rules (docs/benchmark.md "Statistics"):

- **success**: the share of episodes that reach the time limit, with the 95 % Wilson score
  interval (statsmodels' ``proportion_confint``) over all episodes (training runs x episodes);
- **every other metric**: the interquartile mean (rliable's ``aggregate_iqm``) over the episodes
  that *succeeded* and where the metric is defined, with a 95 % stratified bootstrap interval
  (rliable's bootstrap, percentile method): episodes of all training runs are resampled with
  replacement within each scenario (the strata), so a scenario keeps its weight; ``n`` says how
  many episodes entered. A failed episode's flight figures describe a truncated flight (a crash
  after 20 s has a small "largest drop"), so they would reward failing; its failure is the
  success column's business;
- **probability of improvement** over the reference and **performance profiles** are rank
  statistics over *all* episodes: there an episode that failed, or where the metric is
  undefined, ranks below every episode where it is defined (ties among themselves), so no
  penalty value has to be invented and a policy cannot gain by failing.

The point estimates are rliable's (``aggregate_iqm``, ``probability_of_improvement``,
``score_distributions``). The intervals are rliable's stratified bootstrap (resampling with
replacement within each stratum, percentile interval) computed for all replications at once in
numpy (:func:`stratified_resamples`), because rliable's own ``get_interval_estimates`` calls the
statistic once per replication, too slowly for a table per evaluation (docs/performance.md,
"Benchmark statistics"); it agrees with rliable's within the Monte-Carlo error
(tests/test_benchmark_stats.py). The replications draw from their own generator
(``BOOTSTRAP_SEED``), so intervals are reproducible and no global RNG is touched.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from tetherfly.benchmark.metrics import LANDING_METRICS, METRICS, Metric

#: Coverage of every interval.
CONFIDENCE = 0.95
#: Bootstrap replications (rliable's default is 50 000; docs/performance.md gives the cost).
DEFAULT_REPS = 10_000
#: Seed of the bootstrap's generator.
BOOTSTRAP_SEED = 0
#: The message when rliable (the ``benchmark`` extra) is missing.
RLIABLE_MISSING = (
    "tetherfly.benchmark's statistics need rliable, which is not installed: "
    'pip install "tetherfly[benchmark]"'
)


def _rliable_metrics() -> Any:
    """``rliable.metrics``, or the ``benchmark`` extra's error."""
    from tetherfly.rllib import MissingExtraError

    try:
        from rliable import metrics
    except ImportError as err:
        raise MissingExtraError(RLIABLE_MISSING) from err
    return metrics


def _rliable_library() -> Any:
    """``rliable.library`` (its bootstrap imports arch), or the ``benchmark`` extra's error."""
    from tetherfly.rllib import MissingExtraError

    try:
        from rliable import library
    except ImportError as err:
        raise MissingExtraError(RLIABLE_MISSING) from err
    except TypeError as err:  # arch < 8 under pandas >= 3 fails at import (docs/benchmark.md)
        raise MissingExtraError(
            f"rliable could not import its bootstrap (arch): {err}; rliable pins arch < 8, "
            'which needs pandas < 3: pip install "tetherfly[benchmark]"'
        ) from err
    return library


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of a proportion (``(nan, nan)`` without trials)."""
    if n <= 0:
        return math.nan, math.nan
    from statsmodels.stats.proportion import proportion_confint

    lo, hi = proportion_confint(successes, n, alpha=1.0 - confidence, method="wilson")
    return float(lo), float(hi)


def stratified_resamples(
    strata: Sequence[np.ndarray], reps: int, rng: np.random.Generator
) -> list[np.ndarray]:
    """For each stratum of n values, a (reps, n) array of its values drawn with replacement:
    rliable's ``StratifiedBootstrap`` (runs resampled within each task), all replications at
    once."""
    out = []
    for s in strata:
        x = np.asarray(s, dtype=float).ravel()
        out.append(x[rng.integers(0, x.size, size=(reps, x.size))])
    return out


def percentile_interval(estimates: np.ndarray, confidence: float = CONFIDENCE) -> np.ndarray:
    """The percentile bootstrap interval [lo, hi] (along axis 0) of the replications."""
    tail = 50.0 * (1.0 - confidence)
    return np.percentile(estimates, [tail, 100.0 - tail], axis=0)


def iqm_interval(
    strata: Sequence[np.ndarray], reps: int = DEFAULT_REPS, seed: int = BOOTSTRAP_SEED
) -> dict[str, Any]:
    """``{"iqm", "ci": [lo, hi], "n"}`` of the values pooled over ``strata`` (one array of
    finite values per scenario), the interval by stratified bootstrap; ``iqm`` None when no
    value is given."""
    from scipy.stats import trim_mean

    metrics = _rliable_metrics()
    cols = [np.asarray(s, dtype=float).ravel() for s in strata if len(s)]
    n = sum(c.size for c in cols)
    if n == 0:
        return {"iqm": None, "ci": [None, None], "n": 0}
    point = float(metrics.aggregate_iqm(np.concatenate(cols)))
    pooled = np.concatenate(stratified_resamples(cols, reps, np.random.default_rng(seed)), axis=1)
    # rliable's aggregate_iqm is trim_mean(x, 0.25) over all values: the same along axis 1.
    lo, hi = percentile_interval(trim_mean(pooled, 0.25, axis=1))
    return {"iqm": point, "ci": [float(lo), float(hi)], "n": n}


def ranked_scores(metric: Metric, values: np.ndarray, succeeded: np.ndarray) -> np.ndarray:
    """Scores where higher is better: the oriented metric where the episode succeeded and the
    metric is defined, -inf elsewhere (below every defined score)."""
    score = metric.score(values)
    ok = np.asarray(succeeded, dtype=bool) & np.isfinite(score)
    return np.where(ok, score, -np.inf)


def _p_greater(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 of each replication: x (reps, n), y (reps, m) -> (reps,); equal to
    Mann-Whitney's U / (n m), which rliable's probability_of_improvement computes."""
    gt = (x[:, :, None] > y[:, None, :]).mean(axis=(1, 2))
    eq = (x[:, :, None] == y[:, None, :]).mean(axis=(1, 2))
    return gt + 0.5 * eq


def probability_of_improvement(
    x_strata: Sequence[np.ndarray],
    y_strata: Sequence[np.ndarray],
    reps: int = DEFAULT_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> dict[str, Any]:
    """``{"p", "ci"}``: P(X > Y), rliable's ``probability_of_improvement`` (Mann-Whitney's U over
    the episodes of each stratum, ties counting one half) averaged over the strata (paired by
    position, e.g. the scenarios), with a stratified bootstrap interval that resamples each
    policy's episodes within each stratum independently (rliable's
    ``StratifiedIndependentBootstrap``)."""
    metrics = _rliable_metrics()
    pairs = [
        (np.asarray(x, float).ravel(), np.asarray(y, float).ravel())
        for x, y in zip(x_strata, y_strata, strict=True)
        if len(x) and len(y)
    ]
    if not pairs:
        return {"p": None, "ci": [None, None]}
    point = float(
        np.mean(
            [
                metrics.probability_of_improvement(x.reshape(-1, 1), y.reshape(-1, 1))
                for x, y in pairs
            ]
        )
    )
    rng = np.random.default_rng(seed)
    xs = stratified_resamples([x for x, _ in pairs], reps, rng)
    ys = stratified_resamples([y for _, y in pairs], reps, rng)
    per_stratum = np.stack([_p_greater(x, y) for x, y in zip(xs, ys, strict=True)])
    lo, hi = percentile_interval(per_stratum.mean(axis=0))
    return {"p": point, "ci": [float(lo), float(hi)]}


def performance_profile(
    strata: Sequence[np.ndarray],
    taus: np.ndarray,
    reps: int = DEFAULT_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> dict[str, np.ndarray]:
    """``{"profile", "lo", "hi"}``: rliable's score distribution, the fraction of episodes with a
    score above each tau (scores from :func:`ranked_scores`, so failed episodes never count),
    over the episodes pooled from the strata, with stratified bootstrap bands."""
    library = _rliable_library()
    cols = [np.asarray(s, dtype=float).ravel() for s in strata if len(s)]
    taus = np.asarray(taus, dtype=float)
    pooled = np.concatenate(cols)
    profile = np.asarray(library.score_distributions(pooled, taus), dtype=float)
    resampled = np.concatenate(
        stratified_resamples(cols, reps, np.random.default_rng(seed)), axis=1
    )
    fractions = np.stack([(resampled > t).mean(axis=1) for t in taus], axis=1)
    lo, hi = percentile_interval(fractions)
    return {"profile": profile, "lo": lo, "hi": hi}


def _by_scenario(episodes: Sequence[dict[str, Any]], scenarios: Sequence[str]) -> list[list]:
    return [[e for e in episodes if e["scenario"] == sc] for sc in scenarios]


def summary_row(
    name: str,
    strata: Sequence[Sequence[dict[str, Any]]],
    reps: int = DEFAULT_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> dict[str, Any]:
    """One row of the table: the episodes of ``strata`` (lists of episode dicts, one per
    scenario) summarised by the rules of the module docstring."""
    episodes = [e for s in strata for e in s]
    n = len(episodes)
    wins = sum(bool(e["success"]) for e in episodes)
    lo, hi = wilson_interval(wins, n)
    row: dict[str, Any] = {
        "scenario": name,
        "episodes": n,
        "successes": wins,
        "success_rate": wins / n if n else None,
        "success_ci": [lo, hi] if n else [None, None],
        "metrics": {},
    }
    for m in METRICS:
        values = [np.asarray([e[m.key] for e in s if e["success"]], dtype=float) for s in strata]
        row["metrics"][m.key] = iqm_interval([v[np.isfinite(v)] for v in values], reps, seed)
    causes: dict[str, int] = {}
    for e in episodes:
        if e["termination"] is not None:
            causes[e["termination"]] = causes.get(e["termination"], 0) + 1
    row["terminations"] = causes
    if episodes and "landing_outcome" in episodes[0]:
        row["landing_metrics"] = {}
        for m in LANDING_METRICS:
            values = [np.asarray([e[m.key] for e in s], dtype=float) for s in strata]
            row["landing_metrics"][m.key] = iqm_interval(
                [v[np.isfinite(v)] for v in values], reps, seed
            )
        outcomes: dict[str, int] = {}
        for e in episodes:
            key = "/".join(x for x in (e["landing_outcome"], e["landing_cause"]) if x)
            key = key or "undecided"
            outcomes[key] = outcomes.get(key, 0) + 1
        row["landing_outcomes"] = outcomes
    return row


def summarize(
    episodes: Sequence[dict[str, Any]],
    scenarios: Sequence[str],
    reps: int = DEFAULT_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """``(one row per scenario, the total)``; the total's bootstrap is stratified by scenario."""
    strata = _by_scenario(episodes, scenarios)
    rows = [summary_row(sc, [s], reps, seed) for sc, s in zip(scenarios, strata, strict=True)]
    return rows, summary_row("total", strata, reps, seed)


def improvement_over(
    episodes: Sequence[dict[str, Any]],
    reference: Sequence[dict[str, Any]],
    scenarios: Sequence[str],
    reps: int = DEFAULT_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> dict[str, dict[str, Any]]:
    """The probability that an episode of ``episodes`` is better than one of ``reference`` (same
    scenario), for success and for every metric with a direction (:func:`ranked_scores`)."""
    mine, ref = _by_scenario(episodes, scenarios), _by_scenario(reference, scenarios)

    def strata(groups: list[list], metric: Metric | None) -> list[np.ndarray]:
        out = []
        for g in groups:
            ok = np.asarray([bool(e["success"]) for e in g], dtype=bool)
            if metric is None:
                out.append(ok.astype(float))
            else:
                out.append(ranked_scores(metric, np.asarray([e[metric.key] for e in g]), ok))
        return out

    result = {
        "success": probability_of_improvement(strata(mine, None), strata(ref, None), reps, seed)
    }
    for m in METRICS:
        if m.better is not None:
            result[m.key] = probability_of_improvement(strata(mine, m), strata(ref, m), reps, seed)
    return result
