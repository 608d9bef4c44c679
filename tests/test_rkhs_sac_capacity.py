"""benchmarks/rkhs_sac_capacity.py: imitating a teacher with RKHSSAC's function class."""

import numpy as np
import pytest
import torch as th
from benchmark_scripts import load_benchmark

from sb3_rkhs import RKHSSAC

PENDULUM = "Pendulum-v1"

script = load_benchmark("rkhs_sac_capacity")


@pytest.fixture(scope="module")
def teacher() -> RKHSSAC:
    """An RKHSSAC policy trained briefly on Pendulum-v1: a teacher its own function class can represent."""
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, max_centres=30, learning_starts=100)
    model.learn(500)
    return model


def test_the_targets_are_the_teachers_pre_squash_actions_clipped(teacher):
    states = script.random_action_states(PENDULUM, 40, seed=3)
    assert states.shape == (40, 3)
    np.testing.assert_array_equal(states, script.random_action_states(PENDULUM, 40, seed=3))  # seeded
    targets = script.pre_squash_targets(teacher, states)
    actor = teacher.policy.actor
    expected = np.arctanh(np.clip(np.tanh(actor.mean(states)), -script.ACTION_CLIP, script.ACTION_CLIP))
    np.testing.assert_allclose(targets, expected, rtol=1e-5, atol=1e-5)  # predict's float32 actions
    assert np.all(np.abs(targets) <= np.arctanh(script.ACTION_CLIP) + 1e-9)


def test_a_teacher_of_the_same_class_is_imitated_closely(teacher):
    _, teacher_returns = script.visited_states(teacher, PENDULUM, 2, 10_000)
    for statistics in ("random", "teacher"):
        rows = script.imitate(teacher, PENDULUM, {"max_centres": 60}, statistics, 1, 1, 2, seed=0)
        assert [n for n, _, _ in rows] == [200, 400]  # one episode of states per round, aggregated
        errors = [e for _, e, _ in rows]
        assert max(errors) < 0.01, errors  # the teacher's actions have a standard deviation near 0.15
        assert abs(rows[-1][2] - np.mean(teacher_returns)) < 0.1 * abs(np.mean(teacher_returns)), rows


class QuadraticCritic(th.nn.Module):
    """Twin Q(s, a) = −‖a − a*(s)‖², a*(s) = 0.6 tanh(s₀): the best action is known in closed form."""

    @staticmethod
    def best(obs: np.ndarray) -> np.ndarray:
        return 0.6 * np.tanh(obs[:, :1])

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        q = -((actions - 0.6 * th.tanh(obs[:, :1])) ** 2).sum(dim=1, keepdim=True)
        return q, q + 1.0


def test_optimising_against_a_known_critic_finds_its_best_action():
    """RKHSSAC's actor step against a frozen critic whose argmax is known moves the deterministic
    action to it on the states it is trained on (α near 0, so the entropy term barely pulls)."""
    teacher = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, max_centres=30)
    teacher.critic = QuadraticCritic()
    teacher.log_ent_coef = th.log(th.tensor([1e-4]))
    assert script.entropy_coefficient(teacher) == pytest.approx(1e-4)
    rows, student = script.optimise_against(teacher, PENDULUM, {"max_centres": 40}, [1, 2000], 1, 1, seed=0)
    assert [steps for steps, _ in rows] == [1, 2000]
    states, _ = script.visited_states(teacher, PENDULUM, 1, script.DATA_SEED)  # the states trained on
    before = np.abs(QuadraticCritic.best(states)).mean()
    gap = np.abs(student.policy.actor.deterministic_action(states) - QuadraticCritic.best(states)).mean()
    assert gap < 0.1 * before, (gap, before)


def test_the_sac_control_takes_sacs_actor_step_against_the_same_critic():
    teacher = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, max_centres=30)
    teacher.critic = QuadraticCritic()
    teacher.log_ent_coef = th.log(th.tensor([1e-4]))
    rows, student = script.optimise_sac_actor_against(teacher, PENDULUM, [1, 1500], 1, 1, seed=0)
    assert [steps for steps, _ in rows] == [1, 1500]
    states, _ = script.visited_states(teacher, PENDULUM, 1, script.DATA_SEED)
    actions = student.policy.scale_action(student.predict(states, deterministic=True)[0])
    gap = np.abs(actions - QuadraticCritic.best(states)).mean()
    assert gap < 0.2 * np.abs(QuadraticCritic.best(states)).mean(), gap
