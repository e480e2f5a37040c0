"""Warm-starting an off-policy agent (SAC, TD3) from a scripted baseline's demonstrations.

``drrac-gym train --demo detour`` runs :class:`DemonstrationStart` when training starts:

1. **Replay prefill.** ``episodes`` episodes of the demonstrator (:data:`DEMONSTRATORS`: a
   baseline of :data:`drrac_gym.baselines.BASELINES`, or the ``oracle`` of
   :mod:`drrac_gym.evaluation.oracle` with the benchmark's order, success then return, which
   plans each episode in a twin env: its clone is a policy that needs no twin, the oracle
   distilled) with Gaussian action noise of standard deviation ``noise`` (clipped to the action box) on a
   separate env with the training env's kwargs, reset seeds ``seed + i``. The transitions (raw
   observations and rewards, terminations apart from time-limit truncations, as SB3 stores them)
   go into the model's replay buffer, and the ``VecNormalize`` statistics, if any, are updated
   with them as if they had passed through the training env.
2. **Behaviour cloning** of the actor for ``bc_steps`` minibatches of the demonstrations
   (:class:`BehaviourCloning`): SAC maximises the log-likelihood of the demonstrated actions
   under its squashed Gaussian (mean and spread); TD3 minimises the squared error of its
   deterministic action (and copies the actor to its target).
3. **Critic warm-up**: ``critic_steps`` of the algorithm's own gradient steps with the actor
   frozen, so that the critic values the cloned policy before the actor follows it.
4. Optionally, during training, **Q-filtered cloning**: ``bc_per_rollout`` cloning steps after
   every rollout, each counting only the demonstrations whose action the critic values above the
   actor's own (:class:`BehaviourCloning`).

This is the recipe of SAC/DDPG "from demonstrations" (Večerík et al. 2017, arXiv:1707.08817;
Nair et al. 2018, arXiv:1709.10089) with the cloning loss as separate, interleaved actor steps
instead of a term of the actor's loss; the demonstrations also stay in the replay buffer as
ordinary transitions (until it is full).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym import __version__
from drrac_gym.baselines import BASELINES, make_baseline
from drrac_gym.evaluation.oracle import ORACLE, OraclePolicy

#: The ``--demo`` values: the scripted baselines and the oracle.
DEMONSTRATORS = (*BASELINES, ORACLE)


def make_demonstrator(name: str, env: Any, margin: float | None) -> Any:
    """The policy of ``name`` (:data:`DEMONSTRATORS`) on ``env``: a baseline at ``margin`` (None:
    its default), or the oracle (whose own search covers the margins)."""
    if name == ORACLE:
        return OraclePolicy(env, objective="success")
    return make_baseline(name, env, margin)


def rollout_demonstrations(env: Any, policy: Any, episodes: int, noise: float, seed: int,
                           rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Transitions of ``episodes`` noisy episodes of ``policy`` on ``env``: arrays ``obs``
    (N, obs_dim), ``next_obs``, ``action`` (N, act_dim), ``reward`` (N,), ``done`` (N,: the
    episode ended), ``timeout`` (N,: it ended by truncation, not termination), ``episode`` (N,)."""
    low, high = env.action_space.low, env.action_space.high
    rows: dict[str, list[Any]] = {k: [] for k in
                                  ("obs", "next_obs", "action", "reward", "done", "timeout", "episode")}
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        done, start = False, True
        while not done:
            action, _ = policy.predict(obs, episode_start=np.array([start]))
            start = False
            action = np.clip(action + noise * rng.standard_normal(action.shape), low, high)
            next_obs, reward, terminated, truncated, _ = env.step(action.astype(np.float32))
            done = terminated or truncated
            for key, value in (("obs", obs), ("next_obs", next_obs), ("action", action),
                               ("reward", reward), ("done", done),
                               ("timeout", truncated and not terminated), ("episode", i)):
                rows[key].append(value)
            obs = next_obs
    return {k: np.asarray(v, dtype=np.float32 if k in ("obs", "next_obs", "action", "reward")
                          else None) for k, v in rows.items()}


