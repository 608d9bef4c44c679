"""Reliability, for every controller: bad input gets a clear error and leaves the model usable,
a misbehaving env stops training cleanly, interrupted and resumed runs stay consistent."""

import io
import logging
import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from conftest import H_TOY, TOY
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList

from sb3_rkhs import PaperRKHSActorCritic, RKHSActorCritic
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel
from sb3_rkhs.matching_pursuit import matching_pursuit


class SpacesEnv(gym.Env):
    """A do-nothing env with the given spaces, for construction-time checks."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space) -> None:
        self.observation_space = observation_space
        self.action_space = action_space

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, True, {}


BOX1 = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)


@pytest.mark.parametrize(
    "observation_space, action_space, match",
    [
        (BOX1, spaces.Discrete(3), "Box action space"),
        (BOX1, spaces.MultiDiscrete([2, 3]), "Box action space"),
        (BOX1, spaces.Dict({"a": BOX1}), "Box action space"),
        (BOX1, spaces.Box(-np.inf, np.inf, shape=(1,), dtype=np.float32), "finite bounds"),
        (spaces.Discrete(4), BOX1, "Box observation space"),
        (spaces.Dict({"x": BOX1}), BOX1, "FlattenObservation"),
    ],
)
def test_unsupported_spaces_raise_at_construction(algo, observation_space, action_space, match):
    with pytest.raises(ValueError, match=match):
        algo(SpacesEnv(observation_space, action_space))


def test_flattened_dict_observations_work(algo):
    env = gym.wrappers.FlattenObservation(SpacesEnv(spaces.Dict({"x": BOX1, "y": BOX1}), BOX1))
    model = algo(env)
    action, _ = model.predict(np.zeros(2, dtype=np.float32))
    assert action.shape == (1,)


# ---------------------------------------------------------------------------------------- predict
def trained(algo, **kwargs):
    model = algo(**kwargs)
    model.learn(2 * 4 * H_TOY)
    return model


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros(3, dtype=np.float32), r"observation has shape \(3,\), expected \(1,\)"),
        (np.zeros((2, 2), dtype=np.float32), r"observation has shape \(2, 2\), expected \(1,\)"),
        (np.array(["abc"]), "could not be converted to float64"),
        (np.array([np.nan], dtype=np.float32), "NaN or inf"),
        (np.array([[0.0], [np.inf]], dtype=np.float32), "NaN or inf"),
    ],
)
def test_predict_rejects_bad_observations_and_stays_usable(algo, bad, match):
    model = trained(algo)
    good = np.array([0.5], dtype=np.float32)
    before, _ = model.predict(good, deterministic=True)
    with pytest.raises(ValueError, match=match):
        model.predict(bad)
    after, _ = model.predict(good, deterministic=True)
    np.testing.assert_array_equal(before, after)


# ---------------------------------------------------------------------------------------- load
def test_load_truncated_zip_raises_clear_error(algo, tmp_path):
    model = trained(algo)
    path = tmp_path / "model.zip"
    model.save(path)
    data = path.read_bytes()
    for cut in (len(data) // 2, len(data) - 30):
        truncated = tmp_path / f"cut{cut}.zip"
        truncated.write_bytes(data[:cut])
        with pytest.raises(ValueError, match=r"truncated, corrupt|wasn't a zip-file"):
            algo.cls.load(truncated)


def test_load_zip_from_another_algorithm_raises_clear_error(algo, tmp_path):
    PPO("MlpPolicy", "Pendulum-v1", n_steps=64, batch_size=64).save(tmp_path / "ppo.zip")
    with pytest.raises(ValueError, match="another algorithm") as info:
        algo.cls.load(tmp_path / "ppo.zip")
    assert "policy.optimizer" not in str(info.value)


def test_set_parameters_with_missing_or_extra_keys_raises_and_keeps_model(algo):
    model = trained(algo)
    obs = np.linspace(-3, 3, 11, dtype=np.float32)[:, None]
    before, _ = model.predict(obs, deterministic=True)
    state = model.policy.state_dict()
    missing = dict(state)
    missing.pop(next(iter(missing)))
    extra = {**state, "bogus": th.zeros(1)}
    for params, match in (
        ({"policy": missing}, "missing keys"),
        ({"policy": extra}, "unexpected keys"),
        ({"policy": state, "policy.optimizer": {}}, "another algorithm"),
    ):
        with pytest.raises(ValueError, match=match) as info:
            model.set_parameters(params)
        assert "KeyError" not in str(info.value)
    after, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(before, after)


def test_set_parameters_with_mismatched_shapes_raises_and_keeps_model(algo):
    model = trained(algo)
    obs = np.linspace(-3, 3, 11, dtype=np.float32)[:, None]
    before, _ = model.predict(obs, deterministic=True)
    state = model.policy.state_dict()
    for key, value in state.items():
        if value.ndim >= 1 and value.numel() > 0:
            broken = dict(state)
            broken[key] = th.zeros((*tuple(value.shape[:-1]), value.shape[-1] + 1), dtype=value.dtype)
            with pytest.raises(ValueError):
                model.set_parameters({"policy": broken})
    nan_state = {k: (v * np.nan if v.numel() else v) for k, v in state.items()}
    with pytest.raises(ValueError):
        model.set_parameters({"policy": nan_state})
    after, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(before, after)


def test_load_from_file_like_round_trips(algo):
    model = trained(algo)
    buffer = io.BytesIO()
    model.save(buffer)
    buffer.seek(0)
    loaded = algo.cls.load(buffer)
    obs = np.linspace(-3, 3, 5, dtype=np.float32)[:, None]
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    assert zipfile.is_zipfile(io.BytesIO(buffer.getvalue()))


# ---------------------------------------------------------------------------------------- misbehaving env
class NaNAfter(gym.Wrapper):
    """Returns a NaN reward (or observation) from the ``at``-th step on."""

    def __init__(self, env: gym.Env, at: int, where: str) -> None:
        super().__init__(env)
        self.at, self.where, self.count = at, where, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.count += 1
        if self.count >= self.at:
            if self.where == "reward":
                reward = float("nan")
            else:
                obs = np.full_like(obs, np.nan)
        return obs, reward, terminated, truncated, info


class SnapshotAtRolloutStart(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.snapshot = None

    def _on_rollout_start(self) -> None:
        self.snapshot = {k: v.clone() for k, v in self.model.policy.state_dict().items()}

    def _on_step(self) -> bool:
        return True


@pytest.mark.parametrize("where", ["reward", "observation"])
def test_nan_from_env_stops_training_and_keeps_policy(algo, where, tmp_path):
    at = 3 * 4 * H_TOY + 7  # in the fourth iteration
    model = algo(NaNAfter(gym.make(TOY), at=at, where=where))
    snap = SnapshotAtRolloutStart()
    with pytest.raises(ValueError, match=rf"non-finite .* at env step {at}\b"):
        model.learn(10 * 4 * H_TOY, callback=snap)
    state = model.policy.state_dict()
    assert state.keys() == snap.snapshot.keys()
    for key in state:
        np.testing.assert_array_equal(state[key].numpy(), snap.snapshot[key].numpy())
    model.save(tmp_path / "after_nan.zip")
    loaded = algo.cls.load(tmp_path / "after_nan.zip")
    action, _ = loaded.predict(np.array([0.0], dtype=np.float32), deterministic=True)
    assert np.all(np.isfinite(action))


# ---------------------------------------------------------------------------------------- interruption and resume
class Recorder(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.rewards: list[float] = []

    def _on_step(self) -> bool:
        self.rewards.extend(np.asarray(self.locals["rewards"], dtype=float).tolist())
        return True


@pytest.mark.reproducibility
def test_resume_equals_uninterrupted(algo, tmp_path):
    """Guarantee (n_envs = 1, DummyVecEnv, batches of whole episodes): N steps, save, load, N more ==
    2N steps in one go. Batches of n_steps continue the env's running episode, whose state a saved
    model does not hold (as with SB3's PPO), so the guarantee is for episode batches only."""
    if not algo.episodes:
        pytest.skip("batches of n_steps continue the env's running episode, which a saved model does not hold")
    n = 3 * 4 * H_TOY
    whole = algo(gym.make(TOY), seed=5)
    rec_whole = Recorder()
    whole.learn(2 * n, callback=rec_whole)

    first = algo(gym.make(TOY), seed=5)
    rec_first = Recorder()
    first.learn(n, callback=rec_first)
    first.save(tmp_path / "half.zip")
    second = algo.cls.load(tmp_path / "half.zip", env=gym.make(TOY))
    rec_second = Recorder()
    second.learn(n, callback=rec_second, reset_num_timesteps=False)

    np.testing.assert_array_equal(rec_whole.rewards, rec_first.rewards + rec_second.rewards)
    assert second.num_timesteps == whole.num_timesteps
    a, b = whole.policy.state_dict(), second.policy.state_dict()
    for key in a:
        np.testing.assert_array_equal(a[key].numpy(), b[key].numpy())


def test_keyboard_interrupt_leaves_consistent_model(algo, tmp_path):
    class Interrupt(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps == 2 * 4 * H_TOY + 11:
                raise KeyboardInterrupt
            return True

    model = algo()
    with pytest.raises(KeyboardInterrupt):
        model.learn(10 * 4 * H_TOY, callback=Interrupt())
    model.save(tmp_path / "interrupted.zip")
    loaded = algo.cls.load(tmp_path / "interrupted.zip", env=gym.make(TOY))
    obs = np.linspace(-3, 3, 7, dtype=np.float32)[:, None]
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    loaded.learn(4 * H_TOY)  # and training goes on
    assert loaded.num_timesteps == 4 * H_TOY


class ZeroReward(gym.Wrapper):
    def step(self, action):
        obs, _, terminated, truncated, info = self.env.step(action)
        return obs, 0.0, terminated, truncated, info


def test_all_zero_advantages_give_no_step_and_no_nan(algo):
    """Zero rewards make every return and advantage zero: the gradient is zero, the policy does not move."""
    model = algo(ZeroReward(gym.make(TOY)))
    states = np.linspace(-4, 4, 17, dtype=np.float32)[:, None]
    before, _ = model.predict(states, deterministic=True)
    model.learn(2 * 4 * H_TOY)
    for value in model.policy.state_dict().values():
        assert np.all(np.isfinite(value.numpy()))
    np.testing.assert_array_equal(model.predict(states, deterministic=True)[0], before)


# ------------------------------------------------------------------------------ numerical robustness (hypothesis)
finite = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False, width=64)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(finite, min_size=2, max_size=8),
    st.floats(min_value=1e-6, max_value=1e3),
    st.floats(min_value=1e-6, max_value=10.0),
)
def test_gaussian_log_prob_is_finite_down_to_tiny_sigma(values, bandwidth, sigma):
    from sb3_rkhs.rkhs_ac.policies import RKHSPolicy

    box = spaces.Box(-5.0, 5.0, shape=(1,), dtype=np.float32)
    policy = RKHSPolicy(box, spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32), bandwidth=bandwidth)
    x = np.asarray(values)[:, None]
    policy.expansion = KernelExpansion(policy.kernel, x, np.ones_like(x))
    policy.sigma = np.array([sigma])
    log_p = policy.log_prob(x, np.clip(x, -1, 1))
    assert np.all(np.isfinite(log_p))
    assert np.all(np.isfinite(policy.score(x, np.clip(x, -1, 1))))


