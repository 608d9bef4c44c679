"""Stable-Baselines3 behaviour, for every controller: learn, callbacks, step counting, logging,
save/load, evaluation, seeding and vectorised envs (the ``algo`` fixture is in conftest.py)."""

import glob
import os

import gymnasium as gym
import numpy as np
import pytest
from conftest import H_TOY, TOY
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

from sb3_rkhs import ExpFamilyRKHSActorCritic, PaperRKHSActorCritic, RKHSActorCritic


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


def test_learn_counts_every_step_and_calls_callbacks(algo):
    model = algo()
    recorder = StepRecorder()
    model.learn(3 * 4 * H_TOY, callback=CallbackList([recorder]), log_interval=1)
    # whole iterations of 4 episodes of 20 steps; the callback saw each step once, in order
    assert model.num_timesteps == 3 * 4 * H_TOY
    assert recorder.counts == list(range(1, model.num_timesteps + 1))
    assert recorder.rollouts == 3


def test_line_search_steps_count_in_num_timesteps(algo):
    model = algo(step_size="line_search", n_step_candidates=3, line_search_episodes=1, n_episodes=2)
    recorder = StepRecorder()
    model.learn(1, callback=recorder)
    # one iteration: 2 rollout episodes + 3 candidates x 1 episode, all of 20 steps
    assert model.num_timesteps == (2 + 3) * H_TOY == len(recorder.counts)
    assert model._line_search_timesteps == 3 * H_TOY


def test_callback_returning_false_stops_training(algo):
    model = algo()
    recorder = StepRecorder(stop_at=30)
    model.learn(10_000, callback=recorder)
    assert model.num_timesteps == 30


def test_eval_callback_with_reward_threshold_stops_early(algo, tmp_path):
    eval_env = Monitor(gym.make(TOY))
    stop = StopTrainingOnRewardThreshold(reward_threshold=3.0, verbose=0)
    eval_cb = EvalCallback(
        eval_env, callback_on_new_best=stop, eval_freq=4 * H_TOY, n_eval_episodes=3, verbose=0, log_path=str(tmp_path)
    )
    model = algo()
    model.learn(20_000, callback=eval_cb)
    assert model.num_timesteps < 20_000
    assert eval_cb.best_mean_reward >= 3.0


def test_checkpoint_callback_files_load_and_predict(algo, tmp_path):
    model = algo()
    model.learn(
        3 * 4 * H_TOY, callback=CheckpointCallback(save_freq=4 * H_TOY, save_path=str(tmp_path), name_prefix="ck")
    )
    files = sorted(glob.glob(str(tmp_path / "ck_*_steps.zip")))
    assert len(files) == 3
    loaded = algo.cls.load(files[-1])
    action, _ = loaded.predict(np.zeros(1, dtype=np.float32), deterministic=True)
    assert action.shape == (1,) and np.all(np.isfinite(action))


def test_progress_bar_and_continued_learning(algo):
    model = algo()
    model.learn(4 * H_TOY, progress_bar=True)
    model.learn(4 * H_TOY, reset_num_timesteps=False, progress_bar=True)
    assert model.num_timesteps == 2 * 4 * H_TOY
    model.learn(4 * H_TOY)  # reset_num_timesteps=True restarts the counter
    assert model.num_timesteps == 4 * H_TOY


def test_logger_outputs_and_tensorboard_tags(algo, tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = algo(tensorboard_log=str(tmp_path))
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
    expected = {"rollout/ep_rew_mean", "train/n_centres", "train/critic_r2", "time/fps"}
    # the line searches log their step; the trust region its number of steps and their KL
    trust_region = isinstance(model, RKHSActorCritic)
    expected |= {"train/n_epochs", "train/approx_kl"} if trust_region else {"train/step_size"}
    # each representation logs the norms of its own geometry and its own exploration scale
    own = {
        RKHSActorCritic: {"train/sigma_fraction", "train/grad_rkhs_norm", "train/h_rkhs_norm"},
        PaperRKHSActorCritic: {"train/sigma_fraction", "train/grad_rkhs_norm", "train/h_rkhs_norm"},
        ExpFamilyRKHSActorCritic: {"train/temperature", "train/grad_rkhs_norm", "train/f_rkhs_norm"},
    }.get(algo.cls, {"train/sigma_fraction", "train/grad_norm", "train/weight_norm"})
    assert expected | own <= tags, (expected | own) - tags
    assert not ({"train/sigma_fraction", "train/temperature", "train/grad_norm", "train/grad_rkhs_norm"} - own) & tags


def test_tensorboard_log_argument_writes_event_file(algo, tmp_path):
    model = algo(tensorboard_log=str(tmp_path))
    model.learn(4 * H_TOY, tb_log_name="toy_run")
    assert glob.glob(str(tmp_path / "toy_run_1" / "events.out.tfevents.*"))


@pytest.mark.reproducibility
@pytest.mark.parametrize("with_env", [False, True])
def test_save_load_gives_identical_predictions(algo, tmp_path, with_env):
    model = algo()
    model.learn(5 * 4 * H_TOY)
    assert model.policy.n_centres > 0
    path = tmp_path / "model.zip"
    model.save(path)
    loaded = algo.cls.load(path, env=gym.make(TOY) if with_env else None)
    obs = np.linspace(-4, 4, 50, dtype=np.float32)[:, None]
    a0, _ = model.predict(obs, deterministic=True)
    a1, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a0, a1)
    np.testing.assert_array_equal(model.policy.sigma, loaded.policy.sigma)
    assert loaded.policy.n_centres == model.policy.n_centres
    if with_env:
        loaded.learn(4 * H_TOY, reset_num_timesteps=False)
        assert loaded.num_timesteps == model.num_timesteps + 4 * H_TOY