def update_normalization(vec_normalize: Any, demos: dict[str, np.ndarray]) -> None:
    """Update ``VecNormalize``'s observation statistics with the demonstrated observations and its
    return statistics with their discounted returns (``ret = γ ret + r``, reset at episode ends),
    as its ``step_wait`` would have."""
    if vec_normalize.norm_obs:
        vec_normalize.obs_rms.update(demos["obs"])
    if vec_normalize.norm_reward:
        returns = np.empty_like(demos["reward"], dtype=np.float64)
        ret = 0.0
        for t, (reward, done) in enumerate(zip(demos["reward"], demos["done"])):
            ret = vec_normalize.gamma * ret + float(reward)
            returns[t] = ret
            if done:
                ret = 0.0
        vec_normalize.ret_rms.update(returns)


def fill_replay_buffer(buffer: Any, demos: dict[str, np.ndarray]) -> None:
    """Add the transitions to an SB3 replay buffer of one env (``n_envs == 1``), flagging
    time-limit truncations as SB3 does (``TimeLimit.truncated``) so that they are bootstrapped."""
    for t in range(len(demos["reward"])):
        buffer.add(demos["obs"][t][None], demos["next_obs"][t][None], demos["action"][t][None],
                   demos["reward"][t][None], demos["done"][t][None],
                   [{"TimeLimit.truncated": bool(demos["timeout"][t])}])


@contextmanager
def frozen(module: Any) -> Iterator[None]:
    """Within the block the parameters of the torch ``module`` get no gradient."""
    params = list(module.parameters())
    flags = [p.requires_grad for p in params]
    for p in params:
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p, flag in zip(params, flags):
            p.requires_grad_(flag)


class BehaviourCloning:
    """Minibatch updates of ``model.actor`` (SAC or TD3) towards demonstrated actions.

    SAC: negative log-likelihood of the actions under its squashed Gaussian (mean and spread;
    actions clipped to ±(1 − 10⁻³) so that atanh is finite); TD3: squared error of its
    deterministic action. With ``q_filter`` a sample counts only where the critic values the
    demonstrated action above the actor's own, min over the twin critics: Q(s, a_demo) >
    Q(s, π(s)) (the Q-filter of Nair et al. 2018), so cloning never pulls the actor back from an
    action the critic has found better. Observations are normalised by the model's ``VecNormalize``
    (its current statistics) if it has one.
    """

    def __init__(self, model: Any, demos: dict[str, np.ndarray], batch_size: int,
                 rng: np.random.Generator) -> None:
        self.model, self.demos, self.batch_size, self.rng = model, demos, batch_size, rng
        self.stochastic = hasattr(model.actor, "get_action_dist_params")

    def _batch(self) -> tuple[Any, Any]:
        import torch  # the 'train' extra

        idx = self.rng.integers(len(self.demos["reward"]), size=self.batch_size)
        obs = self.demos["obs"][idx]
        vn = self.model.get_vec_normalize_env()
        if vn is not None:
            obs = vn.normalize_obs(obs)
        return (torch.as_tensor(obs, dtype=torch.float32),
                torch.as_tensor(self.demos["action"][idx], dtype=torch.float32))

    def _losses(self, obs: Any, actions: Any) -> Any:
        actor = self.model.actor
        if self.stochastic:
            mean, log_std, _ = actor.get_action_dist_params(obs)
            dist = actor.action_dist.proba_distribution(mean, log_std)
            return -dist.log_prob(actions.clamp(-1 + 1e-3, 1 - 1e-3))
        return ((actor(obs) - actions) ** 2).sum(dim=1)

    def _q(self, obs: Any, actions: Any) -> Any:
        import torch  # the 'train' extra

        return torch.cat(self.model.critic(obs, actions), dim=1).min(dim=1).values

    def step(self, q_filter: bool = False) -> float:
        """One minibatch update; returns its loss (mean over the counted samples)."""
        import torch  # the 'train' extra

        obs, actions = self._batch()
        self.model.policy.set_training_mode(True)
        losses = self._losses(obs, actions)
        if q_filter:
            with torch.no_grad():
                own = self.model.actor(obs, deterministic=True) if self.stochastic else self.model.actor(obs)
                mask = (self._q(obs, actions) > self._q(obs, own)).float()
            loss = (losses * mask).sum() / mask.sum().clamp(min=1.0)
        else:
            loss = losses.mean()
        self.model.actor.optimizer.zero_grad()
        loss.backward()
        self.model.actor.optimizer.step()
        self.model.policy.set_training_mode(False)
        return float(loss.detach())

    def sync_target(self) -> None:
        """TD3: copy the actor to its target network (after cloning outside training)."""
        from stable_baselines3.common.utils import polyak_update  # the 'train' extra

        if hasattr(self.model, "actor_target"):
            polyak_update(self.model.actor.parameters(), self.model.actor_target.parameters(), 1.0)


