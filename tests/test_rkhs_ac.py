"""Stable-Baselines3 behaviour of RKHSActorCritic: learn, callbacks, counting, logging, save/load, seeding."""

import glob
import os

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
    StopTrainingOnRewardThreshold,
)
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import RKHSActorCritic

TOY = "rkhs/Toy-v0"
H_TOY = 20


def make_model(env=TOY, **kwargs) -> RKHSActorCritic:
    kwargs.setdefault("seed", 0)
    kwargs.setdefault("n_episodes", 4)
    return RKHSActorCritic("RKHSPolicy", env, **kwargs)


class StepRecorder(BaseCallback):
    """Records every reward and the step counter, and can stop training at a given call."""

    def __init__(self, stop_at: int | None = None) -> None:
        super().__init__()
        self.stop_at = stop_at
        self.rewards: list[float] = []
        self.counts: list[int] = []
        self.rollouts = 0

    def _on_rollout_end(self) -> None:
        self.rollouts += 1

    def _on_step(self) -> bool:
        self.rewards.extend(np.asarray(self.locals["rewards"], dtype=float).tolist())
        self.counts.append(self.model.num_timesteps)
        assert "dones" in self.locals
        return self.stop_at is None or self.n_calls < self.stop_at


def test_learn_counts_every_step_and_calls_callbacks():
    model = make_model()
    recorder = StepRecorder()
    model.learn(3 * 4 * H_TOY, callback=CallbackList([recorder]), log_interval=1)
    # whole iterations of 4 episodes of 20 steps; the callback saw each step once, in order
    assert model.num_timesteps == 3 * 4 * H_TOY
    assert recorder.counts == list(range(1, model.num_timesteps + 1))
    assert recorder.rollouts == 3


def test_line_search_steps_count_in_num_timesteps():
    model = make_model(step_size="line_search", n_step_candidates=3, line_search_episodes=1, n_episodes=2)
    recorder = StepRecorder()
    model.learn(1, callback=recorder)
    # one iteration: 2 rollout episodes + 3 candidates x 1 episode, all of 20 steps
    assert model.num_timesteps == (2 + 3) * H_TOY == len(recorder.counts)
    assert model._line_search_timesteps == 3 * H_TOY


def test_callback_returning_false_stops_training():
    model = make_model()
    recorder = StepRecorder(stop_at=30)
    model.learn(10_000, callback=recorder)
    assert model.num_timesteps == 30


def test_eval_callback_with_reward_threshold_stops_early(tmp_path):
    eval_env = Monitor(gym.make(TOY))
    stop = StopTrainingOnRewardThreshold(reward_threshold=3.0, verbose=0)
    eval_cb = EvalCallback(eval_env, callback_on_new_best=stop, eval_freq=4 * H_TOY, n_eval_episodes=3, verbose=0, log_path=str(tmp_path))
    model = make_model()
    model.learn(20_000, callback=eval_cb)
    assert model.num_timesteps < 20_000
    assert eval_cb.best_mean_reward >= 3.0


def test_checkpoint_callback_files_load_and_predict(tmp_path):
    model = make_model()
    model.learn(3 * 4 * H_TOY, callback=CheckpointCallback(save_freq=4 * H_TOY, save_path=str(tmp_path), name_prefix="ck"))
    files = sorted(glob.glob(str(tmp_path / "ck_*_steps.zip")))
    assert len(files) == 3
    loaded = RKHSActorCritic.load(files[-1])
    action, _ = loaded.predict(np.zeros(1, dtype=np.float32), deterministic=True)
    assert action.shape == (1,) and np.all(np.isfinite(action))


def test_progress_bar_and_continued_learning():
    model = make_model()
    model.learn(4 * H_TOY, progress_bar=True)
    model.learn(4 * H_TOY, reset_num_timesteps=False, progress_bar=True)
    assert model.num_timesteps == 2 * 4 * H_TOY
    model.learn(4 * H_TOY)  # reset_num_timesteps=True restarts the counter
    assert model.num_timesteps == 4 * H_TOY


