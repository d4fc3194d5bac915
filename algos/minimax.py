"""Zero-sum matrix games solved for a whole minibatch at once, and joint-action helpers.

The minimax head (paper Algorithm 2) needs, for every sampled next state, the value
``V(s') = max_x min_v sum_u x_u Q(s', u, v)`` of the matrix game ``Q(s', ., .)``. A
per-sample LP call is far too slow for a training loop, so :func:`solve_matrix_games`
runs one simplex method on all games of the batch in lock-step, in torch:

* payoffs are mapped into ``[1, 2]``, so ``max 1^T y s.t. P y <= 1, y >= 0`` is bounded
  and starts feasible at the slack basis (no phase one);
* every pivot is a handful of tensor operations on a ``(B, m + 1, n + m + 1)`` tableau;
  Dantzig's rule first, Bland's rule (which cannot cycle) for the few degenerate games
  still pivoting after ``2 (m + n)`` pivots; games that are done leave the working set
  once it has halved;
* float32 input pivots in float32; each game's answer is then certified in float64 by
  the bracket ``min_j (x^T A)_j <= v* <= max_i (A y)_i``, and a game whose bracket is
  wider than ``1e-5`` of its payoff range is solved again in float64. The value returned
  is the bracket's midpoint; pure saddle points are detected and returned exactly.

Device and dtype follow the input; the only value read back to the host is one count per
pivot (how many games still pivot), which decides when to stop.

Two backends, chosen by the ``backend`` keyword (default ``"auto"``):

* ``"torch"``: the lock-step simplex above, on any device; ``"auto"`` takes it for every
  tensor not on the CPU (CUDA).
* ``"numba"``: CPU tensors only, and ``"auto"``'s choice there. On a CPU the lock-step
  simplex is bound by per-operation overhead, not flops, so :mod:`algos.minimax_numba`
  solves each game on its own with the same pivot rules, compiled, always in float64
  (no float32 re-check needed), and writes straight into the output tensors; saddle
  points skip the simplex. About 3x faster at B = 2048 and 50x at B = 1 (acting).

Conventions shared with the recurrent algorithms:

* ``q[b, u, v]``: row player (the learner, action ``u``) receives ``q``, the column
  player (opponent, action ``v``) pays it. The row player maximises.
* A joint action is flattened as ``u * n_opp + v`` (``docs/architecture.md``), so a
  Q-network with ``m * n`` outputs is reshaped with :func:`as_matrix`.

Helpers:

* :func:`joint_index` / :func:`split_joint_index`: joint <-> (own, opponent) action.
* :func:`as_matrix`: ``[B, m * n] -> [B, m, n]``.
* :func:`solve_matrix_games`: value and maximin row strategy of each game.
* :func:`maximin_action`: act with the maximin mixed strategy (sampled, or its most
  probable action when deterministic).
* :func:`double_minimax_value`: the double-Q target: strategy from the online network,
  valued by the target network, ``min_v sum_u x_u Q_target(s', u, v)``.
* :func:`certified_bracket`: ``min_j (x^T A)_j <= v* <= max_i (A y)_i`` for any pair of
  mixed strategies, the check the tests and the benchmark use.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import torch

Backend = Literal["auto", "torch", "numba"]

__all__ = [
    "as_matrix",
    "certified_bracket",
    "double_minimax_value",
    "joint_index",
    "maximin_action",
    "solve_matrix_games",
    "solve_matrix_games_full",
    "split_joint_index",
]

# Pivot tolerance on the normalised tableau (payoffs mapped into [1, 2]).
_PIVOT_EPS = {torch.float64: 1e-9, torch.float32: 1e-6}
# Largest certified bracket (fraction of the payoff range) accepted from float32 pivoting.
_FLOAT32_GAP = 1e-5
# Dantzig's rule is fast but may cycle on degenerate games; after this many pivots the
# remaining games switch to Bland's rule, which always terminates.
_DANTZIG_PIVOTS_PER_DIM = 2


def joint_index(u: torch.Tensor, v: torch.Tensor, n_opp: int) -> torch.Tensor:
    """Flatten (own action ``u``, opponent action ``v``) into the joint index ``u * n_opp + v``."""
    return u.long() * int(n_opp) + v.long()


def split_joint_index(joint: torch.Tensor, n_opp: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Inverse of :func:`joint_index`: ``(u, v)`` from the joint index."""
    joint = joint.long()
    return joint // int(n_opp), joint % int(n_opp)