def demonstrations(env_id: str, env_kwargs: dict[str, Any], name: str, margin: float | None,
                   episodes: int, noise: float, seed: int, cache: str | None = None
                   ) -> dict[str, np.ndarray]:
    """:func:`rollout_demonstrations` of demonstrator ``name`` on a new env, its noise drawn
    from a generator seeded with ``seed``. With ``cache`` (a folder), the arrays are read from
    ``cache/<digest>.npz`` if a run with the same arguments and package version wrote them, else
    computed and written there (atomically): the training runs of a sweep that differ only in
    their seed share one set (the oracle's take seconds an episode)."""
    key = json.dumps([env_id, env_kwargs, name, margin, episodes, noise, seed, __version__],
                     sort_keys=True, default=repr)
    path = None if cache is None else os.path.join(
        cache, hashlib.sha256(key.encode()).hexdigest()[:20] + ".npz")
    if path is not None and os.path.exists(path):
        with np.load(path) as stored:
            return {k: stored[k] for k in stored.files}
    env = gym.make(env_id, **env_kwargs)
    try:
        policy = make_demonstrator(name, env, margin)
        try:
            demos = rollout_demonstrations(env, policy, episodes, noise, seed,
                                           np.random.default_rng(seed))
        finally:
            getattr(policy, "close", lambda: None)()
    finally:
        env.close()
    if path is not None:
        os.makedirs(cache, exist_ok=True)
        partial = f"{path}.{os.getpid()}.tmp.npz"
        np.savez(partial, **demos)
        os.replace(partial, path)
    return demos


def make_demonstration_start(env_id: str, env_kwargs: dict[str, Any], baseline: str, *,
                             margin: float | None, episodes: int, noise: float, bc_steps: int,
                             critic_steps: int, bc_per_rollout: int, seed: int,
                             cache: str | None = None):
    """The SB3 callback that runs steps 1–3 of the module docstring when training starts and,
    with ``bc_per_rollout`` > 0, that many Q-filtered cloning steps after every rollout (before
    the algorithm's own gradient steps); ``cache``: see :func:`demonstrations`."""
    from stable_baselines3.common.callbacks import BaseCallback  # the 'train' extra

    class DemonstrationStart(BaseCallback):
        def _on_training_start(self) -> None:
            demos = demonstrations(env_id, env_kwargs, baseline, margin, episodes, noise, seed,
                                   cache)
            rng = np.random.default_rng(seed + 1)
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                update_normalization(vn, demos)
            fill_replay_buffer(self.model.replay_buffer, demos)
            self.cloning = BehaviourCloning(self.model, demos, self.model.batch_size, rng)
            loss = float("nan")
            for _ in range(bc_steps):
                loss = self.cloning.step()
            self.cloning.sync_target()
            if critic_steps > 0:
                with frozen(self.model.actor):
                    self.model.train(gradient_steps=critic_steps, batch_size=self.model.batch_size)
            self.logger.record("demo/transitions", len(demos["reward"]))
            self.logger.record("demo/return", float(demos["reward"].sum()) / episodes)
            self.logger.record("demo/bc_loss", loss)

        def _on_rollout_end(self) -> None:
            if self.model.num_timesteps > self.model.learning_starts:
                for _ in range(bc_per_rollout):
                    self.logger.record("demo/filtered_bc_loss", self.cloning.step(q_filter=True))

        def _on_step(self) -> bool:
            return True

    return DemonstrationStart()