def test_evaluate_policy_works(algo):
    model = algo()
    model.learn(4 * H_TOY)
    mean, std = evaluate_policy(model, Monitor(gym.make(TOY)), n_eval_episodes=3)
    assert np.isfinite(mean) and 0 <= mean <= H_TOY


@pytest.mark.reproducibility
def test_same_seed_identical_curve_and_different_seed_differs(algo):
    def curve(seed):
        recorder = StepRecorder()
        model = algo(seed=seed)
        model.learn(4 * 4 * H_TOY, callback=recorder)
        return np.array(recorder.rewards), model.policy.state_dict()

    r0, p0 = curve(7)
    r1, p1 = curve(7)
    r2, _ = curve(8)
    np.testing.assert_array_equal(r0, r1)
    assert p0.keys() == p1.keys()
    for key in p0:
        np.testing.assert_array_equal(p0[key].numpy(), p1[key].numpy())
    assert not np.array_equal(r0, r2)


def test_multiple_envs_collect_whole_episodes(algo):
    env = make_vec_env(TOY, n_envs=2, seed=0)
    model = algo(env, n_episodes=3)
    recorder = StepRecorder()
    model.learn(1, callback=recorder)
    # 3 episodes round up to 2 per env; both envs step together for 2 x 20 steps
    assert model.num_timesteps == 2 * 2 * H_TOY
    assert recorder.counts[-1] == model.num_timesteps


def test_gymnasium_pendulum_v1(algo):
    model = algo("Pendulum-v1", n_episodes=2)
    model.learn(3 * 2 * 200)
    assert model.num_timesteps == 3 * 2 * 200
    assert model.policy.n_centres > 0
    action, _ = model.predict(np.array([1.0, 0.0, 0.0], dtype=np.float32))
    assert action.shape == (1,) and -2.0 <= action[0] <= 2.0


def test_predict_single_and_batch_and_clips(algo):
    model = algo()
    model.policy.sigma = np.array([50.0])  # huge noise: samples must still be clipped to [-1, 1]
    single, state = model.predict(np.array([0.5], dtype=np.float32))
    batch, _ = model.predict(np.zeros((7, 1), dtype=np.float32))
    assert single.shape == (1,) and state is None
    assert batch.shape == (7, 1)
    assert np.all(np.abs(batch) <= 1.0) and np.abs(single[0]) <= 1.0
    assert batch.dtype == np.float32


def test_unsupported_action_space_raises_at_construction(algo):
    with pytest.raises(ValueError, match="Box action space"):
        algo("CartPole-v1")


def test_checkpoint_files_exist_after_crash(algo, tmp_path):
    class Crash(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps >= 3 * 4 * H_TOY:
                raise RuntimeError("simulated crash")
            return True

    model = algo()
    callbacks = CallbackList(
        [CheckpointCallback(save_freq=4 * H_TOY, save_path=str(tmp_path), name_prefix="ck"), Crash()]
    )
    with pytest.raises(RuntimeError, match="simulated crash"):
        model.learn(10_000, callback=callbacks)
    files = sorted(glob.glob(os.path.join(tmp_path, "ck_*_steps.zip")))
    assert files
    loaded = algo.cls.load(files[-1])
    assert np.all(np.isfinite(loaded.predict(np.zeros((3, 1), dtype=np.float32), deterministic=True)[0]))