@settings(max_examples=40, deadline=None)
@given(
    st.integers(min_value=1, max_value=12),
    st.integers(min_value=0, max_value=10_000),
    st.floats(min_value=1e-3, max_value=10.0),
    st.booleans(),
)
def test_full_expansion_stays_within_budget_after_update(budget, seed, bandwidth, duplicates):
    """The controllers' step h + η g, sparsified back to the budget, stays within it and finite."""
    rng = np.random.default_rng(seed)
    sparsifier = KernelSparsification()
    sparsifier.max_centres, sparsifier.tolerance, sparsifier._rng = budget, 0.0, rng
    sparsifier.kmp_max_points, sparsifier.kmp_max_candidates = 2000, 1000
    kernel = SeparableKernel(ScalarKernel("rbf", bandwidth), action_dim=2)
    centres = rng.uniform(-2, 2, (budget, 3))
    h = KernelExpansion(kernel, centres, rng.normal(size=(budget, 2)))
    new = centres[:3] if duplicates else rng.uniform(-2, 2, (7, 3))
    g = KernelExpansion(kernel, new, rng.normal(size=(new.shape[0], 2)))
    updated = sparsifier._sparse_step(h, g, 0.3, rng.uniform(-2, 2, (20, 3)))
    assert updated.n_centres <= budget
    assert np.all(np.isfinite(updated.coefs))


