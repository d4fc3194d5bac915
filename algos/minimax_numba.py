"""CPU backend of :func:`algos.minimax.solve_matrix_games`: one compiled simplex per game.

On a CPU the lock-step torch simplex spends its time in per-operation overhead (a 7 x 7
game is a few hundred flops per pivot), so here each game is solved on its own by a
simplex compiled with numba, in a plain loop over the batch. The pivot rules are the torch
backend's, on the condensed ``(m + 1) x (n + 1)`` tableau (the slack columns of the full
tableau are implicit: a pivot swaps a row and a column label), always in float64:

* pure saddle points are detected first (value and pure strategies exact from the
  payoffs) and skip the simplex;
* payoffs mapped into ``[1, 2]``; ``max 1^T y s.t. P y <= 1, y >= 0`` from the slack basis;
* Dantzig's rule for ``2 (m + n)`` pivots, then Bland's rule (which cannot cycle);
* the answer is the midpoint of the float64 bracket ``min_j (x^T A)_j <= v* <= max_i (A y)_i``.

Inputs and outputs are numpy arrays of one float dtype (float32 or float64); everything in
between is float64, so float32 games need no re-check. All kernels live in this one file,
which is what numba's on-disk cache checks for changes.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["solve_games_into"]

# Same tolerances and pivot budget as the torch backend's float64 path.
_PIVOT_EPS = 1e-9
_DANTZIG_PIVOTS_PER_DIM = 2
_TIE_REL = 1e-12


@numba.njit(cache=True, error_model="numpy", inline="always")
def _pivot(
    tableau: np.ndarray, row_label: np.ndarray, col_label: np.ndarray, bland: bool, eps: float
) -> bool:
    """One pivot of the condensed tableau in place; ``False`` once no column improves.

    Variables are numbered as in the full tableau (``y_j`` is ``j``, slack ``i`` is
    ``n + i``), so Bland's lowest-index rule and the ties are the full tableau's.
    """
    m = tableau.shape[0] - 1
    n = tableau.shape[1] - 1
    entering = -1
    best = -eps
    for j in range(n):
        reduced = tableau[m, j]
        if reduced < -eps:
            if bland:  # lowest-index improving variable
                better = entering < 0 or col_label[j] < col_label[entering]
            else:  # Dantzig: most negative reduced cost, lowest index on ties
                better = reduced < best or (
                    reduced == best and entering >= 0 and col_label[j] < col_label[entering]
                )
            if better:
                best = reduced
                entering = j
    if entering < 0:
        return False
    leaving = -1
    best_ratio = np.inf
    for i in range(m):
        column = tableau[i, entering]
        if column > eps:
            ratio = tableau[i, n] / column
            if ratio < best_ratio:
                best_ratio = ratio
                leaving = i
    if leaving < 0:  # bounded LP: only round-off gets here
        return False
    if bland:  # among (near-)ties, the lowest basic index leaves
        limit = best_ratio * (1.0 + _TIE_REL) + _TIE_REL
        for i in range(m):
            column = tableau[i, entering]
            tied = column > eps and tableau[i, n] / column <= limit
            if tied and row_label[i] < row_label[leaving]:
                leaving = i
    inverse = 1.0 / tableau[leaving, entering]
    for j in range(n + 1):
        tableau[leaving, j] *= inverse
    for i in range(m + 1):
        factor = tableau[i, entering]
        if i != leaving and factor != 0.0:
            for j in range(n + 1):
                tableau[i, j] -= factor * tableau[leaving, j]
            tableau[i, entering] = -factor * inverse
    tableau[leaving, entering] = inverse
    row_label[leaving], col_label[entering] = col_label[entering], row_label[leaving]
    return True


@numba.njit(cache=True, error_model="numpy")
def _solve_one(
    a: np.ndarray,
    tableau: np.ndarray,
    row_label: np.ndarray,
    col_label: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
) -> float:
    """Value of game ``a [m, n]``; strategies into ``x [m]``, ``y [n]`` (float64 scratch)."""
    m, n = a.shape
    a_min = np.inf
    a_max = -np.inf
    has_nan = False
    for i in range(m):
        for j in range(n):
            a_min = min(a_min, a[i, j])
            a_max = max(a_max, a[i, j])
            has_nan |= np.isnan(a[i, j])
    if has_nan:  # a NaN payoff must show in the answer, as in the torch backend
        x[:] = np.nan
        y[:] = np.nan
        return np.nan
    # Pure saddle: max_i min_j == min_j max_i (first row / column on ties, as torch's max).
    lower_pure = -np.inf
    best_row = 0
    for i in range(m):
        row_min = np.inf
        for j in range(n):
            row_min = min(row_min, a[i, j])
        if row_min > lower_pure:
            lower_pure = row_min
            best_row = i
    upper_pure = np.inf
    best_col = 0
    for j in range(n):
        col_max = -np.inf
        for i in range(m):
            col_max = max(col_max, a[i, j])
        if col_max < upper_pure:
            upper_pure = col_max
            best_col = j
    if lower_pure == upper_pure:
        x[:] = 0.0
        y[:] = 0.0
        x[best_row] = 1.0
        y[best_col] = 1.0
        return lower_pure

    scale = a_max - a_min
    if not scale > 0.0:
        scale = 1.0
    # Condensed tableau: rows the basic variables (slacks first), columns the nonbasic
    # ones (the y's first), last column the right-hand side, last row the objective.
    for i in range(m):
        for j in range(n):
            tableau[i, j] = (a[i, j] - a_min) / scale + 1.0
        tableau[i, n] = 1.0
        row_label[i] = n + i
    for j in range(n):
        tableau[m, j] = -1.0
        col_label[j] = j
    tableau[m, n] = 0.0
    dantzig_pivots = _DANTZIG_PIVOTS_PER_DIM * (m + n)
    # Bland's rule terminates in finitely many pivots; the cap only guards against NaNs.
    max_pivots = dantzig_pivots + 50 * (m + n)
    for pivot in range(max_pivots):
        if not _pivot(tableau, row_label, col_label, pivot >= dantzig_pivots, _PIVOT_EPS):
            break

    # Row strategy: the duals of the slacks (objective row, zero while basic); column
    # strategy: the basic y's.
    x[:] = 0.0
    for j in range(n):
        if col_label[j] >= n:
            x[col_label[j] - n] = max(tableau[m, j], 0.0)
    y[:] = 0.0
    for i in range(m):
        if row_label[i] < n:
            y[row_label[i]] = max(tableau[i, n], 0.0)
    total = 0.0
    for i in range(m):
        total += x[i]
    for i in range(m):
        x[i] /= total
    total = 0.0
    for j in range(n):
        total += y[j]
    for j in range(n):
        y[j] /= total
    # Certified bracket on the original payoffs; its midpoint is the value.
    lower = np.inf
    for j in range(n):
        s = 0.0
        for i in range(m):
            s += x[i] * a[i, j]
        lower = min(lower, s)
    upper = -np.inf
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += a[i, j] * y[j]
        upper = max(upper, s)
    return 0.5 * (lower + upper)


@numba.njit(cache=True, error_model="numpy")
def solve_games_into(
    q: np.ndarray, value: np.ndarray, row_policy: np.ndarray, col_policy: np.ndarray
) -> None:
    """Solve every game ``q [B, m, n]`` into ``value [B]``, ``row_policy``, ``col_policy``."""
    batch, m, n = q.shape
    a = np.empty((m, n))
    tableau = np.empty((m + 1, n + 1))
    row_label = np.empty(m, dtype=np.int64)
    col_label = np.empty(n, dtype=np.int64)
    x = np.empty(m)
    y = np.empty(n)
    for b in range(batch):
        for i in range(m):
            for j in range(n):
                a[i, j] = q[b, i, j]
        value[b] = _solve_one(a, tableau, row_label, col_label, x, y)
        for i in range(m):
            row_policy[b, i] = x[i]
        for j in range(n):
            col_policy[b, j] = y[j]
