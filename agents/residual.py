"""Residual learning's start: the policy's last action layer at zero.

In ``action_mode="projected_offset"`` (or ``"goal_offset"``) the zero action commands the
``projected`` (or ``goal``) baseline's target, so a policy whose action head starts at zero *is*
that baseline before it learns anything, and training can only move it away where that pays
(Silver et al. 2018, "Residual policy learning", arXiv:1812.06298, start the residual at zero the
same way). The layer zeroed is the one that outputs the action (PPO: the Gaussian's mean; SAC:
the mean of the squashed Gaussian; TD3: the actor's last linear layer before the tanh, and its
target's); the policy's exploration (PPO's and SAC's log std, TD3's action noise) is unchanged.
"""

from __future__ import annotations

from typing import Any

__all__ = ["zero_action_head"]


def _last_linear(module: Any) -> Any:
    import torch.nn as nn  # the 'train' extra

    layers = [m for m in module.modules() if isinstance(m, nn.Linear)]
    return layers[-1]


def zero_action_head(model: Any) -> None:
    """Set the weights and bias of ``model``'s action output layer (an SB3 PPO, SAC or TD3) to 0,
    so that its deterministic action is 0 in every state."""
    import torch  # the 'train' extra

    if hasattr(model, "actor"):  # SAC, TD3
        heads = [model.actor.mu if hasattr(model.actor, "latent_pi") else _last_linear(model.actor.mu)]
        if getattr(model, "actor_target", None) is not None:
            heads.append(_last_linear(model.actor_target.mu))
    else:  # PPO (ActorCriticPolicy)
        heads = [model.policy.action_net]
    with torch.no_grad():
        for layer in heads:
            layer.weight.zero_()
            layer.bias.zero_()