def test_kmp_says_in_the_log_when_it_drops_dependent_columns(caplog):
    x = np.repeat(np.linspace(-1, 1, 5)[:, None], 3, axis=0)  # every point three times
    G = ScalarKernel("rbf", 0.5)(x, x)
    with caplog.at_level(logging.INFO, logger="sb3_rkhs.matching_pursuit"):
        result = matching_pursuit(G, np.sin(x), max_atoms=15)
    assert np.all(np.isfinite(result.coefs))
    assert result.dependent.size > 0
    assert any("dependent" in record.getMessage() for record in caplog.records)


# ---------------------------------------------------------------------------------------- bounded memory
def test_the_critic_on_a_subset_of_a_large_batch_equals_the_direct_computation(paper_algo):
    """Past critic_max_points, the critic is fitted on a random subset and evaluated on the whole
    batch in chunks: the advantages equal K(all, subset) β computed in one piece."""
    model = paper_algo(critic_max_points=30)
    model.learn(4 * H_TOY)  # resolves the kernel on a first batch
    callback = CallbackList([])
    callback.init_callback(model)
    batch = model.collect_rollouts(callback)
    model._prepare_policy(batch)
    returns = np.random.default_rng(0).normal(size=batch.n_steps)
    points = np.sort(np.random.default_rng(1).choice(batch.n_steps, 30, replace=False))
    factors = model._compatible_factors(batch)
    critic, state_gram = model._estimator, model.policy.state_gram
    fit = critic._fit_on_points(batch, factors, state_gram, returns, points, model._rng)
    obs = batch.observations
    sub = critic._fit(
        state_gram(obs[points]), factors.gram(points, points, state_gram(obs[points])), returns[points], model._rng
    )
    cross = state_gram(obs, obs[points])
    np.testing.assert_allclose(
        fit.advantages, factors.gram(np.arange(batch.n_steps), points, cross) @ sub.weights, rtol=1e-10, atol=1e-12
    )
    np.testing.assert_allclose(fit.values, sub.value_mean + cross @ sub.weights, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fit.advantages[points], sub.advantages, rtol=1e-9, atol=1e-12)
    assert np.count_nonzero(fit.weights) <= 30 and np.all(
        fit.weights[np.setdiff1d(np.arange(batch.n_steps), points)] == 0
    )
    # and a learning run with it stays finite
    model.learn(2 * 4 * H_TOY)
    assert all(np.all(np.isfinite(v.numpy())) for v in model.policy.state_dict().values())


