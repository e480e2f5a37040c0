"""The headline statistics (:mod:`drrac_gym.sweep.paired`) on synthetic sweeps whose truth is
known: the two-way bootstrap interval's coverage over simulated crossed sweeps, verdicts whose
sign follows the mean difference, the lexicographic cell verdict, one seed as the episode
bootstrap, and the paired rows of stored results against their best scripted baseline."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import result

from drrac_gym.sweep.paired import (
    CI_OVER,
    cell_verdict,
    paired_interval,
    paired_rows,
    two_way_bootstrap,
    verdict,
)

TRUTH = 0.3


def crossed_sweeps(n: int, seeds: int, episodes: int, sd: tuple[float, float, float],
                   rng: np.random.Generator) -> np.ndarray:
    """``n`` simulated (seeds × episodes) difference matrices with mean :data:`TRUTH`: a seed
    effect, an episode effect shared by all seeds (crossed) and a residual, normal with the
    standard deviations ``sd``. Shape (n, seeds, episodes)."""
    return (TRUTH + sd[0] * rng.normal(size=(n, seeds, 1))
            + sd[1] * rng.normal(size=(n, 1, episodes))
            + sd[2] * rng.normal(size=(n, seeds, episodes)))


def nested_interval(d: np.ndarray, reps: int, rng: np.random.Generator) -> tuple[float, float]:
    """The percentile interval of the nested resample: seeds drawn, then a fresh episode draw
    for each drawn seed (what the paired module's docstring says under-covers)."""
    n_seeds, n_episodes = d.shape
    seeds = rng.integers(0, n_seeds, (reps, n_seeds, 1))
    episodes = rng.integers(0, n_episodes, (reps, n_seeds, n_episodes))
    low, high = np.percentile(d[seeds, episodes].mean(axis=(1, 2)), [2.5, 97.5])
    return float(low), float(high)


def test_the_two_way_interval_covers_the_true_difference_95_percent_of_the_time():
    """1,000 crossed sweeps of 10 seeds × 30 episodes (seed, episode, residual sd 0.5, 1, 1.5,
    the case the docstring quotes): the crossed interval covers the truth in 93–97 % of them
    (±3 binomial standard deviations around 95 %), the nested resample far less often."""
    rng = np.random.default_rng(2024)
    sweeps = crossed_sweeps(1000, 10, 30, (0.5, 1.0, 1.5), rng)
    crossed = [paired_interval(d, reps=1000, seed=k)[1:] for k, d in enumerate(sweeps)]
    coverage = np.mean([low <= TRUTH <= high for low, high in crossed])
    assert 0.93 <= coverage <= 0.97
    nested = [nested_interval(d, 500, rng) for d in sweeps[:300]]
    assert np.mean([low <= TRUTH <= high for low, high in nested]) < 0.9


@pytest.mark.parametrize("better", ["higher", "lower"])
def test_a_verdict_s_sign_always_agrees_with_the_mean_difference(better):
    rng = np.random.default_rng(5)
    seen = set()
    for k in range(300):
        shape = (int(rng.integers(1, 6)), int(rng.integers(2, 12)))
        d = (rng.integers(-1, 2, shape) if k % 2 else rng.lognormal(0, 2, shape) - 1.5)
        mean, low, high = paired_interval(d, reps=200, seed=k)
        assert low <= mean <= high and mean == pytest.approx(d.mean())
        v = verdict({"ci_low": low, "ci_high": high, "better": better})
        seen.add(v)
        if v != "no difference":
            assert (mean > 0) == ((v == "better") == (better == "higher"))
    assert seen == {"better", "worse", "no difference"}


def test_no_interval_is_no_difference():
    assert paired_interval(np.ones((3, 1))) == (1.0, None, None)
    assert verdict({"ci_low": None, "ci_high": None, "better": "higher"}) == "no difference"


def _row(metric, low, high, better="higher"):
    return {"metric": metric, "ci_low": low, "ci_high": high, "better": better}


@pytest.mark.parametrize("rows, expected", [
    ([_row("success", -0.1, 0.1), _row("return", 0.5, 1.0)], ("better", "return")),
    ([_row("success", -0.3, -0.1), _row("return", 0.5, 1.0)], ("worse", "success")),
    ([_row("success", 0.1, 0.2), _row("return", -2.0, -1.0)], ("better", "success")),
    ([_row("success", -0.1, 0.1), _row("return", -1.0, 1.0), _row("cost", -2.0, -1.0, "lower")],
     ("no difference", None)),
    ([_row("return", -2.0, -1.0)], ("worse", "return")),
])
def test_the_cell_verdict_is_lexicographic_success_then_return(rows, expected):
    assert cell_verdict(rows) == expected


def test_one_seed_is_the_episode_bootstrap():
    d = np.random.default_rng(1).normal(size=(1, 20))
    draws = np.random.default_rng(9).integers(0, 20, (500, 20))
    np.testing.assert_allclose(two_way_bootstrap(d, 500, np.random.default_rng(9)),
                               d[0, draws].mean(axis=1))
    low, high = np.percentile(d[0, draws].mean(axis=1), [2.5, 97.5])
    assert paired_interval(d, reps=500, seed=9) == pytest.approx((d.mean(), low, high))


def test_the_replicates_are_the_means_of_the_gathered_crossed_draws():
    d = np.random.default_rng(3).normal(size=(4, 6))
    rng = np.random.default_rng(11)
    episodes, seeds = rng.integers(0, 6, (50, 6)), rng.integers(0, 4, (50, 4))
    gathered = d[seeds[:, :, None], episodes[:, None, :]].mean(axis=(1, 2))
    np.testing.assert_allclose(two_way_bootstrap(d, 50, np.random.default_rng(11)), gathered)


def test_paired_rows_compare_each_learned_cell_with_its_best_scripted_baseline():
    base = [result("goal", [0.0, 0.0, 0.0, 0.0], success=[0, 0, 1, 1], learned=False),
            result("detour", [-9.0, -9.0, -9.0, -9.0], success=[1, 1, 1, 0], learned=False)]
    runs = [result("ppo", [1.0, 2.0, 3.0, 4.0], success=[1, 1, 0, 1], seed=s) for s in (0, 1, 2)]
    one = [result("sac", [1.0, 2.0, 3.0, 4.0], success=[1, 1, 1, 0], seed=0)]
    rows = {(r["policy"], r["metric"]): r for r in paired_rows([*base, *runs, *one], reps=200)}
    ppo = rows["ppo", "return"]
    assert ppo["baseline"] == "detour"  # success 3/4 beats goal's 2/4 despite a lower return
    assert ppo["mean_difference"] == pytest.approx(2.5 + 9.0) and ppo["verdict"] == "better"
    assert (ppo["n_seeds"], ppo["n_episodes"], ppo["ci_over"]) == (3, 4, CI_OVER)
    assert rows["ppo", "success"]["mean_difference"] == 0.0
    assert (ppo["cell_verdict"], ppo["deciding_metric"]) == ("better", "return")
    assert rows["ppo", "fluctuation_count"]["better"] == "lower"
    assert rows["sac", "return"]["ci_over"] == "episodes"  # one seed: over the episodes only
    assert not any(policy in ("goal", "detour") for policy, _ in rows)
    assert paired_rows([*base, *runs], reps=200) == paired_rows([*base, *runs], reps=200)
