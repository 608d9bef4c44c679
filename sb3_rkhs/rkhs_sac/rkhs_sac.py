"""RKHSSAC: Soft Actor-Critic with a non-parametric kernel actor, trained off-policy by functional
gradients of SAC's actor objective on replay minibatches."""

import warnings
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import maybe_make_env
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import polyak_update, update_learning_rate
from threadpoolctl import threadpool_limits
from torch.nn import functional as F

from sb3_rkhs.common.persistence import ClearLoadErrors
from sb3_rkhs.common.policies import check_box_spaces
from sb3_rkhs.common.validation import check_int, check_positive, check_real
from sb3_rkhs.rkhs_sac.policies import LOG_STD_BOUNDS, KernelActor, RKHSSACPolicy

#: a refresh takes the statistics and the dictionary on this many replay states per centre of the budget
REFRESH_STATES_PER_CENTRE = 4

SelfRKHSSAC = TypeVar("SelfRKHSSAC", bound="RKHSSAC")


def min_q_action_gradient(
    critic: th.nn.Module, observations: th.Tensor, actions: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The twin critics' minimum and its gradient in the actions.

    :param critic: twin Q-networks, ``critic(obs, actions)`` a tuple of (B, 1) tensors
    :param observations: (B, d) tensor on the critic's device
    :param actions: (B, k) actions in [-1, 1]
    :return: min_i Q_i(s_t, a_t), shape (B,), and ∂/∂a min_i Q_i(s_t, a_t), shape (B, k), float64
    """
    actions_t = th.as_tensor(actions, dtype=th.float32, device=observations.device).requires_grad_(True)
    min_q, _ = th.min(th.cat(critic(observations, actions_t), dim=1), dim=1)
    (gradient,) = th.autograd.grad(min_q.sum(), actions_t)
    return min_q.detach().cpu().numpy(), gradient.cpu().numpy().astype(np.float64)


class RKHSSAC(ClearLoadErrors, OffPolicyAlgorithm):
    """Soft Actor-Critic whose actor is a kernel policy (a tanh-squashed Gaussian with an RKHS mean).

    The critics are SB3's: twin Q-networks with Polyak-averaged targets, trained on replay
    minibatches exactly as SAC trains them, with SAC's automatic entropy tuning. The actor's mean
    is μ(s) = Σ_i κ(c_i, s) α_i + Wᵀ f(s) on a dictionary of at most ``max_centres`` replay states
    (see :class:`~sb3_rkhs.rkhs_sac.policies.RKHSSACPolicy`). Each gradient step:

    1. the critics take SAC's step;
    2. the actor's loss E[α log π(a|s) − min_i Q_i(s, a)] on the minibatch, with a = tanh(μ + σ ε),
       gives g_t = ∂loss/∂μ(s_t) from the critics' action gradient; the functional gradient
       (1/B) Σ_t K(s_t, ·) g_t is projected onto the dictionary's span (in an orthonormal basis of
       it, so that the step's size is measured in the RKHS norm) and, with the linear part's and
       log σ's gradients, taken by Adam with step ``actor_lr``;
    3. every ``centre_interval`` gradient steps the dictionary gains the minibatch's most novel
       state (the one least like any centre), until it holds ``max_centres``; a new centre starts
       with coefficient 0, so the policy does not jump.

    Choices (documented): the kernel's bandwidth (0.5·√d times each state dimension's standard
    deviation) and the linear part's standardisation are taken from the replay buffer when
    training starts (after ``learning_starts`` steps), and again every ``refresh_interval``
    gradient steps; between two refreshes the dictionary's Gram matrix never changes and its
    Cholesky factor is only extended; the log-std is state-independent unless
    ``policy_kwargs=dict(state_dependent_std=True)`` makes it a second kernel expansion on the same
    dictionary (on rkhs/PendulumSwingup-v0 at 10k steps, seed 0, the state-independent one learnt
    more: 175.8 against 156.9).

    :param policy: ``"RKHSSACPolicy"`` or the class
    :param env: the environment (Box observations and a bounded Box action space)
    :param learning_rate: the critics' (and the entropy coefficient's) Adam step, a float or a schedule; default 3e-4
    :param early_learning_rate: the critics' (and the entropy coefficient's) Adam step in the updates
        made while fewer than ``early_steps`` env steps have been taken, in place of ``learning_rate``
        (None: ``learning_rate`` throughout). It counts env steps, not the progress of a ``learn``
        call, so a run's start is the same whatever its budget; default None
    :param early_steps: the env steps for which ``early_learning_rate`` holds (0 with
        ``early_learning_rate`` None). A value in (0, ``learning_starts``] changes nothing, as no
        update is made before ``learning_starts`` steps, and warns; default 0
    :param actor_lr: the actor's Adam step in its RKHS coordinates; default 3e-3
    :param max_centres: the actor dictionary's budget; default 500
    :param centre_interval: gradient steps between two new dictionary centres; default 20
    :param refresh_interval: gradient steps between two refreshes of the actor (0: never): the
        bandwidth, the standardisation and the dictionary are taken again on
        ``REFRESH_STATES_PER_CENTRE * max_centres`` replay states and the policy is refitted to what
        it was on them (:meth:`~sb3_rkhs.rkhs_sac.policies.KernelActor.refresh`), and the actor's
        Adam moments, which were in the old basis, start again; default 5000 (the states a
        learning policy visits move away from the warm-up's: on Walker2d-v5, Hopper-v5 and Ant-v5
        at 100k steps it raised the median of three seeds, 749 to 845, 952 to 1044 and 1008 to
        1102; on HalfCheetah-v5 it lowered it, 3160 to 1472, where a run's final depends on
        whether the cheetah flips onto its back)
    :param buffer_size: size of the replay buffer; default 1_000_000
    :param learning_starts: env steps of uniformly random actions before learning starts; default 100
    :param random_steps: env steps from the start of training during which the actions stay uniformly
        random, as in the warm-up, while the critics and the actor already learn from them (from
        ``learning_starts`` on): Spinning Up's split of its SAC's ``start_steps`` from
        ``update_after``. A value in (0, ``learning_starts``] changes nothing and warns; default 0 (only
        the warm-up acts at random)
    :param batch_size: minibatch size of each gradient step; default 256
    :param tau: the Polyak coefficient of the target critics; default 0.005
    :param gamma: discount factor; default 0.99
    :param train_freq: update every ``train_freq`` steps, or ``(n, "episode")``; default 1
    :param gradient_steps: gradient steps after each rollout (-1: as many as env steps collected); default 1
    :param action_noise: an SB3 action noise added to the stochastic actions (usually None)
    :param replay_buffer_class: the replay buffer class (None: ``ReplayBuffer``)
    :param replay_buffer_kwargs: its keyword arguments
    :param ent_coef: the entropy coefficient α, or ``"auto"`` / ``"auto_X"`` (learnt, starting at X); default ``"auto"``
    :param target_update_interval: gradient steps between two target updates; default 1
    :param target_entropy: the entropy target of ``ent_coef="auto"`` (``"auto"``: −dim(A)); default ``"auto"``
    :param policy_kwargs: keyword arguments of :class:`~sb3_rkhs.rkhs_sac.policies.RKHSSACPolicy`:
        the actor's ``kernel``, ``bandwidth_scale``, ``linear``, ``sigma_init``, ``state_dependent_std``,
        ``clip_observations`` and the critics' ``net_arch``, ``activation_fn``, ``n_critics``
    :param n_threads: BLAS threads of the actor's numpy during ``learn`` (None: the library default). The
        default, 1, is deliberate: the actor's matrices are small, and several BLAS threads competing
        with the critics' torch threads or other processes on few cores are slower than one; default 1
    :param stats_window_size: window of episodes for ``rollout/ep_rew_mean``; default 100
    :param tensorboard_log: TensorBoard log folder
    :param verbose: 0 none, 1 training information, 2 debug; default 0
    :param seed: random seed
    :param device: torch device of the critics; default ``"cpu"``
    :param _init_setup_model: whether to build the model at construction
    """

    policy_aliases: ClassVar[dict[str, type]] = {"RKHSSACPolicy": RKHSSACPolicy}
    policy: RKHSSACPolicy
    actor: KernelActor

    def __init__(
        self,
        policy: str | type[RKHSSACPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 3e-4,
        early_learning_rate: float | None = None,
        early_steps: int = 0,
        actor_lr: float = 3e-3,
        max_centres: int = 500,
        centre_interval: int = 20,
        refresh_interval: int = 5000,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        random_steps: int = 0,
        batch_size: int = 256,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        ent_coef: str | float = "auto",
        target_update_interval: int = 1,
        target_entropy: str | float = "auto",
        policy_kwargs: dict[str, Any] | None = None,
        n_threads: int | None = 1,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "cpu",
        _init_setup_model: bool = True,
    ) -> None:
        if env is not None:
            env = maybe_make_env(env, verbose)
            check_box_spaces(env.observation_space, env.action_space)
        super().__init__(
            policy,
            env,  # type: ignore[arg-type]  # None when loading, as SB3's own algorithms accept it
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            supported_action_spaces=(spaces.Box,),
            support_multi_env=True,
            sde_support=False,
        )
        self.early_learning_rate = early_learning_rate
        self.early_steps = early_steps
        self.actor_lr = actor_lr
        self.n_threads = n_threads
        self.max_centres = max_centres
        self.centre_interval = centre_interval
        self.refresh_interval = refresh_interval
        self.random_steps = random_steps
        self.ent_coef = ent_coef
        self.target_update_interval = target_update_interval
        self.target_entropy = target_entropy
        self.log_ent_coef: th.Tensor | None = None
        self.ent_coef_optimizer: th.optim.Adam | None = None
        self._rng: np.random.Generator | None = None
        if _init_setup_model:
            self._setup_model()
            starts = self.learning_starts
            changes_nothing = {  # a steps count within the warm-up, and why it changes nothing there
                "random_steps": f"the first learning_starts={starts} actions are uniformly random anyway",
                "early_steps": f"no update is made before learning_starts={starts} env steps",
            }
            for name, why in changes_nothing.items():
                value = getattr(self, name)
                if 0 < value <= starts:
                    extra = " (with early_learning_rate None)" if name == "early_steps" else ""
                    warnings.warn(
                        f"{name}={value} changes nothing: {why}; set {name} above learning_starts, or 0{extra}",
                        stacklevel=2,
                    )

    def _validate_hyperparameters(self) -> None:
        """A ValueError naming each nonsensical hyperparameter (at construction and on load)."""
        check_positive("actor_lr", self.actor_lr)
        check_int("early_steps", self.early_steps, 0)
        if self.early_learning_rate is None and self.early_steps:
            raise ValueError(f"early_steps={self.early_steps} needs early_learning_rate (the critics' step then)")
        if self.early_learning_rate is not None:
            check_positive("early_learning_rate", self.early_learning_rate)
            if not self.early_steps:
                raise ValueError(
                    f"early_learning_rate={self.early_learning_rate} needs early_steps >= 1 (the env steps it "
                    "holds for), got 0"
                )
        check_int("max_centres", self.max_centres, 1)
        check_int("centre_interval", self.centre_interval, 1)
        check_int("refresh_interval", self.refresh_interval, 0)
        check_int("batch_size", self.batch_size, 1)
        check_int("buffer_size", self.buffer_size, 1)
        check_int("learning_starts", self.learning_starts, 0)
        check_int("random_steps", self.random_steps, 0)
        check_int("target_update_interval", self.target_update_interval, 1)
        if getattr(self, "n_threads", None) is not None:
            check_int("n_threads", self.n_threads, 1)
        check_real("tau", self.tau, 0.0, 1.0)
        check_real("gamma", self.gamma, 0.0, 1.0, low_open=True)
        if not (isinstance(self.ent_coef, str) and self.ent_coef.startswith("auto")):
            check_positive("ent_coef", self.ent_coef, "positive, or 'auto' / 'auto_X'")

    def _setup_model(self) -> None:
        """SB3's replay buffer and policy (the actor's budget and step from this constructor), then
        SAC's entropy coefficient."""
        self._validate_hyperparameters()
        self.policy_kwargs = {**self.policy_kwargs, "max_centres": self.max_centres, "actor_lr": self.actor_lr}
        super()._setup_model()
        self.actor, self.critic, self.critic_target = self.policy.actor, self.policy.critic, self.policy.critic_target
        if self._rng is None:  # a fresh model (load restores both generators)
            self._rng = np.random.default_rng(self.seed)
            self._action_rng = np.random.default_rng(None if self.seed is None else self.seed + 1)
        self.policy.rng = self._action_rng
        if self.target_entropy == "auto":
            self.target_entropy = float(-np.prod(self.action_space.shape))  # type: ignore[arg-type]
        else:
            self.target_entropy = float(self.target_entropy)
        if isinstance(self.ent_coef, str) and self.ent_coef.startswith("auto"):
            init = float(self.ent_coef.split("_")[1]) if "_" in self.ent_coef else 1.0
            check_positive("the initial value of ent_coef ('auto_X')", init)
            self.log_ent_coef = th.log(th.ones(1, device=self.device) * init).requires_grad_(True)
            self.ent_coef_optimizer = th.optim.Adam([self.log_ent_coef], lr=self.lr_schedule(1))
        else:
            self.ent_coef_tensor = th.tensor(float(self.ent_coef), device=self.device)

    def critic_learning_rate(self) -> float:
        """The critics' (and the entropy coefficient's) Adam step now: ``early_learning_rate`` while
        fewer than ``early_steps`` env steps have been taken, then ``learning_rate``'s schedule."""
        if self.early_learning_rate is not None and self.num_timesteps < self.early_steps:
            return float(self.early_learning_rate)
        return float(self.lr_schedule(self._current_progress_remaining))

    def _update_learning_rate(self, optimizers: list[th.optim.Optimizer] | th.optim.Optimizer) -> None:
        """SB3's update of the optimizers' step, and its ``train/learning_rate`` log, with
        :meth:`critic_learning_rate` in place of the schedule alone.

        :param optimizers: an optimizer or a list of them
        """
        learning_rate = self.critic_learning_rate()
        self.logger.record("train/learning_rate", learning_rate)
        for optimizer in optimizers if isinstance(optimizers, list) else [optimizers]:
            update_learning_rate(optimizer, learning_rate)

    def _sample_action(
        self, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        """SB3's action choice, uniformly random for the first ``max(learning_starts, random_steps)`` steps."""
        return super()._sample_action(max(learning_starts, self.random_steps), action_noise, n_envs)

    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        """SAC's update of the critics and the entropy coefficient, and the functional-gradient step of
        the kernel actor, on ``gradient_steps`` replay minibatches (a pure update: no env step).

        :param gradient_steps: the number of minibatches
        :param batch_size: their size
        """
        assert self.replay_buffer is not None and self._rng is not None
        self.policy.set_training_mode(True)
        # the critics' (and α's) step: early_learning_rate, then the schedule; the actor's step is actor_lr
        self._update_learning_rate(
            [self.critic.optimizer, *([self.ent_coef_optimizer] if self.ent_coef_optimizer else [])]
        )
        if not self.actor.initialized:
            size = self.replay_buffer.size()
            states = self.replay_buffer.observations[:size].reshape(-1, self.actor.obs_dim).astype(np.float64)
            self.actor.initialize(states)
        actor = self.actor
        ent_coef_losses, ent_coefs, actor_losses, critic_losses = [], [], [], []
        for _ in range(gradient_steps):
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            obs = data.observations.detach().cpu().numpy().astype(np.float64)
            next_obs = data.next_observations.detach().cpu().numpy().astype(np.float64)
            if self.refresh_interval and self._n_updates and self._n_updates % self.refresh_interval == 0:
                self._refresh_actor()
            gram, noise, actions, log_prob = self._sample_actions(obs, self._rng)
            # the entropy coefficient, as SAC tunes it
            ent_coef_loss = None
            if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
                ent_coef = th.exp(self.log_ent_coef.detach())
                log_prob_t = th.as_tensor(log_prob, dtype=th.float32, device=self.device).reshape(-1, 1)
                ent_coef_loss = -(self.log_ent_coef * (log_prob_t + float(self.target_entropy)).detach()).mean()
                ent_coef_losses.append(ent_coef_loss.item())
                self.ent_coef_optimizer.zero_grad()
                ent_coef_loss.backward()
                self.ent_coef_optimizer.step()
            else:
                ent_coef = self.ent_coef_tensor
            alpha = float(ent_coef.item())
            ent_coefs.append(alpha)
            # the critics, as SAC trains them
            with th.no_grad():
                _, next_actions, next_log_prob = actor.sample(next_obs, self._rng)
                next_actions_t = th.as_tensor(next_actions, dtype=th.float32, device=self.device)
                next_q = th.cat(self.critic_target(data.next_observations, next_actions_t), dim=1)
                next_q, _ = th.min(next_q, dim=1, keepdim=True)
                next_q = next_q - alpha * th.as_tensor(next_log_prob, dtype=th.float32, device=self.device).reshape(
                    -1, 1
                )
                discounts = data.discounts if data.discounts is not None else self.gamma
                target_q = data.rewards + (1 - data.dones) * discounts * next_q
            current_q = self.critic(data.observations, data.actions)
            critic_loss = 0.5 * sum(F.mse_loss(q, target_q) for q in current_q)
            assert isinstance(critic_loss, th.Tensor)
            critic_losses.append(critic_loss.item())
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            # the actor: the functional gradient of E[α log π − min Q] through the critics' action gradient
            min_q, action_gradient = min_q_action_gradient(self.critic, data.observations, actions)
            actor_losses.append(float(np.mean(alpha * log_prob - min_q)))
            self._actor_step(obs, noise, actions, action_gradient, alpha, gram)
            if self._n_updates % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
            self._n_updates += 1
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/ent_coef", np.mean(ent_coefs))
        self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        self.logger.record("train/n_centres", actor.n_centres)
        self.logger.record("train/sigma_presquash", float(np.mean(np.exp(actor.log_std_at(obs, gram)))))
        if ent_coef_losses:
            self.logger.record("train/ent_coef_loss", np.mean(ent_coef_losses))

    def _refresh_actor(self) -> None:
        """Refresh the actor on uniformly sampled replay states and restart its Adam moments."""
        assert self.replay_buffer is not None
        n_states = REFRESH_STATES_PER_CENTRE * self.max_centres
        states = self.replay_buffer.sample(n_states, env=self._vec_normalize_env).observations
        change = self.actor.refresh(states.detach().cpu().numpy().astype(np.float64))
        self.actor.optimizer.state.clear()
        self.logger.record("train/refresh_rmse", change)

    def _sample_actions(
        self, obs: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]:
        """The actor's half of a gradient step before the critics' update: every ``centre_interval``
        updates (counted by ``_n_updates``) the dictionary gains the minibatch's most novel state,
        before the step's kernel block is taken; then the minibatch's actions are sampled.

        :param obs: (B, d) minibatch states
        :param rng: the generator of the Gaussian noise
        :return: the (B, n) kernel block K(S, C) (None while the dictionary is empty), the (B, k)
            noise ε, the (B, k) actions tanh(μ + σ ε) and their (B,) log-probabilities
        """
        actor = self.actor
        if self._n_updates % self.centre_interval == 0:
            actor.grow(obs, 1)
        gram = actor.gram(obs) if actor.n_centres else None
        noise, actions, log_prob = actor.sample(obs, rng, actor.mean(obs, gram), gram)
        return gram, noise, actions, log_prob

    def _actor_step(
        self,
        obs: np.ndarray,
        noise: np.ndarray,
        actions: np.ndarray,
        action_gradient: np.ndarray,
        alpha: float,
        gram: np.ndarray | None,
    ) -> None:
        """One Adam step of the actor's coordinates along the projected functional gradient."""
        actor = self.actor
        _, gradients = actor.loss_gradients(obs, noise, actions, action_gradient, alpha, gram)
        for name, gradient in gradients.items():
            getattr(actor, name).grad = th.from_numpy(gradient)
        actor.optimizer.step()
        with th.no_grad():
            actor.log_std.clamp_(*LOG_STD_BOUNDS)

    def learn(
        self: SelfRKHSSAC,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "RKHSSAC",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfRKHSSAC:
        """Train for ``total_timesteps`` env steps (see SB3's ``OffPolicyAlgorithm.learn``), with the
        actor's BLAS limited to ``n_threads``."""
        with threadpool_limits(limits=getattr(self, "n_threads", None)):
            return super().learn(
                total_timesteps=total_timesteps, callback=callback, log_interval=log_interval, tb_log_name=tb_log_name,
                reset_num_timesteps=reset_num_timesteps, progress_bar=progress_bar,
            )  # fmt: skip

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "actor", "critic", "critic_target"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts = ["policy", "actor.optimizer", "critic.optimizer"]
        if self.ent_coef_optimizer is not None:
            return [*state_dicts, "ent_coef_optimizer"], ["log_ent_coef"]
        return state_dicts, ["ent_coef_tensor"]