def test_a_critic_too_large_for_the_machine_is_refused_before_any_allocation():
    with pytest.raises(
        ValueError, match=r"critic_max_points=10000000 would need about .* GiB .* more than this machine's"
    ):
        PaperRKHSActorCritic("RKHSPolicy", TOY, critic_max_points=10_000_000)


def test_a_batch_too_large_for_the_machine_is_refused_before_its_value_and_basis_arrays(monkeypatch):
    """The value function's features (N × M) and the trust region's basis (N × p) grow with the batch:
    on a machine too small for them, learn() raises a ValueError naming the setting before any of
    them is formed (here an 8 MiB machine, so that a 2000-step batch is enough to exceed it)."""
    from sb3_rkhs.common import validation

    monkeypatch.setattr(validation, "physical_memory", lambda: 8 * 2**20)
    formed = []
    original = ScalarKernel.__call__

    def recording(self, x, y=None):
        out = original(self, x, y)
        if out.size * 8 > 2**20:  # a kernel block over 1 MiB
            formed.append(out.shape)
        return out

    monkeypatch.setattr(ScalarKernel, "__call__", recording)
    common = dict(seed=0, n_steps=2000)
    # V on 2000 centres: 2 arrays of 2000 × (2000 + 1 + 1) floats, 61 MiB
    model = RKHSActorCritic("RKHSPolicy", TOY, value_centres=5000, **common)
    with pytest.raises(ValueError, match=r"value_centres=5000 would need about 0\.1 GiB .* 2000 × 2002, more than"):
        model.learn(2000)
    # V on 20 centres fits (0.7 MiB); the basis of 1000 batch states and the linear part does not (46 MiB)
    model = RKHSActorCritic("RKHSPolicy", TOY, value_centres=20, grad_centres=1000, **common)
    with pytest.raises(ValueError, match=r"max_centres \+ grad_centres=1002 would need .* 2000 × 1002, more than"):
        model.learn(2000)
    assert formed == []  # refused before the arrays were formed
    # the same settings on the real machine train
    monkeypatch.undo()
    RKHSActorCritic("RKHSPolicy", TOY, value_centres=20, grad_centres=1000, **common).learn(2000)


def test_evaluating_a_large_expansion_in_chunks_equals_one_piece(monkeypatch):
    import sb3_rkhs.expansion as expansion_module
    import sb3_rkhs.kernels as kernels_module

    rng = np.random.default_rng(3)
    kernel = SeparableKernel(ScalarKernel("rbf", 0.7), action_dim=2)
    f = KernelExpansion(kernel, rng.normal(size=(50, 3)), rng.normal(size=(50, 2)))
    X = rng.normal(size=(400, 3))
    whole = f(X)
    monkeypatch.setattr(kernels_module, "CHUNK_ENTRIES", 1000)  # 20 rows per chunk
    assert len(kernels_module.row_chunks(400, 50)) == 20
    np.testing.assert_allclose(
        expansion_module.KernelExpansion(kernel, f.centres, f.coefs)(X), whole, rtol=1e-12, atol=1e-14
    )
