"""The seeded Optuna search's plumbing: the entry as the first trial, sampled values merged into the entry."""

import json

import optuna
import pytest
from benchmark_scripts import load_benchmark

from sb3_rkhs.experiments.configs import default_config_dir, parse_python_kwargs, resolve_config

MOUNTAINCAR = "rkhs/MountainCar-v0"


@pytest.fixture(scope="module")
def search():
    return load_benchmark("seeded_search")


@pytest.fixture()
def entry():
    return resolve_config("rkhs2", MOUNTAINCAR, default_config_dir()).hyperparams


def test_the_enqueued_first_trial_is_the_entry_itself(search, entry):
    params = search.entry_as_local_params(entry, "rkhs2")
    merged = search.with_sampled(entry, search.sample_local(optuna.trial.FixedTrial(params)))
    expected_policy_kwargs = parse_python_kwargs(entry["policy_kwargs"])
    assert merged["policy_kwargs"] == {**expected_policy_kwargs, "bandwidth_scale": 1.0}
    for key in ("n_episodes", "max_centres", "step_size", "min_ess_fraction", "n_timesteps"):
        assert merged[key] == entry[key], key
    assert "gamma" not in entry and merged["gamma"] == 0.99  # PaperRKHSActorCritic's default
    assert merged["sigma_decay"] == pytest.approx(entry["sigma_decay"], abs=1e-12)
    # what the search does not sample stays as the entry has it
    assert merged["bootstrap_truncated"] is entry["bootstrap_truncated"] is False
    assert merged["tolerance"] == entry["tolerance"]


def test_sampled_policy_options_extend_the_entry_s(search, entry):
    merged = search.with_sampled(entry, {"policy_kwargs": {"sigma_init": 1.5}, "n_episodes": 40})
    assert merged["policy_kwargs"] == {"sigma_init": 1.5, "bandwidth": "range", "linear": False}
    assert merged["n_episodes"] == 40
    assert entry["n_episodes"] == 20  # the entry itself is not changed


def test_an_entry_outside_the_local_choices_is_refused(search, entry):
    with pytest.raises(ValueError, match="n_episodes=25"):
        search.entry_as_local_params({**entry, "n_episodes": 25}, "rkhs2")


def test_the_report_ranks_complete_trials(search, tmp_path, capsys):
    log = tmp_path / "trials.jsonl"
    for number, state, returns in ((0, "complete", [10.0, 12.0]), (1, "pruned", [1.0]), (2, "complete", [15.0, 17.0])):
        search._append(log, number, state, {"n_episodes": 20}, [100, 101], returns, [1.0] * len(returns))
    search.report(log, top=5)
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "3 trials logged: 2 complete, 1 pruned"
    assert lines[1].startswith("  trial 2: mean 16.00 (15.00, 17.00)")
    assert lines[2].startswith("  trial 0: mean 11.00")
    assert json.loads(log.read_text().splitlines()[1])["seeds"] == [100]


def test_a_warm_start_enqueues_the_entry_then_the_other_search_s_best(search, entry, tmp_path):
    first = search.entry_as_local_params(entry, "rkhs2")
    other = {**first, "max_centres": 50, "n_episodes": 40}
    runner_up = {**first, "sigma_init": 2.5}
    log = tmp_path / "trials.jsonl"
    for number, state, params, returns in (
        (0, "complete", first, [18.0, 18.0]),  # the entry's own trial: not enqueued twice
        (1, "complete", runner_up, [17.0, 17.5]),
        (2, "pruned", {**first, "gamma": 0.98}, [3.0]),
        (3, "complete", other, [19.0, 19.5]),
        (4, "complete", {**first, "sigma_init": 1.2}, [10.0, 11.0]),
    ):
        search._append(log, number, state, params, [100, 101], returns, [1.0] * len(returns))
    assert search.first_trials(entry, "rkhs2", None, 4) == [first]
    assert search.first_trials(entry, "rkhs2", tmp_path, 2) == [first, other, runner_up]
    study = optuna.create_study(direction="maximize")
    for params in search.first_trials(entry, "rkhs2", tmp_path, 2):
        study.enqueue_trial(params)
    sampled = [search.sample_local(study.ask()) for _ in range(3)]
    assert [s["max_centres"] for s in sampled] == [entry["max_centres"], 50, entry["max_centres"]]
    assert sampled[2]["policy_kwargs"]["sigma_init"] == 2.5


@pytest.mark.filterwarnings("ignore::optuna.exceptions.ExperimentalWarning")
def test_fixed_values_are_parsed_and_hold_in_every_sampled_trial(search):
    from sb3_rkhs.hyperparams import SAMPLERS

    fixed = search.parse_fixed(["one_minus_gamma=0.01", "max_centres=250", "state_dependent_std=False", "x=abc"])
    assert fixed == {"one_minus_gamma": 0.01, "max_centres": 250, "state_dependent_std": False, "x": "abc"}
    assert isinstance(fixed["max_centres"], int)
    for bad, message in ((["gamma"], "NAME=VALUE"), (["=1"], "NAME=VALUE"), (["a=1", "a=2"], "twice")):
        with pytest.raises(ValueError, match=message):
            search.parse_fixed(bad)
    del fixed["x"]
    sampler = optuna.samplers.PartialFixedSampler(fixed, optuna.samplers.RandomSampler(seed=0))
    study = optuna.create_study(sampler=sampler)
    sample = SAMPLERS["rkhs_sac"][0]
    drawn = [sample(study.ask(), 1, 1, {}) for _ in range(8)]
    assert all(d["gamma"] == pytest.approx(0.99) and d["max_centres"] == 250 for d in drawn)
    assert all(d["policy_kwargs"]["state_dependent_std"] is False for d in drawn)
    assert len({d["learning_rate"] for d in drawn}) == 8  # the other parameters are still sampled
    search.check_fixed_names(fixed, set(study.trials[0].params))
    with pytest.raises(ValueError, match=r"\['gamma'\] that the space does not sample"):
        search.check_fixed_names({"gamma": 0.99}, set(study.trials[0].params))
