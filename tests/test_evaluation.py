"""Evaluation maths (000 §IV-D, §V) against values worked out by hand on small curves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspal.evaluation import (
    LearningCurve,
    Setting,
    alc,
    area,
    evaluate_setting,
    mean_curve,
    mean_filter,
    mean_std,
    paired_test,
    pairwise,
    randomization_test,
    settings,
    shared_horizon,
    step_value,
)


def curve(accuracy, selection, update, robot=None) -> LearningCurve:
    robot = np.zeros(len(accuracy)) if robot is None else np.array(robot, float)
    return LearningCurve(np.array(accuracy, float), np.array(selection, float), robot, np.array(update, float))


# accuracy after 0, 1, 2 queries; the motivator took 2 s (CT) for query 1 and 4 s for query 2, the update
# after them 0.5 s and 1 s, the robot 10 s and 20 s
THREE = curve([0.5, 0.7, 0.9], [0.0, 2.0, 4.0], [0.0, 0.5, 1.0], [0.0, 10.0, 20.0])


def test_query_and_time_axes():
    np.testing.assert_array_equal(Setting().x(THREE), [0, 1, 2])
    np.testing.assert_array_equal(Setting(30.0).x(THREE), [0, 32, 66])  # 30+2, then 30+4 more
    np.testing.assert_array_equal(Setting(1.0).x(THREE), [0, 3, 8])
    np.testing.assert_array_equal(Setting(0.0).x(THREE), [0, 2, 6])  # computation time alone


def test_ct_is_the_motivators_time_and_the_update_is_counted_only_when_asked():
    counted = Setting(30.0, count_update=True)
    np.testing.assert_array_equal(counted.x(THREE), [0, 32.5, 67.5])  # 30+2+0.5, then 30+4+1 more
    assert counted.name == "Q_30+update" and Setting(30.0).name == "Q_30"
    assert counted.axis == "30 s × queries + CT + update (s)" and Setting(1.0).axis == "1 s × queries + CT (s)"
    assert [s.name for s in settings([1.0], count_update=True)] == ["Q_A", "Q_1+update"]
    assert (THREE.mean_s("selection_s"), THREE.mean_s("update_s"), THREE.mean_s("robot_s")) == (3.0, 0.75, 15.0)
    with pytest.raises(ValueError, match="count_update"):
        Setting(None, count_update=True)
    with pytest.raises(ValueError, match="'total_s'"):
        THREE.mean_s("total_s")


def test_query_zero_times_are_not_a_query():
    # whatever row 0 records (the initial training), the initial network sits at x = 0
    c = curve([0.5, 0.7, 0.9], [99.0, 2.0, 4.0], [7.0, 0.5, 1.0], [5.0, 1.0, 1.0])
    np.testing.assert_array_equal(Setting(30.0).x(c), [0, 32, 66])
    np.testing.assert_array_equal(Setting(30.0, count_update=True).x(c), [0, 32.5, 67.5])
    assert c.mean_s("selection_s") == pytest.approx(3.0)  # (2 + 4) / 2
    assert c.robot_s[0] == c.update_s[0] == 0.0


def test_setting_names_and_checks():
    assert [s.name for s in settings([30.0, 1, 0.5, 30])] == ["Q_A", "Q_30", "Q_1", "Q_0.5"]
    with pytest.raises(ValueError, match="t=-1"):
        Setting(-1.0)
    with pytest.raises(ValueError, match="t=inf"):
        Setting(math.inf)


def test_learning_curve_checks():
    with pytest.raises(ValueError, match="accuracy"):
        curve([0.5, 1.2], [0, 1], [0, 1])
    with pytest.raises(ValueError, match="update_s"):
        curve([0.5, 0.6], [0, 1], [0, -1])
    with pytest.raises(ValueError, match="robot_s"):
        curve([0.5, 0.6], [0, 1], [0, 1], [0, math.nan])
    with pytest.raises(ValueError, match="shapes"):
        curve([0.5, 0.6], [0, 1, 2], [0, 1])


def test_alc_step_and_linear_on_three_points():
    x = Setting().x(THREE)
    # step: 0.5 holds on [0, 1), 0.7 on [1, 2): (0.5 + 0.7) / 2
    assert alc(x, THREE.accuracy, 2.0) == pytest.approx(0.6)
    # trapezoid between the points: ((0.5+0.7)/2 + (0.7+0.9)/2) / 2
    assert alc(x, THREE.accuracy, 2.0, rule="linear") == pytest.approx(0.7)
    assert area(x, THREE.accuracy, 2.0) == pytest.approx(1.2)


def test_alc_over_time_with_a_horizon_inside_a_step():
    x = Setting(30.0).x(THREE)  # [0, 32, 66]
    assert alc(x, THREE.accuracy, 66.0) == pytest.approx((0.5 * 32 + 0.7 * 34) / 66)
    # cut at 50: 0.5 for 32 s, then 0.7 for 18 s
    assert alc(x, THREE.accuracy, 50.0) == pytest.approx((0.5 * 32 + 0.7 * 18) / 50)
    # linear: 0.6 * 32, then a trapezoid from 0.7 to 0.7 + 0.2 * 18/34 over 18 s
    at50 = 0.7 + 0.2 * 18 / 34
    assert alc(x, THREE.accuracy, 50.0, rule="linear") == pytest.approx((0.6 * 32 + (0.7 + at50) / 2 * 18) / 50)


def test_alc_refuses_to_extrapolate_or_divide_by_zero():
    x = Setting().x(THREE)
    with pytest.raises(ValueError, match="outside"):
        alc(x, THREE.accuracy, 2.5)
    with pytest.raises(ValueError, match="empty"):
        alc(x, THREE.accuracy, 0.0)
    with pytest.raises(ValueError, match="rule"):
        alc(x, THREE.accuracy, 2.0, rule="simpson")


def test_constant_curve_has_its_accuracy_as_alc_at_any_horizon():
    c = curve([0.8] * 6, [0, 1, 1, 2, 3, 5], [0] * 6)
    x = Setting(1.0).x(c)
    for horizon in (0.5, 2.0, 7.3, x[-1]):
        assert alc(x, c.accuracy, horizon) == pytest.approx(0.8)


def test_step_value_holds_until_the_next_query_finishes():
    x = Setting(30.0).x(THREE)
    np.testing.assert_array_equal(step_value(x, THREE.accuracy, [0.0, 31.9, 32.0, 65.0, 66.0]),
                                  [0.5, 0.5, 0.7, 0.7, 0.9])
    with pytest.raises(ValueError, match="before"):
        step_value(x, THREE.accuracy, -1.0)


def test_mean_filter_over_five_steps():
    np.testing.assert_allclose(mean_filter(np.arange(1.0, 7.0)), [2, 2.5, 3, 4, 4.5, 5])
    np.testing.assert_allclose(mean_filter(np.array([1.0, 3.0]), 1), [1, 3])
    with pytest.raises(ValueError, match="odd"):
        mean_filter(np.ones(3), 4)


def test_shared_horizon_is_the_shortest_run():
    assert shared_horizon([66.0, 50.0, 80.0]) == (50.0, 1)
    with pytest.raises(ValueError):
        shared_horizon([])


def test_horizon_rule_over_motivators_flips_the_ranking():
    fast = curve([0.5, 0.7, 0.9], [0, 0, 0], [0, 0, 0])  # Q_1: x = [0, 1, 2]
    slow = curve([0.5, 0.8, 1.0], [0, 1.0, 1.0], [0, 0.5, 0.5])  # Q_1: x = [0, 2, 4]
    q_a = evaluate_setting({"fast": [fast], "slow": [slow]}, Setting())
    assert q_a.horizon == 2.0
    assert q_a.alc["fast"][0] == pytest.approx(0.6) and q_a.alc["slow"][0] == pytest.approx(0.65)
    q_1 = evaluate_setting({"fast": [fast], "slow": [slow]}, Setting(1.0))
    assert q_1.horizon == 2.0 and q_1.horizon_set_by == ("fast", 0)
    # in 2 s the slow motivator has made one query that only just finished
    assert q_1.alc["fast"][0] == pytest.approx(0.6) and q_1.alc["slow"][0] == pytest.approx(0.5)


def test_zero_horizon_is_an_error_naming_the_setting():
    flat = curve([0.5, 0.6], [0, 0], [0, 0])
    with pytest.raises(ValueError, match="Q_0"):
        evaluate_setting({"me": [flat]}, Setting(0.0))


def test_mean_curve_at_fixed_x():
    a = curve([0.5, 0.7, 0.9], [0, 0, 0], [0, 0, 0])  # Q_1: x = [0, 1, 2]
    b = curve([0.3, 0.5, 0.7], [0, 2, 2], [0, 0, 0])  # Q_1: x = [0, 3, 6]
    x, y = mean_curve([a, b], Setting())
    np.testing.assert_array_equal(x, [0, 1, 2])
    np.testing.assert_allclose(y, [0.4, 0.6, 0.8])
    # grid = mean finishing times [0, 2, 4]; 4 is past a's end (2), so dropped
    x, y = mean_curve([a, b], Setting(1.0))
    np.testing.assert_array_equal(x, [0, 2])
    np.testing.assert_allclose(y, [(0.5 + 0.3) / 2, (0.9 + 0.3) / 2])
    with pytest.raises(ValueError, match="same number"):
        mean_curve([a, curve([0.5], [0], [0])], Setting())


def test_mean_std_is_the_sample_std():
    assert mean_std([0.7, 0.8, 0.9]) == pytest.approx((0.8, 0.1))
    mean, std = mean_std([0.7])
    assert mean == 0.7 and math.isnan(std)


def test_exact_randomization_three_vs_three_extreme():
    r = randomization_test([0.9, 0.8, 0.7], [0.1, 0.2, 0.3])
    assert r.exact and r.splits == 20  # C(6, 3)
    assert r.difference == pytest.approx(0.6)
    assert r.p_greater == pytest.approx(1 / 20)  # only the observed split is as extreme
    assert r.p_less == pytest.approx(1.0)
    assert r.p_two_sided == pytest.approx(2 / 20)  # and its mirror
    assert not r.better()  # 3 vs 3 can never reach two-sided p < 0.05


def test_exact_randomization_three_vs_three_by_hand():
    # pooled 1..6, stat = (2·sum(S) − 21)/3; observed S = {1, 2, 4}, sum 7
    r = randomization_test([1, 2, 4], [3, 5, 6])
    assert r.difference == pytest.approx(-7 / 3)
    assert r.p_less == pytest.approx(2 / 20)  # sums <= 7: {1,2,3}, {1,2,4}
    assert r.p_greater == pytest.approx(19 / 20)  # all but {1,2,3}
    assert r.p_two_sided == pytest.approx(4 / 20)  # sums <= 7 or >= 14: {3,5,6}, {4,5,6}


def test_exact_randomization_ties_and_four_vs_four():
    tie = randomization_test([1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    assert tie.p_greater == tie.p_less == tie.p_two_sided == pytest.approx(1.0)
    r = randomization_test([0.8, 0.9, 0.7, 0.8], [0.5, 0.55, 0.45, 0.5])
    assert r.splits == 70 and r.p_greater == pytest.approx(1 / 70) and r.p_two_sided == pytest.approx(2 / 70)
    assert r.better()
    assert not randomization_test([0.5, 0.55, 0.45, 0.5], [0.8, 0.9, 0.7, 0.8]).better()


def test_monte_carlo_randomization_is_seeded_and_close_to_exact():
    a, b = [1, 2, 4, 7, 3], [3, 5, 6, 8, 9]
    exact = randomization_test(a, b)
    mc = randomization_test(a, b, max_exact=0, permutations=20_000, seed=1)
    assert exact.exact and not mc.exact and mc.splits == 20_000
    for name in ("p_greater", "p_less", "p_two_sided"):
        assert getattr(mc, name) == pytest.approx(getattr(exact, name), abs=0.012)
    assert mc == randomization_test(a, b, max_exact=0, permutations=20_000, seed=1)
    assert randomization_test([9.0], [0.0], max_exact=0, permutations=5).p_greater > 0  # (1 + hits)/(1 + draws)


def test_randomization_checks_its_input():
    with pytest.raises(ValueError, match="non-empty"):
        randomization_test([], [1.0])
    with pytest.raises(ValueError, match="finite"):
        randomization_test([math.nan], [1.0])


def test_pairwise_covers_every_ordered_pair():
    alcs = {"me": np.array([0.8, 0.9, 0.7, 0.8]), "random": np.array([0.5, 0.55, 0.45, 0.5]),
            "ee": np.array([0.6, 0.7])}
    tests = pairwise(alcs)
    assert set(tests) == {(r, c) for r in alcs for c in alcs if r != c}
    assert tests["me", "random"].better() and not tests["random", "me"].better()
    assert tests["me", "random"].p_two_sided == tests["random", "me"].p_two_sided


def test_smallest_p_the_episode_counts_allow():
    assert randomization_test([1, 2, 3], [4, 5, 6]).smallest_p == pytest.approx(2 / 20)  # 3 vs 3: never < 0.05
    assert randomization_test([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]).smallest_p == pytest.approx(2 / 252)
    r = randomization_test([0, 0, 0, 0], [1, 1, 10])  # 4 vs 3: no mirror split; the observed one alone
    assert r.smallest_p == pytest.approx(1 / 35) and r.p_two_sided == pytest.approx(1 / 35)
    assert randomization_test([1, 2], [3, 4], max_exact=0, permutations=99).smallest_p == pytest.approx(1 / 100)
    assert paired_test([1, 2, 3, 4, 5], [0, 0, 0, 0, 0]).smallest_p == pytest.approx(2 / 32)  # 5 pairs: > 0.05
    assert paired_test([1, 2, 3, 4, 5, 6], [0] * 6).smallest_p == pytest.approx(2 / 64)


def test_paired_sign_flip_by_hand():
    # d = 1, 2, 3, mean 2; of the 8 sign assignments only +++ reaches 2 and only --- reaches −2
    r = paired_test([1.0, 2.0, 3.0], [0.0, 0.0, 0.0])
    assert (r.test, r.sizes, r.exact, r.splits) == ("paired", (3, 3), True, 8)
    assert r.difference == pytest.approx(2.0)
    assert (r.p_greater, r.p_less, r.p_two_sided) == pytest.approx((1 / 8, 1.0, 2 / 8))
    # d = 1, −2, 3, mean 2/3: the sign flips give 2/3, −4/3, 2, 0, 0, −2, 4/3, −2/3
    r = paired_test([1.0, -2.0, 3.0], [0.0, 0.0, 0.0])
    assert r.p_greater == pytest.approx(3 / 8) and r.p_two_sided == pytest.approx(6 / 8)


def test_paired_test_finds_a_shift_the_unpaired_test_cannot():
    # episodes differ much by seed (initial L), the row's motivator is 0.01 better on every seed
    b = np.array([0.80, 0.61, 0.72, 0.55, 0.90, 0.66])
    a = b + 0.01
    assert randomization_test(a, b).p_two_sided > 0.5
    r = paired_test(a, b)
    assert r.p_two_sided == pytest.approx(2 / 64) and r.better()
    mc = paired_test(a, b, max_exact=0, permutations=20_000, seed=1)
    assert not mc.exact and mc.p_two_sided == pytest.approx(2 / 64, abs=0.006)
    assert mc == paired_test(a, b, max_exact=0, permutations=20_000, seed=1)
    with pytest.raises(ValueError, match="pairs"):
        paired_test([1.0, 2.0], [1.0])


def test_pairwise_paired_matches_episodes_by_seed():
    alcs = {"me": np.array([0.81, 0.62, 0.73, 0.56, 0.91, 0.67]), "random": np.array([0.66, 0.90, 0.55, 0.72,
                                                                                       0.61, 0.80])}
    seeds = {"me": [0, 1, 2, 3, 4, 5], "random": [5, 4, 3, 2, 1, 0]}  # same order of seeds reversed
    tests = pairwise(alcs, test="paired", seeds=seeds)
    assert tests["me", "random"].p_two_sided == pytest.approx(2 / 64) and tests["me", "random"].better()
    assert not pairwise(alcs)["me", "random"].better()  # unpaired: no difference found
    fewer = pairwise({**alcs, "ee": np.array([0.5, 0.6])}, test="paired", seeds={**seeds, "ee": [1, 9]})
    assert fewer["me", "ee"].sizes == (1, 1)  # only seed 1 ran for both
    with pytest.raises(ValueError, match="seeds of me"):
        pairwise(alcs, test="paired", seeds={**seeds, "me": [0, 0, 1, 2, 3, 4]})
    with pytest.raises(ValueError, match="share no seed"):
        pairwise({"me": alcs["me"][:1], "ee": np.array([0.5])}, test="paired", seeds={"me": [0], "ee": [1]})
    with pytest.raises(ValueError, match="test='sign'"):
        pairwise(alcs, test="sign")
