"""The batched matrix-game solver against scipy's HiGHS LP, closed forms and degenerate games."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import torch
from scipy.optimize import linprog

from algos.minimax import (
    as_matrix,
    certified_bracket,
    double_minimax_value,
    joint_index,
    maximin_action,
    solve_matrix_games,
    solve_matrix_games_full,
    split_joint_index,
)

TOL = 1e-3  # of each game's payoff range (docs/reading.md §8 and the solver's contract)


def highs_values(games: np.ndarray) -> np.ndarray:
    """Game values by HiGHS: all games stacked into one block-diagonal LP (max sum of values).

    The blocks share no variable, so the joint optimum is each game's own optimum; one LP
    instead of a Python loop keeps the reference fast.
    """
    batch, m, n = games.shape
    width = m + 1  # per game: x_1..x_m, v
    game = np.arange(batch)[:, None, None]
    # Inequalities v - sum_i a_ij x_i <= 0, one row per (game, column j).
    row_of = game * n + np.arange(n)[None, :, None]  # [B, n, 1]
    ineq_rows = np.broadcast_to(row_of, (batch, n, m + 1)).ravel()
    ineq_cols = (game * width + np.arange(m + 1)[None, None, :]).repeat(n, axis=1).ravel()
    ineq_vals = np.concatenate([-games.transpose(0, 2, 1), np.ones((batch, n, 1))], axis=2).ravel()
    a_ub = sp.csr_matrix((ineq_vals, (ineq_rows, ineq_cols)), shape=(batch * n, batch * width))
    eq_rows = np.repeat(np.arange(batch), m)
    eq_cols = (np.arange(batch)[:, None] * width + np.arange(m)[None, :]).ravel()
    a_eq = sp.csr_matrix((np.ones(batch * m), (eq_rows, eq_cols)), shape=(batch, batch * width))
    cost = np.tile(np.r_[np.zeros(m), -1.0], batch)
    bounds = np.tile(np.array([[0.0, np.inf]] * m + [[-np.inf, np.inf]]), (batch, 1))
    result = linprog(
        cost,
        A_ub=a_ub,
        b_ub=np.zeros(batch * n),
        A_eq=a_eq,
        b_eq=np.ones(batch),
        bounds=bounds,
        method="highs",
    )
    assert result.status == 0, result.message
    return result.x.reshape(batch, width)[:, -1]


def payoff_range(games: np.ndarray) -> np.ndarray:
    spread = games.max(axis=(1, 2)) - games.min(axis=(1, 2))
    return np.where(spread > 0, spread, 1.0)


def assert_solutions_valid(games: np.ndarray, dtype: torch.dtype) -> None:
    """Value within TOL of HiGHS; the returned row strategy guarantees that value."""
    q = torch.as_tensor(games, dtype=dtype)
    value, row_policy, col_policy = solve_matrix_games_full(q)
    assert value.dtype == dtype and row_policy.dtype == dtype
    assert value.shape == (games.shape[0],) and row_policy.shape == games.shape[:2]
    reference = highs_values(games)
    spread = payoff_range(games)
    error = np.abs(value.double().numpy() - reference) / spread
    assert error.max() <= TOL, f"worst relative error {error.max():.2e}"
    assert (row_policy >= 0).all() and (col_policy >= 0).all()
    np.testing.assert_allclose(row_policy.double().sum(1).numpy(), 1.0, atol=1e-5)
    np.testing.assert_allclose(col_policy.double().sum(1).numpy(), 1.0, atol=1e-5)
    lower, upper = certified_bracket(
        torch.as_tensor(games), row_policy.double(), col_policy.double()
    )
    assert ((reference - lower.numpy()) / spread).max() <= TOL  # x guarantees the value
    assert ((upper.numpy() - reference) / spread).max() <= TOL  # y concedes no more


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_matches_highs_on_10000_random_games(dtype: torch.dtype) -> None:
    rng = np.random.default_rng(0)
    shapes = {(7, 7): 6000, (2, 2): 800, (3, 5): 800, (5, 3): 800, (6, 7): 800, (1, 4): 400}
    shapes[(4, 1)] = 400
    for (m, n), count in shapes.items():
        scale = rng.choice([1e-2, 1.0, 1e3], size=(count, 1, 1))
        offset = rng.normal(scale=5.0, size=(count, 1, 1))
        games = rng.normal(size=(count, m, n)) * scale + offset
        assert_solutions_valid(games, dtype)


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_matches_highs_on_degenerate_games(dtype: torch.dtype) -> None:
    rng = np.random.default_rng(1)
    games = rng.integers(-2, 3, size=(3000, 7, 7)).astype(np.float64)  # many ties
    games[:300] = games[:300, :1, :]  # all rows equal
    games[300:600] = games[300:600, :, :1]  # all columns equal
    games[600:700] = 3.0  # constant
    games[700:1000, 3] = games[700:1000, 1]  # one duplicated row
    games[1000:1300, :, 5] = games[1000:1300, :, 2]  # one duplicated column
    games[1300:1600, 6] = games[1300:1600, 0] - 1.0  # a strictly dominated row
    assert_solutions_valid(games, dtype)


def test_two_by_two_closed_form() -> None:
    # No saddle: x_1 = (d - c) / (a - b - c + d), value = (ad - bc) / (a - b - c + d).
    a, b, c, d = 2.0, -1.0, -1.0, 1.0
    value, row_policy = solve_matrix_games(torch.tensor([[[a, b], [c, d]]], dtype=torch.float64))
    denominator = a - b - c + d
    assert value.item() == pytest.approx((a * d - b * c) / denominator, abs=1e-12)
    assert row_policy[0, 0].item() == pytest.approx((d - c) / denominator, abs=1e-12)


def test_rock_paper_scissors_is_uniform_with_value_zero() -> None:
    rps = torch.tensor([[[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]]])
    value, row_policy = solve_matrix_games(rps)
    assert value.item() == pytest.approx(0.0, abs=1e-6)
    torch.testing.assert_close(row_policy, torch.full((1, 3), 1.0 / 3.0))


def test_pure_saddle_point_is_exact_and_pure() -> None:
    # Row minima (1, 0, 2.5), column maxima (6, 2.5, 7): saddle at (row 2, column 1).
    games = torch.tensor([[[3.0, 1.0, 4.0], [2.0, 0.0, 5.0], [6.0, 2.5, 7.0]]])
    value, row_policy = solve_matrix_games(games)
    assert value.item() == 2.5
    assert row_policy.tolist() == [[0.0, 0.0, 1.0]]


def test_single_row_and_single_column_games() -> None:
    row_game = torch.tensor([[[4.0, -2.0, 3.0]]])  # 1 x n: the opponent picks the minimum
    col_game = torch.tensor([[[4.0], [-2.0], [3.0]]])  # m x 1: the learner picks the maximum
    assert solve_matrix_games(row_game)[0].item() == -2.0
    value, row_policy = solve_matrix_games(col_game)
    assert value.item() == 4.0 and row_policy.tolist() == [[1.0, 0.0, 0.0]]


def test_strictly_dominated_row_gets_no_weight() -> None:
    rng = np.random.default_rng(2)
    games = rng.normal(size=(500, 4, 4))
    games[:, 3] = games[:, :3].min(axis=1) - 0.5  # row 3 is worse than every other row
    _, row_policy = solve_matrix_games(torch.as_tensor(games))
    assert row_policy[:, 3].abs().max().item() < 1e-9


def test_empty_batch_and_bad_shapes() -> None:
    value, row_policy = solve_matrix_games(torch.zeros(0, 3, 2))
    assert value.shape == (0,) and row_policy.shape == (0, 3)
    with pytest.raises(ValueError, match=r"\[B, m, n\]"):
        solve_matrix_games(torch.zeros(3, 3))
    with pytest.raises(TypeError, match="float"):
        solve_matrix_games(torch.zeros(1, 2, 2, dtype=torch.int64))


def test_joint_index_round_trip_and_as_matrix() -> None:
    u = torch.arange(7).repeat_interleave(5)
    v = torch.arange(5).repeat(7)
    joint = joint_index(u, v, n_opp=5)
    assert joint.tolist() == list(range(35))
    u_back, v_back = split_joint_index(joint, n_opp=5)
    assert torch.equal(u_back, u) and torch.equal(v_back, v)
    q_flat = torch.arange(2 * 35, dtype=torch.float32).reshape(2, 35)
    q = as_matrix(q_flat, 7, 5)
    assert q[1, 3, 4].item() == q_flat[1, joint_index(torch.tensor(3), torch.tensor(4), 5)].item()
    with pytest.raises(ValueError, match="m \\* n"):
        as_matrix(q_flat, 6, 5)


def test_maximin_action_deterministic_and_sampled() -> None:
    game = torch.tensor([[[2.0, -1.0], [-1.0, 1.0]]])  # maximin strategy (0.4, 0.6)
    assert maximin_action(game, deterministic=True).tolist() == [1]
    generator = torch.Generator().manual_seed(0)
    draws = maximin_action(game.expand(20000, 2, 2), generator=generator)
    assert draws.float().mean().item() == pytest.approx(0.6, abs=0.02)
    again = maximin_action(game.expand(20000, 2, 2), generator=torch.Generator().manual_seed(0))
    assert torch.equal(draws, again)


def test_double_minimax_value_uses_online_strategy_and_target_values() -> None:
    online = torch.tensor([[[1.0, 0.0], [0.0, 0.0]]])  # saddle: row 0 is maximin
    target = torch.tensor([[[-3.0, 5.0], [9.0, 9.0]]])
    # Strategy (1, 0) from the online game; valued on the target: min(-3, 5) = -3,
    # whereas the target game's own value would be 9.
    assert double_minimax_value(online, target).item() == -3.0
    assert solve_matrix_games(target)[0].item() == 9.0
    same = torch.randn(50, 4, 3, dtype=torch.float64)
    torch.testing.assert_close(double_minimax_value(same, same), solve_matrix_games(same)[0])


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_runs_on_cuda_unchanged() -> None:
    games = torch.randn(2048, 7, 7)
    value_cpu, policy_cpu = solve_matrix_games(games)
    value_gpu, policy_gpu = solve_matrix_games(games.cuda())
    assert value_gpu.device.type == "cuda" and policy_gpu.device.type == "cuda"
    torch.testing.assert_close(value_gpu.cpu(), value_cpu, atol=1e-5, rtol=0)


def test_float32_games_with_a_loose_bracket_are_solved_again_in_float64(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import algos.minimax

    games = torch.randn(300, 7, 7, generator=torch.Generator().manual_seed(0))
    exact_value, exact_policy = solve_matrix_games(games.double())
    monkeypatch.setattr(algos.minimax, "_FLOAT32_GAP", -1.0)  # no float32 answer is accepted
    value, policy = solve_matrix_games(games)
    # float32 pivoting alone is off by about 1e-6; float64 leaves only float32 rounding.
    torch.testing.assert_close(value, exact_value.float(), atol=2e-7, rtol=0)
    torch.testing.assert_close(policy, exact_policy.float(), atol=2e-7, rtol=0)


def test_bench_perf_algos_reports_the_solver_against_highs(tmp_path: Path) -> None:
    from benchmark.cli import main

    report = tmp_path / "perf_algos.md"
    argv = ["perf", "algos", "--batch", "16", "--repeats", "1", "--skip-recurrent"]
    assert main([*argv, "--markdown", str(report)]) == 0
    lines = report.read_text().splitlines()
    error_row = next(line for line in lines if line.startswith("| solver max"))
    assert float(error_row.split("|")[2]) <= TOL
    assert any(line.startswith("| solve_matrix_games B=16 7x7") for line in lines)
    assert main(["perf", "algos", "--batch", "0"]) == 2


def _random_and_degenerate_games(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    batches = []
    for m, n in ((7, 7), (2, 2), (3, 5), (5, 3), (1, 4), (4, 1)):
        scale = rng.choice([1e-2, 1.0, 1e3], size=(300, 1, 1))
        batches.append(rng.normal(size=(300, m, n)) * scale + rng.normal(size=(300, 1, 1)))
    ties = rng.integers(-2, 3, size=(1000, 7, 7)).astype(np.float64)
    ties[:100] = ties[:100, :1, :]  # all rows equal
    ties[100:200] = ties[100:200, :, :1]  # all columns equal
    ties[200:250] = -1.5  # constant
    ties[250:400, 3] = ties[250:400, 1]  # duplicated row
    ties[400:550, :, 5] = ties[400:550, :, 2]  # duplicated column
    batches.append(ties)
    return batches


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_numba_and_torch_backends_agree_with_each_other_and_highs(dtype: torch.dtype) -> None:
    for games in _random_and_degenerate_games(3):
        q = torch.as_tensor(games, dtype=dtype)
        reference = highs_values(games)
        spread = payoff_range(games)
        answers = {b: solve_matrix_games_full(q, backend=b) for b in ("numba", "torch")}
        for value, row_policy, col_policy in answers.values():
            assert value.dtype == dtype and row_policy.dtype == dtype
            assert col_policy.dtype == dtype
            assert (np.abs(value.double().numpy() - reference) / spread).max() <= TOL
            lower, upper = certified_bracket(
                torch.as_tensor(games), row_policy.double(), col_policy.double()
            )
            assert ((reference - lower.numpy()) / spread).max() <= TOL
            assert ((upper.numpy() - reference) / spread).max() <= TOL
            np.testing.assert_allclose(row_policy.double().sum(1).numpy(), 1.0, atol=1e-5)
            assert (row_policy >= 0).all() and (col_policy >= 0).all()
        gap = (answers["numba"][0].double() - answers["torch"][0].double()).abs().numpy()
        assert (gap / spread).max() <= 1e-5


@pytest.mark.parametrize("backend", ["numba", "torch"])
def test_both_backends_solve_saddles_and_thin_games_exactly(backend: str) -> None:
    saddle = torch.tensor([[[3.0, 1.0, 4.0], [2.0, 0.0, 5.0], [6.0, 2.5, 7.0]]])
    value, row_policy = solve_matrix_games(saddle, backend=backend)
    assert value.item() == 2.5 and row_policy.tolist() == [[0.0, 0.0, 1.0]]
    assert solve_matrix_games(torch.tensor([[[4.0, -2.0, 3.0]]]), backend=backend)[0] == -2.0
    value, row_policy = solve_matrix_games(torch.tensor([[[4.0], [-2.0], [3.0]]]), backend=backend)
    assert value.item() == 4.0 and row_policy.tolist() == [[1.0, 0.0, 0.0]]
    rps = torch.tensor(
        [[[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]]], dtype=torch.float64
    )
    value, row_policy = solve_matrix_games(rps, backend=backend)
    assert abs(value.item()) < 1e-12
    torch.testing.assert_close(row_policy, torch.full((1, 3), 1.0 / 3.0, dtype=torch.float64))


def test_auto_backend_is_numba_on_cpu_and_bad_backends_are_refused(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import algos.minimax

    games = torch.randn(64, 5, 4, generator=torch.Generator().manual_seed(4))
    expected = solve_matrix_games(games, backend="numba")

    def refuse(q: torch.Tensor) -> None:
        raise AssertionError("auto must not take the torch path on CPU")

    monkeypatch.setattr(algos.minimax, "_solve_torch", refuse)
    value, row_policy = solve_matrix_games(games)
    assert torch.equal(value, expected[0]) and torch.equal(row_policy, expected[1])
    with pytest.raises(ValueError, match="unknown backend"):
        solve_matrix_games(games, backend="scipy")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="CPU tensor"):
        solve_matrix_games(torch.zeros(1, 2, 2, device="meta"), backend="numba")


def test_numba_backend_takes_views_grad_tensors_and_half_precision() -> None:
    game = torch.tensor([[[2.0, -1.0], [-1.0, 1.0]]])  # value 0.2, maximin (0.4, 0.6)
    value, row_policy = solve_matrix_games(game.expand(5, 2, 2), backend="numba")
    torch.testing.assert_close(value, torch.full((5,), 0.2))
    torch.testing.assert_close(row_policy, torch.tensor([[0.4, 0.6]]).expand(5, 2))
    grad_game = game.clone().requires_grad_(True)
    assert solve_matrix_games(grad_game, backend="numba")[0].requires_grad is False
    transposed = torch.randn(30, 6, 4, dtype=torch.float64).transpose(1, 2)  # not contiguous
    torch.testing.assert_close(
        solve_matrix_games(transposed, backend="numba")[0],
        solve_matrix_games(transposed.contiguous(), backend="torch")[0],
    )
    value, row_policy = solve_matrix_games(game.half(), backend="numba")
    assert value.dtype == torch.float16 and row_policy.dtype == torch.float16
    assert value.item() == pytest.approx(0.2, abs=1e-3)


def test_torch_backend_float32_games_with_a_loose_bracket_are_solved_again_in_float64(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import algos.minimax

    games = torch.randn(300, 7, 7, generator=torch.Generator().manual_seed(0))
    exact_value, exact_policy = solve_matrix_games(games.double(), backend="torch")
    monkeypatch.setattr(algos.minimax, "_FLOAT32_GAP", -1.0)  # no float32 answer is accepted
    value, policy = solve_matrix_games(games, backend="torch")
    torch.testing.assert_close(value, exact_value.float(), atol=2e-7, rtol=0)
    torch.testing.assert_close(policy, exact_policy.float(), atol=2e-7, rtol=0)


@pytest.mark.parametrize("backend", ["numba", "torch"])
def test_a_nan_payoff_gives_a_nan_answer_for_that_game_only(backend: str) -> None:
    games = torch.randn(3, 4, 4, dtype=torch.float64, generator=torch.Generator().manual_seed(5))
    games[1, 2, 2] = float("nan")
    value, row_policy = solve_matrix_games(games, backend=backend)
    assert value[1].isnan() and row_policy[1].isnan().all()
    clean_value, _ = solve_matrix_games(games[[0, 2]], backend=backend)
    torch.testing.assert_close(value[[0, 2]], clean_value)
