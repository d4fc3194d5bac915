"""A factored head for joint-action Q-values: every output learns from every decision.

The minimax head (paper Algorithm 2) regresses one of ``|U| x |V|`` linear outputs per
decision, the one of the joint action flown, so each output is fitted only from the
decisions where the opponent flew its column. :class:`FactoredJointHead` keeps the same
``|U| x |V|`` matrix game, laid out as ``u * |V| + v``, but builds it as

    Q(s, u, v) = V(s) + A(s, u) + B(s, v) + sum_k P_k(s, u) R_k(s, v),   k < rank

with ``A`` and ``B`` mean-zero over their actions (as in a dueling network: ``V`` carries
the game's level, the mean payoff when ``rank = 0``). A decision's TD error moves ``V``,
the row ``A(u)``, the column ``B(v)`` and the interaction factors, hence every entry of the
game. ``rank = 0`` is an additive game (a pure saddle point: the maximin plays
``argmax_u A(s, u)``); ``rank >= 1`` keeps games whose maximin is mixed (matching pennies
is rank 1).
"""

from __future__ import annotations

from typing import Literal, get_args

import torch as th
from torch import nn

JointHead = Literal["full", "factored"]
"""``full``: one linear output per joint action (the paper's); ``factored``: see above."""
JOINT_HEADS: tuple[str, ...] = get_args(JointHead)


def check_joint_head(joint_head: str, joint_rank: int) -> None:
    """Raise a ``ValueError`` naming the allowed values of a bad head choice."""
    if joint_head not in JOINT_HEADS:
        raise ValueError(f"joint_head={joint_head!r}; allowed values: {JOINT_HEADS}")
    if not isinstance(joint_rank, int) or isinstance(joint_rank, bool) or joint_rank < 0:
        raise ValueError(f"joint_rank={joint_rank!r}; allowed values: integers >= 0")


class FactoredJointHead(nn.Module):
    """Linear map of features ``(..., in_features)`` to factored joint values.

    Returns ``(..., n_own * n_opp + n_extra)``: the joint values flattened as
    ``u * n_opp + v``, then ``n_extra`` plain linear outputs (e.g. an opponent model's
    logits), so callers read it exactly as a full linear head.
    """

    def __init__(
        self, in_features: int, n_own: int, n_opp: int, rank: int, n_extra: int = 0
    ) -> None:
        super().__init__()
        check_joint_head("factored", rank)
        self.n_own, self.n_opp, self.rank, self.n_extra = n_own, n_opp, rank, n_extra
        self.n_factor_outputs = 1 + n_own + n_opp + rank * (n_own + n_opp)
        self.linear = nn.Linear(in_features, self.n_factor_outputs + n_extra)

    def terms(self, features: th.Tensor) -> tuple[th.Tensor, ...]:
        """``V (..., 1)``, mean-zero ``A (..., m)`` and ``B (..., n)``, ``P (..., r, m)``,
        ``R (..., r, n)`` and the extra outputs ``(..., n_extra)``."""
        m, n, r = self.n_own, self.n_opp, self.rank
        out = self.linear(features)
        value, own, opp, p, q, extra = th.split(
            out, [1, m, n, r * m, r * n, self.n_extra], dim=-1)
        own = own - own.mean(dim=-1, keepdim=True)
        opp = opp - opp.mean(dim=-1, keepdim=True)
        lead = out.shape[:-1]
        return value, own, opp, p.reshape(*lead, r, m), q.reshape(*lead, r, n), extra

    def forward(self, features: th.Tensor) -> th.Tensor:
        value, own, opp, p, q, extra = self.terms(features)
        game = value.unsqueeze(-1) + own.unsqueeze(-1) + opp.unsqueeze(-2)
        if self.rank:
            game = game + th.einsum("...ku,...kv->...uv", p, q)
        return th.cat([game.flatten(start_dim=-2), extra], dim=-1)
