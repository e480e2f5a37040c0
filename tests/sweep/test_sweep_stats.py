"""The sweep statistics on synthetic results with known answers: rliable's aggregates across
seeds, the episode bootstrap of a scripted baseline, the probability of improvement (direction
per metric) and its win / tie / loss shares, the vectorised helpers against rliable's own
functions, reproducibility."""

from __future__ import annotations

import numpy as np
import pytest
from rliable import metrics
from synthetic import result

from drrac_gym.sweep.spec import hyperparams_for, parse_seeds
from drrac_gym.sweep.stats import (
    aggregate_rows,
    fast_improvement,
    improvement_rows,
    iqm_per_timestep,
    learning_curve,
    shares,
)


def rows_by(rows):
    return {(r["policy"], r["metric"]): r for r in rows}


def test_learned_cells_aggregate_the_per_seed_means_across_seeds():
    runs = [result("ppo", [s, s + 2.0], seed=s) for s in range(8)]  # seed means s + 1
    runs.append(result("ppo", [0.0, 0.0], seed=9, learned=True) | {"status": "failed"})
    row = rows_by(aggregate_rows(runs, reps=200))["ppo", "return"]
    scores = np.arange(8.0) + 1.0
    assert row["n_seeds"] == 8 and row["n_episodes"] == 2 and row["kind"] == "learned"
    assert row["iqm"] == pytest.approx(metrics.aggregate_iqm(scores[:, None])) == 4.5
    assert row["mean"] == pytest.approx(4.5) and row["median"] == pytest.approx(4.5)
    assert row["ci_low"] < 4.5 < row["ci_high"] and row["ci_over"] == "seeds"
    assert 1.0 <= row["mean_ci_low"] < row["mean_ci_high"] <= 8.0


def test_a_scripted_cell_is_one_score_with_an_interval_over_the_episodes():
    row = rows_by(aggregate_rows([result("goal", [1.0, 2.0, 3.0, 10.0], learned=False)],
                                 reps=200))["goal", "return"]
    assert row["n_seeds"] == 1 and row["kind"] == "scripted" and row["ci_over"] == "episodes"
    assert row["iqm"] == row["mean"] == row["median"] == 4.0
    assert 1.0 <= row["ci_low"] < 4.0 < row["ci_high"] <= 10.0


def test_one_seed_has_no_interval():
    row = rows_by(aggregate_rows([result("ppo", [1.0, 3.0])], reps=50))["ppo", "return"]
    assert row["iqm"] == 2.0 and row["ci_low"] is None and row["ci_over"] is None


def test_probability_of_improvement_is_paired_on_episodes_and_follows_each_metric_direction():
    base = result("goal", [0.0, 0.0, 0.0], fluctuation=[2.0, 2.0, 2.0], learned=False)
    runs = [result("ppo", [1.0, 1.0, -1.0], fluctuation=[1.0, 3.0, 2.0], seed=s) for s in (0, 1)]
    rows = {r["metric"]: r for r in improvement_rows([base, *runs], reps=100)}
    assert rows["return"]["probability"] == pytest.approx(2 / 3)  # wins 2 of 3 episodes
    assert rows["fluctuation_count"]["better"] == "lower"
    assert rows["fluctuation_count"]["probability"] == pytest.approx((1 + 0 + 0.5) / 3)
    assert rows["self_motion"]["probability"] == 0.5  # all ties
    assert rows["return"]["n_seeds"] == 2 and rows["return"]["n_episodes"] == 3


def test_vectorised_helpers_equal_rliable():
    rng = np.random.default_rng(0)
    for _ in range(30):
        x = rng.integers(0, 4, (rng.integers(1, 6), 7)).astype(float)
        y = rng.integers(0, 4, (rng.integers(1, 3), 7)).astype(float)
        assert fast_improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y))
        s = rng.normal(size=(rng.integers(1, 12), 1, 4))
        np.testing.assert_allclose(iqm_per_timestep(s),
                                   [metrics.aggregate_iqm(s[:, :, t]) for t in range(4)])


def test_learning_curve_uses_the_common_timesteps():
    steps, iqm, band = learning_curve([{0: 1.0, 10: 2.0, 20: 3.0}, {0: 3.0, 10: 4.0}], reps=50)
    assert list(steps) == [0, 10] and list(iqm) == [2.0, 3.0] and band.shape == (2, 2)


def test_statistics_are_reproducible_and_leave_the_global_generator_alone():
    runs = [result("ppo", [float(s), 1.0], seed=s) for s in range(5)]
    np.random.seed(7)
    expected = np.random.random()
    np.random.seed(7)
    first = aggregate_rows(runs, reps=100)
    assert np.random.random() == expected
    assert aggregate_rows(runs, reps=100) == first


def test_seeds_and_hyperparameters_parse():
    assert parse_seeds(["3"]) == (0, 1, 2)
    assert parse_seeds(["4", "2-3", "4"]) == (4, 2, 3)
    assert parse_seeds(["7-7"]) == (7,)
    assert hyperparams_for(["n_epochs=2", "ppo:n_steps=64", "sac:tau=0.1"], "ppo") == (
        "n_epochs=2", "n_steps=64")
    assert hyperparams_for(["ppo:n_steps=64", "policy_kwargs=dict(a=1)"], "sac") == (
        "policy_kwargs=dict(a=1)",)


def test_best_seed_of_a_learned_cell_is_by_success_then_return():
    from drrac_gym.sweep.report import best_seeds

    runs = [result("ppo", [v, v], seed=s) | {"folder": f"f{s}"}
            for s, v in ((0, 3.0), (1, 1.0), (2, 2.0), (3, 4.0))]
    for run, ok in zip(runs, (1.0, 1.0, 1.0, 0.0)):
        for episode in run["episodes"]:
            episode["success"] = ok
    base = result("goal", [0.0, 0.0], learned=False) | {"folder": "g"}
    assert [(m["seed"], m["score"]) for m in best_seeds([base, *runs])] == [(0, 3.0)]
    assert [m["seed"] for m in best_seeds([base, *runs], order=("return",))] == [3]


def test_shares_sum_to_one_and_give_the_probability_of_improvement_against_one_run():
    rng = np.random.default_rng(4)
    for higher in (True, False):
        for _ in range(20):
            x = rng.integers(0, 3, (int(rng.integers(1, 6)), 9)).astype(float)
            y = rng.integers(0, 3, 9).astype(float)
            win, tie, loss = shares(x, y, higher)
            assert win + tie + loss == pytest.approx(1.0)
            sign = 1.0 if higher else -1.0
            assert metrics.probability_of_improvement(sign * x, sign * y[None, :]) == (
                pytest.approx(win + tie / 2))


def test_improvement_rows_carry_their_shares():
    base = result("goal", [0.0, 0.0, 0.0], fluctuation=[2.0, 2.0, 2.0], learned=False)
    runs = [result("ppo", [1.0, 0.0, -1.0], fluctuation=[1.0, 2.0, 2.0], seed=s) for s in (0, 1)]
    rows = {r["metric"]: r for r in improvement_rows([base, *runs], reps=50)}
    assert (rows["return"]["win_share"], rows["return"]["tie_share"]) == (1 / 3, 1 / 3)
    assert rows["fluctuation_count"]["win_share"] == pytest.approx(1 / 3)  # lower is better
    for r in rows.values():
        assert r["probability"] == pytest.approx(r["win_share"] + r["tie_share"] / 2)
        assert r["ci_over"] == "seeds"
