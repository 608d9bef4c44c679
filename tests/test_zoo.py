"""The rl-zoo entry points (``python -m sb3_rkhs.zoo``), the Optuna sampler, and the TensorBoard tags of a zoo run.

The zoo runs are subprocesses on tiny budgets; one trained Toy agent is shared by the tests that
need one (continue training, enjoy, record_video, TensorBoard).
"""

import io
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import optuna
import pytest
from PIL import Image as PILImage
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import PaperRKHSActorCritic, RKHSActorCritic
from sb3_rkhs.common import plotting
from sb3_rkhs.hyperparams import convert_rkhs_ac_params, sample_rkhs_ac_params

ROOT = Path(__file__).resolve().parents[1]
#: the paper entries: whole episodes, so the iteration counts below are exact (10 Toy episodes of 20 steps)
CONFIG = str(ROOT / "zoo_configs" / "paper" / "rkhs2.yml")
#: the trust-region learner's entries
ZOO_CONFIG = str(ROOT / "zoo_configs" / "rkhs_ac.yml")
TOY = "rkhs/Toy-v0"
SAMPLED = {
    "one_minus_gamma",
    "gae_lambda",
    "n_steps",
    "n_epochs",
    "step_kl",
    "target_kl",
    "sigma_init",
    "sigma_lr",
    "bandwidth_scale",
    "max_centres",
    "value_batches",
    "advantage_scale",
}