def test_logger_outputs_and_tensorboard_tags(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = make_model(tensorboard_log=str(tmp_path))
    model.set_logger(configure(str(tmp_path / "log"), ["stdout", "csv", "tensorboard"]))
    model.learn(3 * 4 * H_TOY, log_interval=1)
    csv = (tmp_path / "log" / "progress.csv").read_text().splitlines()
    header = csv[0].split(",")
    for key in ("rollout/ep_rew_mean", "train/n_centres", "train/critic_r2", "time/fps"):
        assert key in header
    assert len(csv) == 1 + 3
    events = glob.glob(str(tmp_path / "log" / "events.out.tfevents.*"))
    assert events
    acc = EventAccumulator(events[0])
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    expected = {
        "rollout/ep_rew_mean",
        "train/n_centres",
        "train/sigma",
        "train/step_size",
        "train/grad_rkhs_norm",
        "train/critic_r2",
        "time/fps",
    }
    assert expected <= tags, expected - tags


def test_tensorboard_log_argument_writes_event_file(tmp_path):
    model = make_model(tensorboard_log=str(tmp_path))
    model.learn(4 * H_TOY, tb_log_name="toy_run")
    assert glob.glob(str(tmp_path / "toy_run_1" / "events.out.tfevents.*"))


@pytest.mark.parametrize("with_env", [False, True])
def test_save_load_gives_identical_predictions(tmp_path, with_env):
    model = make_model()
    model.learn(5 * 4 * H_TOY)
    assert model.policy.n_centres > 0
    path = tmp_path / "model.zip"
    model.save(path)
    loaded = RKHSActorCritic.load(path, env=gym.make(TOY) if with_env else None)
    obs = np.linspace(-4, 4, 50, dtype=np.float32)[:, None]
    a0, _ = model.predict(obs, deterministic=True)
    a1, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a0, a1)
    np.testing.assert_array_equal(model.policy.sigma, loaded.policy.sigma)
    assert loaded.policy.n_centres == model.policy.n_centres
    if with_env:
        loaded.learn(4 * H_TOY, reset_num_timesteps=False)
        assert loaded.num_timesteps == model.num_timesteps + 4 * H_TOY


def test_evaluate_policy_works():
    model = make_model()
    model.learn(4 * H_TOY)
    mean, std = evaluate_policy(model, Monitor(gym.make(TOY)), n_eval_episodes=3)
    assert np.isfinite(mean) and 0 <= mean <= H_TOY


def test_same_seed_identical_curve_and_different_seed_differs():
    def curve(seed):
        recorder = StepRecorder()
        model = make_model(seed=seed)
        model.learn(4 * 4 * H_TOY, callback=recorder)
        return np.array(recorder.rewards), model.policy.expansion.coefs

    r0, c0 = curve(7)
    r1, c1 = curve(7)
    r2, _ = curve(8)
    np.testing.assert_array_equal(r0, r1)
    np.testing.assert_array_equal(c0, c1)
    assert not np.array_equal(r0, r2)


def test_multiple_envs_collect_whole_episodes():
    env = make_vec_env(TOY, n_envs=2, seed=0)
    model = RKHSActorCritic("RKHSPolicy", env, n_episodes=3, seed=0)
    recorder = StepRecorder()
    model.learn(1, callback=recorder)
    # 3 episodes round up to 2 per env; both envs step together for 2 x 20 steps
    assert model.num_timesteps == 2 * 2 * H_TOY
    assert recorder.counts[-1] == model.num_timesteps


def test_gymnasium_pendulum_v1():
    model = RKHSActorCritic("RKHSPolicy", "Pendulum-v1", n_episodes=2, seed=0, max_centres=20)
    model.learn(3 * 2 * 200)
    assert model.num_timesteps == 3 * 2 * 200
    assert 0 < model.policy.n_centres <= 20
    action, _ = model.predict(np.array([1.0, 0.0, 0.0], dtype=np.float32))
    assert action.shape == (1,) and -2.0 <= action[0] <= 2.0


def test_predict_single_and_batch_and_clips():
    model = make_model()
    model.policy.sigma = np.array([50.0])  # huge noise: samples must still be clipped to [-1, 1]
    single, state = model.predict(np.array([0.5], dtype=np.float32))
    batch, _ = model.predict(np.zeros((7, 1), dtype=np.float32))
    assert single.shape == (1,) and state is None
    assert batch.shape == (7, 1)
    assert np.all(np.abs(batch) <= 1.0) and np.abs(single[0]) <= 1.0
    assert batch.dtype == np.float32


