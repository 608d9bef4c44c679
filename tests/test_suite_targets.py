"""The suite benchmark's verdicts: the IQM, the share of seeds that meet a target, and the wall-time rule."""

import numpy as np
import pytest
from benchmark_scripts import load_benchmark


@pytest.fixture(scope="module")
def suite():
    return load_benchmark("suite_targets")


def test_seeds_needed_is_eight_of_ten_rounded_up(suite):
    assert [suite.seeds_needed(n) for n in (1, 3, 5, 10, 20)] == [1, 3, 4, 8, 16]


def test_cell_statistics_match_a_hand_computation(suite):
    finals = (5.0, -1.0, 3.0, 9.0, 2.0, 7.0, 4.0, 0.0, 8.0, 6.0)
    cell = suite.Cell(finals=finals, seeds=tuple(range(10)), seconds=(1.0,) * 10)
    middle = sorted(finals)[2:8]  # floor(10/4) = 2 dropped at each end
    assert cell.iqm() == pytest.approx(np.mean(middle))
    assert cell.meeting(5.0) == 5
    text = cell.text()
    assert text.startswith("5.0, -1.0, 3.0")
    assert text.endswith("-1.0 (seed 1)")


def test_verdict_needs_the_iqm_enough_seeds_and_ppo_speed(suite):
    seeds = tuple(range(10))
    good = suite.Cell(finals=(10.0,) * 8 + (0.0, 0.0), seeds=seeds, seconds=(1.0,) * 10)
    assert suite.verdict(good, None, 5.0) == "PASS"
    seven = suite.Cell(finals=(10.0,) * 7 + (0.0,) * 3, seeds=seeds, seconds=(1.0,) * 10)
    assert seven.iqm() >= 5.0
    assert suite.verdict(seven, None, 5.0) == "FAIL (7 of 10 seeds meet it)"
    low = suite.Cell(finals=(4.0,) * 10, seeds=seeds, seconds=(1.0,) * 10)
    assert suite.verdict(low, None, 5.0) == "FAIL (IQM below target; 0 of 10 seeds meet it)"
    fast_ppo = suite.Cell(finals=(0.0,) * 10, seeds=seeds, seconds=(0.5,) * 10)
    assert suite.verdict(good, fast_ppo, 5.0) == "FAIL (slower than PPO)"
    assert suite.verdict(None, fast_ppo, 5.0) == "NOT RUN"