def zoo(*args: str, cwd: Path) -> str:
    """Run ``python -m sb3_rkhs.zoo ARGS`` in ``cwd``, assert success, and return its stdout."""
    result = subprocess.run(
        [sys.executable, "-m", "sb3_rkhs.zoo", *args], cwd=cwd, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, f"zoo {' '.join(args)} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result.stdout


@pytest.fixture(scope="module")
def toy_run(tmp_path_factory) -> SimpleNamespace:
    """Two Toy iterations (10 episodes of 20 steps each) with TensorBoard, evaluations and a policy image per "
    "iteration."""
    root = tmp_path_factory.mktemp("zoo_toy")
    stdout = zoo(
        "train",
        "--algo",
        "rkhs2",
        "--env",
        TOY,
        "-conf",
        CONFIG,
        "-n",
        "400",
        "--seed",
        "1",
        "-tb",
        "tb",
        "-f",
        "logs",
        "--eval-freq",
        "200",
        "--eval-episodes",
        "2",
        "-params",
        "plot_interval:1",
        cwd=root,
    )
    run_dir = root / "logs" / "rkhs2" / "rkhs-Toy-v0_1"
    return SimpleNamespace(root=root, stdout=stdout, run_dir=run_dir, model_path=run_dir / "rkhs-Toy-v0.zip")


# ----------------------------------------------------------------------------- train
def test_train_uses_the_config_and_flags(toy_run):
    model = PaperRKHSActorCritic.load(toy_run.model_path)
    assert model.max_centres == 20 and model.gamma == 0.99  # the Toy entry of the YAML
    assert model.plot_interval == 1  # -params
    assert model.seed == 1 and model.num_timesteps == 400 and model._n_iterations == 2
    assert 0 < model.policy.n_centres <= 20
    evaluations = np.load(toy_run.run_dir / "evaluations.npz")  # --eval-freq 200
    assert list(evaluations["timesteps"]) == [200, 400]
    assert evaluations["results"].shape == (2, 2)
    assert (toy_run.run_dir / "rkhs-Toy-v0" / "config.yml").read_text().count("max_centres") == 1


def test_continue_training_from_a_saved_agent(toy_run):
    stdout = zoo(
        "train",
        "--algo",
        "rkhs2",
        "--env",
        TOY,
        "-conf",
        CONFIG,
        "-n",
        "200",
        "--seed",
        "2",
        "-f",
        "logs",
        "--eval-freq",
        "-1",
        "-i",
        str(toy_run.model_path),
        cwd=toy_run.root,
    )
    assert "Loading pretrained agent" in stdout
    first = PaperRKHSActorCritic.load(toy_run.model_path)
    continued = PaperRKHSActorCritic.load(toy_run.root / "logs" / "rkhs2" / "rkhs-Toy-v0_2" / "rkhs-Toy-v0.zip")
    assert continued._n_iterations == first._n_iterations + 1  # one more iteration on top of the loaded two


# ----------------------------------------------------------------------------- enjoy and record_video
def test_enjoy_runs_the_trained_agent(toy_run):
    stdout = zoo(
        "enjoy",
        "--algo",
        "rkhs2",
        "--env",
        TOY,
        "-f",
        "logs",
        "--exp-id",
        "1",
        "--no-render",
        "-n",
        "50",
        cwd=toy_run.root,
    )
    assert "Loading logs/rkhs2/rkhs-Toy-v0_1/rkhs-Toy-v0.zip" in stdout
    assert "2 Episodes" in stdout and "Mean episode length: 20.00" in stdout


def test_record_video_writes_an_mp4(toy_run):
    zoo(
        "record_video",
        "--algo",
        "rkhs2",
        "--env",
        TOY,
        "-f",
        "logs",
        "--exp-id",
        "1",
        "-n",
        "30",
        "-o",
        "videos",
        "--no-render",
        cwd=toy_run.root,
    )
    videos = list((toy_run.root / "videos").glob("*.mp4"))
    assert len(videos) == 1
    data = videos[0].read_bytes()
    assert len(data) > 1000 and data[4:8] == b"ftyp"  # an ISO media file, not an empty stub


# ----------------------------------------------------------------------------- a standard Gymnasium env
def test_pendulum_v1_train_with_params_and_enjoy(tmp_path):
    zoo(
        "train",
        "--algo",
        "rkhs2",
        "--env",
        "Pendulum-v1",
        "-conf",
        CONFIG,
        "-n",
        "200",
        "--seed",
        "1",
        "-f",
        "logs",
        "--eval-freq",
        "-1",
        "-params",
        "n_episodes:1",
        "sigma_mode:'schedule'",
        "sigma_schedule:'lin_0.5'",
        cwd=tmp_path,
    )
    model = PaperRKHSActorCritic.load(tmp_path / "logs" / "rkhs2" / "Pendulum-v1_1" / "Pendulum-v1.zip")
    assert model.n_episodes == 1 and model.num_timesteps == 200  # one 200-step episode
    assert model.sigma_mode == "schedule" and model._exploration.schedule(0.5) == pytest.approx(0.25)  # lin_0.5
    assert model.policy_kwargs == {
        "sigma_init": 1.0,
        "bandwidth": "range",
        "bandwidth_scale": 1.0,
        "linear": False,
    }  # evaluated from the YAML string
    stdout = zoo(
        "enjoy", "--algo", "rkhs2", "--env", "Pendulum-v1", "-f", "logs", "--no-render", "-n", "200", cwd=tmp_path
    )
    assert "1 Episodes" in stdout and "Mean episode length: 200.00" in stdout


# ----------------------------------------------------------------------------- hyperparameter search
def test_optimize_fills_a_shared_sqlite_study(tmp_path):
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    zoo(
        "train",
        "--algo",
        "rkhs_ac",
        "--env",
        TOY,
        "-conf",
        ZOO_CONFIG,
        "-optimize",
        "--n-trials",
        "2",
        "-n",
        "200",
        "--seed",
        "1",
        "-f",
        "logs",
        "--storage",
        storage,
        "--study-name",
        "toy",
        "--eval-episodes",
        "2",
        "--no-optim-plots",
        cwd=tmp_path,
    )
    study = optuna.load_study(study_name="toy", storage=storage)
    finished = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(finished) == 2
    # the study's report, which rl_zoo3 writes with pandas (the zoo extra installs it)
    (report,) = (tmp_path / "logs" / "rkhs_ac").glob("report_rkhs-Toy-v0_2-trials-200-*.csv")
    assert len(report.read_text().strip().splitlines()) == 3  # header and one row per trial
    for trial in finished:
        assert set(trial.params) == SAMPLED
        assert np.isfinite(trial.value) and 0.0 <= trial.value <= 20.0  # a Toy return: 20 rewards in [0, 1]


def test_optimize_trials_keep_the_entry_policy_options(tmp_path, monkeypatch):
    """A trial's model gets the entry's policy options that the search does not sample (here
    ``linear=False`` and a fixed ``bandwidth``), and the sampled ones over the entry's."""
    import rl_zoo3

    from sb3_rkhs import zoo as zoo_module

    built: list[dict] = []

    class Recording(PaperRKHSActorCritic):
        def __init__(self, *args, **kwargs):
            built.append(dict(kwargs.get("policy_kwargs") or {}))
            super().__init__(*args, **kwargs)

    monkeypatch.setitem(zoo_module.ALGOS, "rkhs2", Recording)
    monkeypatch.setitem(rl_zoo3.ALGOS, "rkhs2", Recording)
    config = tmp_path / "rkhs2.yml"
    config.write_text(
        f"{TOY}:\n  n_timesteps: 200\n  policy: 'RKHSPolicy'\n  n_episodes: 5\n"
        '  policy_kwargs: "dict(sigma_init=0.7, bandwidth=0.4, linear=False)"\n'
    )
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", sys.argv[:1])
    flags = ["-optimize", "--n-trials", "1", "-n", "200", "--seed", "1", "-f", "logs", "--eval-episodes", "2"]
    zoo_module.main(["train", "--algo", "rkhs2", "--env", TOY, "-conf", str(config), *flags, "--no-optim-plots"])
    (policy_kwargs,) = built
    assert policy_kwargs["linear"] is False and policy_kwargs["bandwidth"] == 0.4  # the entry's, not sampled
    assert policy_kwargs["sigma_init"] != 0.7  # sampled, over the entry's
    assert set(policy_kwargs) == {"linear", "bandwidth", "sigma_init", "bandwidth_scale"}
    assert zoo_module._ENTRY_POLICY_KWARGS == {}  # cleared once the study ends


def test_sampled_parameters_build_a_model():
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    for _ in range(5):
        trial = study.ask()
        params = sample_rkhs_ac_params(trial, n_actions=1, n_envs=1, additional_args={})
        assert params == convert_rkhs_ac_params(trial.params)  # what --trial-id rebuilds from the study
        # over an entry of whole episodes, the sample still sets batches of env steps
        model = RKHSActorCritic("RKHSPolicy", TOY, **{"n_episodes": 10, **params})
        assert model.policy.bandwidth_scale == params["policy_kwargs"]["bandwidth_scale"]
        assert 0.9 <= model.gamma < 1.0 and model.n_episodes is None
        assert model.max_centres == params["max_centres"] and model.n_steps == params["n_steps"]
        model.learn(2 * params["n_steps"])
        assert model.num_timesteps == 2 * params["n_steps"]


def test_register_and_usage_errors(capsys):
    import rl_zoo3
    import rl_zoo3.hyperparams_opt

    from sb3_rkhs import zoo as zoo_module

    zoo_module.register()
    assert rl_zoo3.ALGOS["rkhs_ac"] is RKHSActorCritic
    assert rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER["rkhs_ac"].__wrapped__ is sample_rkhs_ac_params
    assert rl_zoo3.hyperparams_opt.HYPERPARAMS_CONVERTER["rkhs_ac"] is convert_rkhs_ac_params
    for argv in (["bogus", "--algo", "rkhs_ac"], []):
        with pytest.raises(SystemExit) as exit_info:
            zoo_module.main(argv)
        assert exit_info.value.code == 2
        assert "record_video" in capsys.readouterr().err


# ----------------------------------------------------------------------------- TensorBoard
def test_tensorboard_holds_standard_train_and_policy_tags(toy_run):
    (event_file,) = (toy_run.root / "tb" / "rkhs-Toy-v0" / "PaperRKHSActorCritic_1").glob("events.out.tfevents.*")
    events = EventAccumulator(str(event_file), size_guidance={"scalars": 0, "images": 0, "histograms": 0})
    events.Reload()
    tags = events.Tags()
    expected = {
        "rollout/ep_rew_mean",
        "time/fps",
        "eval/mean_reward",
        "train/n_centres",
        "train/sigma_fraction",
        "train/step_size",
        "train/grad_rkhs_norm",
        "train/critic_r2",
    }
    assert expected <= set(tags["scalars"])
    assert tags["images"] == ["policy/mean_function"] and tags["histograms"] == ["policy/coef_norms"]

    images = events.Images("policy/mean_function")
    histograms = events.Histograms("policy/coef_norms")
    assert [e.step for e in images] == [200, 400] and [h.step for h in histograms] == [200, 400]  # plot_interval=1
    n_centres = {e.step: e.value for e in events.Scalars("train/n_centres")}
    for histogram in histograms:
        assert histogram.histogram_value.num == n_centres[histogram.step]  # one norm per centre

    model = PaperRKHSActorCritic.load(toy_run.model_path)
    norms = plotting.coefficient_norms(model.policy.expansion.coefs)
    assert histograms[-1].histogram_value.max == pytest.approx(norms.max())
    assert histograms[-1].histogram_value.min == pytest.approx(norms.min())
    logged = np.asarray(PILImage.open(io.BytesIO(images[-1].encoded_image_string)).convert("RGB"))
    expected_image = plotting.policy_mean_image(model.policy, model._start_state)
    assert logged.shape == expected_image.shape and logged.std() > 0
    assert np.abs(logged.astype(int) - expected_image.astype(int)).mean() < 1.0  # the final policy's picture


@pytest.mark.parametrize("key", ["rkhs_ac", "rkhs2", "para", "nat", "parac", "rkhs1"])
def test_every_controller_has_a_sampler_whose_params_build_it(key):
    from sb3_rkhs import ALGOS
    from sb3_rkhs.hyperparams import SAMPLERS

    sampler, converter = SAMPLERS[key]
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    for _ in range(3):
        trial = study.ask()
        params = sampler(trial, n_actions=1, n_envs=1, additional_args={})
        assert params == converter(trial.params)
        cls = ALGOS[key]
        model = cls(next(iter(cls.policy_aliases)), TOY, **params)
        assert model.n_episodes == params.get("n_episodes") and getattr(model, "n_steps", None) == params.get("n_steps")
        centres = params.get("n_centres", params.get("max_centres"))
        assert centres in (getattr(model, "n_centres", None), getattr(model, "max_centres", None))


# ----------------------------------------------------------------------------- config fairness
#: loop settings the paper holds equal across controllers (§4): samples, line search, σ schedule, kernel
SHARED_LOOP_KEYS = (
    "n_timesteps",
    "gamma",
    "n_episodes",
    "step_size",
    "min_ess_fraction",
    "sigma_decay",
    "bootstrap_truncated",
)
#: policy options every controller shares (the kernel and the initial exploration)
SHARED_POLICY_KEYS = ("sigma_init", "kernel", "bandwidth", "bandwidth_scale")


@pytest.mark.parametrize("comparator", ["para", "nat", "parac", "rkhs1"])
def test_comparator_configs_share_the_rkhs_ac_loop_settings(comparator):
    """The paper's fairness: the comparators' paper configs have rkhs_ac's loop, kernel and budget."""
    import yaml

    from sb3_rkhs.experiments.configs import parse_python_kwargs

    paper = ROOT / "zoo_configs" / "paper"
    reference = yaml.safe_load((paper / "rkhs2.yml").read_text())
    other = yaml.safe_load((paper / f"{comparator}.yml").read_text())
    for env_id in ("rkhs/Toy-v0", "rkhs/MountainCar-v0", "rkhs/PendulumSwingup-v0", "rkhs/Quadcopter-v0"):
        mine, theirs = reference[env_id], other.get(env_id)
        if theirs is None:  # the sweep runner then derives the entry from rkhs_ac's
            continue
        my_policy = {"kernel": "rbf", "bandwidth": "range", "bandwidth_scale": 1.0, "sigma_init": 0.5}
        my_policy.update(parse_python_kwargs(mine.get("policy_kwargs", "dict()")))
        their_policy = {"kernel": "rbf", "bandwidth": "range", "bandwidth_scale": 1.0, "sigma_init": 0.5}
        their_policy.update(parse_python_kwargs(theirs.get("policy_kwargs", "dict()")))
        budget = theirs["max_centres"] if comparator == "rkhs1" else their_policy["n_centres"]
        assert budget == mine["max_centres"], (comparator, env_id)
        for key in SHARED_LOOP_KEYS:
            assert theirs.get(key) == mine.get(key), (comparator, env_id, key)
        for key in SHARED_POLICY_KEYS:
            assert their_policy[key] == my_policy[key], (comparator, env_id, key)
