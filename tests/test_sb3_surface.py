"""SB3 behaviour that the package matches, and the traps it warns about: each test fails without its fix."""

import io
import subprocess
import warnings
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from conftest import H_TOY, TOY
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecNormalize

from sb3_rkhs import ExpFamilyRKHSActorCritic, ParametricActorCritic, RKHSActorCritic

ROOT = Path(__file__).resolve().parents[1]


class SuccessInfo(gym.Wrapper):
    """Toy with SB3's ``is_success`` in the info of each episode's last step (success: ending above 2)."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            info["is_success"] = bool(obs[0] > 2.0)
        return obs, reward, terminated, truncated, info


# ---------------------------------------------------------------------------------------- defects
def test_success_rate_is_logged(algo, tmp_path):
    model = algo(SuccessInfo(gym.make(TOY)))
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(2 * 4 * H_TOY)
    header = (tmp_path / "progress.csv").read_text().splitlines()[0].split(",")
    assert "rollout/success_rate" in header


def test_policy_save_and_load_alone(algo, tmp_path):
    model = algo()
    model.learn(2 * 4 * H_TOY)
    model.policy.save(tmp_path / "policy.pt")
    policy = type(model.policy).load(tmp_path / "policy.pt")
    obs = np.linspace(-3, 3, 7, dtype=np.float32)[:, None]
    np.testing.assert_array_equal(
        policy.predict(obs, deterministic=True)[0], model.policy.predict(obs, deterministic=True)[0]
    )
    assert type(policy) is type(model.policy) and policy.n_centres == model.policy.n_centres
    with pytest.raises(ValueError, match="not a policy saved by"):
        type(model.policy).load(tmp_path / "missing.pt")


def test_policy_device_is_the_cpu(algo):
    assert algo().policy.device == th.device("cpu")


def test_a_saved_zip_whose_policy_arrays_do_not_fit_says_so(algo, tmp_path):
    model = algo()
    model.learn(4 * H_TOY)
    model.save(tmp_path / "model.zip")
    with zipfile.ZipFile(tmp_path / "model.zip") as source:
        files = {name: source.read(name) for name in source.namelist()}

    arrays = th.load(io.BytesIO(files["policy.pth"]), weights_only=True)
    dropped = sorted(arrays)[0]
    del arrays[dropped]
    buffer = io.BytesIO()
    th.save(arrays, buffer)
    files["policy.pth"] = buffer.getvalue()
    with zipfile.ZipFile(tmp_path / "broken.zip", "w") as target:
        for name, data in files.items():
            target.writestr(name, data)
    with pytest.raises(ValueError, match=f"do not fit .*missing keys \\['{dropped}'\\]") as info:
        algo.cls.load(tmp_path / "broken.zip")
    assert "policy.optimizer" not in str(info.value)


def test_printing_the_policy_shows_its_kernel_centres_and_exploration():
    model = RKHSActorCritic("RKHSPolicy", TOY, seed=0, n_episodes=4, policy_kwargs={"bandwidth": "range"})
    model.learn(2 * 4 * H_TOY)
    text = repr(model.policy)
    assert text.startswith("RKHSPolicy(kernel='rbf', bandwidth=[0.8], n_centres=") and "sigma_action_units=[" in text
    assert "sigma_fraction_of_half_range=[" in text
    assert "(resolved from the first batch)" in repr(RKHSActorCritic("RKHSPolicy", TOY).policy)  # the "std" default
    assert "object at 0x" not in str(model.policy)
    para = repr(ParametricActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 5}).policy)
    assert "n_centres=5" in para and "centres='grid'" in para
    assert "temperature=1.0" in repr(ExpFamilyRKHSActorCritic("ExpFamilyPolicy", TOY).policy)


# ---------------------------------------------------------------------------------------- traps
def test_vec_normalize_observations_resolve_the_range_bandwidth_on_the_normalised_batch():
    env = VecNormalize(make_vec_env(TOY, n_envs=1, seed=0), norm_reward=False)
    with pytest.warns(UserWarning, match="normalises observations"):
        model = RKHSActorCritic("RKHSPolicy", env, seed=0, n_episodes=4, policy_kwargs={"bandwidth": "range"})
    assert model.policy.bandwidth is None  # not a tenth of the raw range [-4, 4]
    model.learn(4 * H_TOY)
    assert model.policy.bandwidth is not None and not np.allclose(model.policy.bandwidth, 0.8)
    # without VecNormalize the raw bounds are the policy's, and nothing is said
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        policy_kwargs = {"bandwidth": "range"}
        np.testing.assert_array_equal(
            RKHSActorCritic("RKHSPolicy", TOY, policy_kwargs=policy_kwargs).policy.bandwidth, [0.8]
        )


def test_a_gpu_device_is_refused_with_a_warning():
    with pytest.warns(UserWarning, match="computes with numpy on the CPU; device='cuda' is ignored"):
        model = RKHSActorCritic("RKHSPolicy", TOY, device="cuda")
    assert model.device == th.device("cpu")


@pytest.mark.parametrize(
    "cls, policy, kwargs, hint",
    [
        (RKHSActorCritic, "RKHSPolicy", {"learning_rate": 3e-4}, "the step size is set by the learner's step rule"),
        (RKHSActorCritic, "RKHSPolicy", {"batch_size": 64}, "n_episodes whole episodes"),
        (RKHSActorCritic, "RKHSPolicy", {"buffer_size": 100}, "no replay buffer"),
        (RKHSActorCritic, "RKHSPolicy", {"kernel": "rbf"}, "kernel is a policy option: pass policy_kwargs=dict"),
        (ParametricActorCritic, "ParametricPolicy", {"n_centres": 3}, "n_centres is a policy option"),
        (RKHSActorCritic, "RKHSPolicy", {"bogus": 1}, "bogus is not an argument of RKHSActorCritic"),
    ],
)
def test_arguments_of_other_algorithms_get_a_hint(cls, policy, kwargs, hint):
    with pytest.raises(TypeError, match=hint):
        cls(policy, TOY, **kwargs)


def test_episodes_rounded_up_to_the_envs_are_announced():
    with pytest.warns(UserWarning, match="n_episodes=10 with 4 envs.*collects 12"):
        RKHSActorCritic("RKHSPolicy", make_vec_env(TOY, n_envs=4), n_episodes=10)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RKHSActorCritic("RKHSPolicy", make_vec_env(TOY, n_envs=4), n_episodes=8)


def test_the_readme_optimize_command_writes_its_study_where_git_ignores_it():
    readme = (ROOT / "README.md").read_text()
    storages = [
        part.split("sqlite:///", 1)[1].split()[0] for part in readme.split("--storage ")[1:] if "sqlite:///" in part
    ]
    assert storages, "the README shows an -optimize command with a SQLite storage"
    if subprocess.run(["git", "-C", str(ROOT), "rev-parse"], capture_output=True).returncode != 0:
        pytest.skip("not a git checkout")
    for storage in storages:
        assert subprocess.run(["git", "-C", str(ROOT), "check-ignore", "-q", storage]).returncode == 0, storage