def as_matrix(q_flat: torch.Tensor, m: int, n: int) -> torch.Tensor:
    """Reshape joint-action Q-values ``[B, m * n]`` into games ``[B, m, n]`` (row = own action)."""
    if q_flat.shape[-1] != m * n:
        raise ValueError(
            f"as_matrix: last dimension is {q_flat.shape[-1]}, expected m * n = {m} * {n} = {m * n}"
        )
    return q_flat.reshape(*q_flat.shape[:-1], m, n)


def certified_bracket(
    q: torch.Tensor, row_policy: torch.Tensor, col_policy: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Bounds on each game's value from any mixed strategies: ``(min_j (x^T A)_j, max_i (A y)_i)``.

    The row strategy ``x`` guarantees at least the lower bound and the column strategy ``y``
    concedes at most the upper one, so the true value lies in between whatever ``x``, ``y`` are.
    """
    lower = torch.einsum("bm,bmn->bn", row_policy, q).amin(dim=1)
    upper = torch.einsum("bmn,bn->bm", q, col_policy).amax(dim=1)
    return lower, upper


def solve_matrix_games(
    q: torch.Tensor, *, backend: Backend = "auto"
) -> tuple[torch.Tensor, torch.Tensor]:
    """Value and maximin row strategy of each zero-sum game ``q[b]`` (row player maximises).

    :param q: payoffs ``[B, m, n]`` to the row player, float32 or float64, any device.
    :param backend: ``"auto"`` (numba on CPU tensors, torch elsewhere), ``"torch"`` (the
        batched lock-step simplex, any device) or ``"numba"`` (one compiled simplex per
        game, CPU tensors only).
    :return: ``value [B]`` and ``row_policy [B, m]`` (rows sum to one), in ``q``'s dtype and
        device. The value is exact up to floating-point rounding (a simplex method, not an
        iterative approximation); games with a pure saddle point get the pure maximin row.
    """
    value, row_policy, _ = solve_matrix_games_full(q, backend=backend)
    return value, row_policy


def solve_matrix_games_full(
    q: torch.Tensor, *, backend: Backend = "auto"
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """As :func:`solve_matrix_games`, also returning the minimax column strategy ``[B, n]``."""
    if q.ndim != 3 or q.shape[1] < 1 or q.shape[2] < 1:
        raise ValueError(f"solve_matrix_games: expected q of shape [B, m, n], got {tuple(q.shape)}")
    if not q.is_floating_point():
        raise TypeError(f"solve_matrix_games: expected a float tensor, got {q.dtype}")
    if backend == "auto":
        backend = "numba" if q.device.type == "cpu" else "torch"
    if backend not in ("torch", "numba"):
        raise ValueError(f"solve_matrix_games: unknown backend {backend!r}")
    if backend == "numba" and q.device.type != "cpu":
        raise ValueError(f"solve_matrix_games: backend 'numba' needs a CPU tensor, got {q.device}")
    batch, m, n = q.shape
    if batch == 0:
        return q.new_zeros((0,)), q.new_zeros((0, m)), q.new_zeros((0, n))
    if backend == "numba":
        return _solve_numba(q)
    return _solve_torch(q)


def _solve_numba(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """CPU path: the compiled kernel writes straight into the output tensors' memory."""
    from algos.minimax_numba import solve_games_into

    dtype = q.dtype if q.dtype in (torch.float32, torch.float64) else torch.float64
    games = np.ascontiguousarray(q.detach().to(dtype).numpy())
    batch, m, n = q.shape
    value = torch.empty(batch, dtype=dtype)
    row_policy = torch.empty(batch, m, dtype=dtype)
    col_policy = torch.empty(batch, n, dtype=dtype)
    solve_games_into(games, value.numpy(), row_policy.numpy(), col_policy.numpy())
    if dtype != q.dtype:
        return value.to(q.dtype), row_policy.to(q.dtype), col_policy.to(q.dtype)
    return value, row_policy, col_policy


def _solve_torch(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Any device: the lock-step simplex on the whole batch (float32 re-checked in float64)."""
    batch, m, n = q.shape
    a = q.detach().to(torch.float64)
    flat = a.reshape(batch, m * n)
    a_min = flat.amin(dim=1)
    scale = flat.amax(dim=1) - a_min
    scale = torch.where(scale > 0, scale, torch.ones_like(scale))
    # Payoffs mapped into [1, 2]: strictly positive, so the LP below is bounded and the
    # origin is a feasible start (no phase one), and the tolerances are scale-free.
    p = (a - a_min[:, None, None]) / scale[:, None, None] + 1.0

    if q.dtype == torch.float64:
        x, y = _simplex_game(p)
        lower, upper = certified_bracket(a, x, y)
    else:
        # Pivot in float32 (faster), then certify in float64; the rare game whose bracket
        # is not tight enough is solved again in float64.
        x, y = _simplex_game(p.float())
        x, y = x.double(), y.double()
        lower, upper = certified_bracket(a, x, y)
        loose = ~((upper - lower) <= _FLOAT32_GAP * scale)  # NaN counts as loose
        if bool(loose.any()):
            x[loose], y[loose] = _simplex_game(p[loose])
            lower[loose], upper[loose] = certified_bracket(a[loose], x[loose], y[loose])
    value = 0.5 * (lower + upper)

    # Pure saddle points: value exact from the payoffs, strategy the pure maximin row.
    lower_pure, best_row = a.amin(dim=2).max(dim=1)
    upper_pure, best_col = a.amax(dim=1).min(dim=1)
    saddle = lower_pure == upper_pure
    x = torch.where(saddle[:, None], _one_hot(best_row, m, a), x)
    y = torch.where(saddle[:, None], _one_hot(best_col, n, a), y)
    value = torch.where(saddle, lower_pure, value)
    return value.to(q.dtype), x.to(q.dtype), y.to(q.dtype)


def _one_hot(index: torch.Tensor, size: int, like: torch.Tensor) -> torch.Tensor:
    return torch.nn.functional.one_hot(index, size).to(like.dtype)


def _simplex_game(p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Solve ``max 1^T y s.t. p y <= 1, y >= 0`` for every game by a batched tableau simplex.

    With ``p > 0`` the optimum is ``1 / v`` (``v`` the value of ``p``), the optimal ``y``
    scaled by ``v`` is the column player's minimax strategy and the duals (the objective
    row under the slack columns) scaled by ``v`` are the row player's maximin strategy.
    Games that reached optimality leave the working set, which is compacted whenever it
    has halved, so late pivots only touch the few games still pivoting.
    """
    batch, m, n = p.shape
    width = n + m + 1
    tableau = p.new_zeros((batch, m + 1, width))
    tableau[:, :m, :n] = p
    tableau[:, :m, n : n + m] = torch.eye(m, dtype=p.dtype, device=p.device)
    tableau[:, :m, -1] = 1.0
    tableau[:, m, :n] = -1.0
    basis = torch.arange(n, n + m, device=p.device).repeat(batch, 1)

    work_index = torch.arange(batch, device=p.device)
    work_tableau, work_basis = tableau, basis
    eps = _PIVOT_EPS[p.dtype]
    dantzig_pivots = _DANTZIG_PIVOTS_PER_DIM * (m + n)
    # Bland's rule terminates in finitely many pivots; this cap only guards against NaNs.
    max_pivots = dantzig_pivots + 50 * (m + n)
    for pivot in range(max_pivots):
        bland = pivot >= dantzig_pivots
        reduced = work_tableau[:, m, : n + m]
        if bland:  # lowest-index improving column (argmax returns the first maximum)
            improvable = reduced < -eps
            active = improvable.any(dim=1)
            entering = improvable.to(torch.int8).argmax(dim=1)
        else:  # Dantzig: most negative reduced cost
            most_negative, entering = reduced.min(dim=1)
            active = most_negative < -eps
        n_active = int(active.sum())
        if n_active == 0:
            break
        if 2 * n_active <= work_index.shape[0]:
            if work_tableau is not tableau:
                tableau[work_index] = work_tableau
                basis[work_index] = work_basis
            work_index = work_index[active]
            work_tableau, work_basis = tableau[work_index], basis[work_index]
            entering = entering[active]
            active = active[active]
        _pivot(work_tableau, work_basis, entering, active, m, bland, eps)
    if work_tableau is not tableau:
        tableau[work_index] = work_tableau
        basis[work_index] = work_basis

    duals = tableau[:, m, n : n + m].clamp(min=0.0)
    x = duals / duals.sum(dim=1, keepdim=True)
    primal = p.new_zeros((batch, n + m))
    primal.scatter_(1, basis, tableau[:, :m, -1].clamp(min=0.0))
    y_raw = primal[:, :n]
    y = y_raw / y_raw.sum(dim=1, keepdim=True)
    return x, y


def _pivot(
    tableau: torch.Tensor,
    basis: torch.Tensor,
    entering: torch.Tensor,
    active: torch.Tensor,
    m: int,
    bland: bool,
    eps: float,
) -> None:
    """One simplex pivot on column ``entering`` of every active game, in place.

    The leaving row is the minimum-ratio row; under Bland's rule ties go to the lowest
    basic index (with Dantzig's rule, to the first row).
    """
    width = tableau.shape[2]
    column = tableau.gather(2, entering.view(-1, 1, 1).expand(-1, m + 1, 1)).squeeze(2)
    pivot_col = column[:, :m]
    ratio = tableau[:, :m, -1] / pivot_col
    ratio.masked_fill_(pivot_col <= eps, torch.inf)
    if bland:
        best_ratio = ratio.amin(dim=1, keepdim=True)
        tied = ratio <= best_ratio * (1.0 + 1e-12) + 1e-12
        leaving = torch.where(tied, basis, width).argmin(dim=1, keepdim=True)
        best_ratio = ratio.gather(1, leaving)
    else:
        best_ratio, leaving = ratio.min(dim=1, keepdim=True)
    # Bounded LP: an improving column always has a positive entry; guard against round-off.
    active = active & (best_ratio[:, 0] < torch.inf)
    pivot_val = column.gather(1, leaving).masked_fill_(~active[:, None], 1.0)
    pivot_row = tableau.gather(1, leaving.view(-1, 1, 1).expand(-1, 1, width))  # [B, 1, W]
    new_row = pivot_row / pivot_val[:, :, None]
    active_f = active[:, None].to(tableau.dtype)
    factor = column * active_f
    factor.scatter_add_(1, leaving, -active_f)
    tableau.addcmul_(factor[:, :, None], new_row, value=-1.0)
    basis.scatter_(
        1, leaving, torch.where(active[:, None], entering[:, None], basis.gather(1, leaving))
    )


def maximin_action(
    q_matrix: torch.Tensor,
    deterministic: bool = False,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """Own actions ``[B]`` from the maximin mixed strategy of each game ``q_matrix [B, m, n]``.

    ``deterministic`` takes each strategy's most probable action (lowest index on ties);
    otherwise one action is sampled per game, from ``generator`` when given (else torch's
    global generator, which SB3 seeds).
    """
    _, row_policy = solve_matrix_games(q_matrix)
    if deterministic:
        return row_policy.argmax(dim=1)
    probs = row_policy.clamp(min=0.0).to(torch.float64)
    return torch.multinomial(probs, 1, generator=generator).reshape(-1)


def double_minimax_value(q_online: torch.Tensor, q_target: torch.Tensor) -> torch.Tensor:
    """Double-Q game value ``[B]``: maximin strategy of the online games, valued by the target.

    ``min_v sum_u x_u Q_target(s', u, v)`` with ``x`` the online network's maximin strategy:
    the matrix-game analogue of DDQN's "action from the online net, value from the target net".
    """
    _, row_policy = solve_matrix_games(q_online)
    row_policy = row_policy.to(q_target.dtype)
    return torch.einsum("bm,bmn->bn", row_policy, q_target).amin(dim=1)
