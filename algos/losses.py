"""The TD losses every value-based algorithm here can train with.

``huber`` is SB3's ``smooth_l1_loss`` (its DQN's loss): its gradient is bounded by 1, so a
rare large TD error pulls no harder than an error of 1. ``mse`` is the paper's ½-squared
loss (Eqs. 18 and 22), whose gradient grows with the error.
"""

from __future__ import annotations

from typing import Literal

import torch as th
from torch.nn import functional as F

LOSSES = ("huber", "mse")
Reduction = Literal["mean", "none"]


def check_loss(loss: str) -> str:
    """``loss`` itself, or a ValueError naming the allowed values."""
    if loss not in LOSSES:
        raise ValueError(f"loss={loss!r}; allowed values: {LOSSES}")
    return loss


def td_loss(predicted: th.Tensor, targets: th.Tensor, loss: str,
            reduction: Reduction = "mean") -> th.Tensor:
    """The ``loss`` between Q-values and their TD targets, averaged or per element."""
    if loss == "huber":
        return F.smooth_l1_loss(predicted, targets, reduction=reduction)
    per_element = 0.5 * (predicted - targets) ** 2
    return per_element.mean() if reduction == "mean" else per_element


__all__ = ["LOSSES", "check_loss", "td_loss"]