def test_unsupported_action_space_raises_at_construction():
    with pytest.raises(ValueError, match="Box action space"):
        RKHSActorCritic("RKHSPolicy", "CartPole-v1")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gamma": 1.5}, "gamma must be in"),
        ({"gamma": 0.0}, "gamma must be in"),
        ({"n_episodes": 0}, "n_episodes must be an integer"),
        ({"max_centres": 0}, "max_centres must be an integer"),
        ({"n_step_candidates": 0}, "n_step_candidates must be an integer"),
        ({"sigma_init": -0.1}, "sigma_init must be positive"),
        ({"sigma_decay": 0.0}, "sigma_decay must be in"),
        ({"step_size": "bogus"}, "step_size must be one of"),
        ({"critic": "svm"}, "critic must be one of"),
        ({"tolerance": 2.0}, "tolerance is a relative KMP tolerance"),
        ({"policy_kwargs": {"bandwidth": -1.0}}, "bandwidth"),
        ({"policy_kwargs": {"bandwidth": [1.0, 2.0]}}, "bandwidth"),
        ({"policy_kwargs": {"kernel": "cosine"}}, "unknown kernel"),
        ({"policy_kwargs": {"B": [[1.0, 0.0], [0.0, 1.0]]}}, "B"),
        ({"policy_kwargs": {"B": [[-1.0]]}}, "B"),
    ],
)
def test_bad_hyperparameters_raise_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_model(**kwargs)


def test_learns_toy_quickly():
    """Learning smoke test: the defaults reach 90% of Toy's optimum (16.96) within 4,000 env steps."""
    model = RKHSActorCritic("RKHSPolicy", TOY, seed=1)
    model.learn(4_000)
    eval_env = Monitor(gym.make(TOY))
    eval_env.reset(seed=123)
    mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True)
    assert mean >= 0.9 * 16.96


def test_fixed_and_scheduled_step_sizes_and_sigma_modes():
    for kwargs in (
        {"step_size": 0.1},
        {"step_size": "lin_0.2"},
        {"sigma_mode": "schedule", "sigma_init": "lin_0.5"},
        {"sigma_mode": "gradient"},
        {"gradient": "natural"},
        {"critic": "kmp", "critic_max_centres": 30},
        {"baseline": "constant"},
    ):
        model = make_model(**kwargs)
        model.learn(2 * 4 * H_TOY)
        assert np.all(np.isfinite(model.policy.expansion.coefs)), kwargs
        assert np.all(model.policy.sigma > 0), kwargs


def test_sigma_schedule_follows_linear_schedule():
    model = make_model(sigma_mode="schedule", sigma_init="lin_0.5", sigma_min=0.01)
    model.learn(5 * 4 * H_TOY)
    # after the last iteration the remaining progress is 0: lin_0.5 gives 0, floored at sigma_min
    np.testing.assert_allclose(model.policy.sigma, 0.01 * model.policy.action_half_range)


def test_sigma_decay_is_geometric_and_floored():
    model = make_model(sigma_init=0.5, sigma_decay=0.5, sigma_min=0.1)
    model.learn(1)
    np.testing.assert_allclose(model.policy.sigma, [0.25])
    model.learn(2 * 4 * H_TOY)
    np.testing.assert_allclose(model.policy.sigma, [0.1])


def test_checkpoint_files_exist_after_crash(tmp_path):
    class Crash(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps >= 3 * 4 * H_TOY:
                raise RuntimeError("simulated crash")
            return True

    model = make_model()
    callbacks = CallbackList([CheckpointCallback(save_freq=4 * H_TOY, save_path=str(tmp_path), name_prefix="ck"), Crash()])
    with pytest.raises(RuntimeError, match="simulated crash"):
        model.learn(10_000, callback=callbacks)
    files = sorted(glob.glob(os.path.join(tmp_path, "ck_*_steps.zip")))
    assert files
    loaded = RKHSActorCritic.load(files[-1])
    assert np.all(np.isfinite(loaded.predict(np.zeros((3, 1), dtype=np.float32), deterministic=True)[0]))
