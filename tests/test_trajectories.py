"""Fig. 12: choosing the best checkpoint, recording its round, and the files written."""

from __future__ import annotations

import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import algos
import envs  # noqa: F401  (registers the gymnasium ids)
from benchmark.experiments import evaluation as evaluate
from benchmark.experiments.runs import RunPaths, load_model, write_json_atomic
from benchmark.reporting import trajectories
from envs.tacview import RoundEvent, RoundRecord, read_acmi, round_record_from_acmi

TINY_LSTM = {"learning_starts": 50, "lstm_hidden_size": 16, "fc_before": (16,),
             "fc_after": (16,), "sequence_length": 10, "batch_size": 8}


def her_run(root: Path, scenario: str, seed: int) -> RunPaths:
    """A fig10 LSTM-DQN-HER run with two tiny checkpoints, trained briefly, not evaluated."""
    run = RunPaths.of(root, "fig10", "lstm_dqn_her", scenario, seed)
    write_json_atomic(run.config, {
        "experiment": "fig10", "algo": "lstm_dqn_her", "scenario": scenario, "seed": seed,
        "profile": "test", "env_id": "TZSG3D-Goal-v0", "opponent": "expert",
        "timesteps": 200, "checkpoint_every": 100, "minimax": False,
        "hyperparams": TINY_LSTM,
        "evaluation": {"opponents": ["expert"], "rounds": 2, "seed": 0},
    })
    env = gym.make("TZSG3D-Goal-v0", scenario=scenario, opponent="expert")
    model = algos.build("lstm_dqn_her", env, seed=seed, device="cpu", **TINY_LSTM)
    for steps in (100, 200):
        model.learn(steps - model.num_timesteps, reset_num_timesteps=False)
        model.save(str(run.checkpoint(steps)))
        write_json_atomic(run.checkpoint_meta(steps), {"timesteps": steps, "episodes": 0})
    return run


@pytest.fixture(scope="module")
def runs_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """fig9a: two evaluated seeds and one unevaluated; fig9b: a run with no evaluations."""
    root = tmp_path_factory.mktemp("runs")
    for seed in (0, 1):
        evaluate.evaluate_run(her_run(root, "fig9a", seed))
    her_run(root, "fig9a", 2)
    her_run(root, "fig9b", 0)
    return root


def fake_run(root: Path, seed: int, results: dict[int, tuple[int, int]]) -> RunPaths:
    """A run whose evaluations say ``{timesteps: (wins, losses)}`` against the expert."""
    run = RunPaths.of(root, "fig10", "lstm_dqn_her", "fig9a", seed)
    write_json_atomic(run.config, {
        "experiment": "fig10", "algo": "lstm_dqn_her", "scenario": "fig9a", "seed": seed,
        "profile": "test", "env_id": "TZSG3D-Goal-v0", "opponent": "expert",
        "timesteps": max(results), "checkpoint_every": 100, "minimax": False,
        "hyperparams": TINY_LSTM,
        "evaluation": {"opponents": ["expert"], "rounds": 2, "seed": 0},
    })
    for timesteps, (wins, losses) in results.items():
        run.checkpoint(timesteps).parent.mkdir(parents=True, exist_ok=True)
        run.checkpoint(timesteps).write_bytes(b"")
        write_json_atomic(run.evaluation(timesteps), {
            "checkpoint": f"step_{timesteps:07d}", "timesteps": timesteps, "episodes": 1,
            "rounds": 10, "seed": 0,
            "opponents": {"expert": {"wins": wins, "losses": losses,
                                     "draws": 10 - wins - losses},
                          "random": {"wins": 10, "losses": 0, "draws": 0}},
        })
    return run


def test_best_checkpoint_tie_breaks(tmp_path: Path) -> None:
    a = fake_run(tmp_path / "a", 0, {1000: (5, 3), 2000: (6, 4), 3000: (6, 2)})
    b = fake_run(tmp_path / "b", 1, {1000: (6, 2), 4000: (4, 0)})
    # Most wins; among 6 wins the fewer losses (2); among those the later checkpoint (3000).
    run, path, record = trajectories.best_checkpoint([a, b])
    assert (run, path.name, record["timesteps"]) == (a, "step_0003000.zip", 3000)
    # Same wins, losses and timesteps in two runs: the lower seed.
    c = fake_run(tmp_path / "c", 7, {3000: (6, 2)})
    d = fake_run(tmp_path / "d", 3, {3000: (6, 2)})
    assert trajectories.best_checkpoint([c, d])[0] == d
    assert trajectories.best_checkpoint([d, c])[0] == d
    # The opponent chosen counts, not the others.
    assert trajectories.best_checkpoint([b], opponent="random")[2]["timesteps"] == 4000
    # An evaluation whose checkpoint is gone is not a candidate.
    a.checkpoint(3000).unlink()
    assert trajectories.best_checkpoint([a])[2]["timesteps"] == 2000
    with pytest.raises(ValueError, match="no evaluated checkpoint"):
        trajectories.best_checkpoint([])


def test_recorded_round_is_the_evaluated_round_and_survives_acmi(runs_root: Path,
                                                                 tmp_path: Path) -> None:
    from envs.tacview import write_acmi

    run = RunPaths.of(runs_root, "fig10", "lstm_dqn_her", "fig9a", 0)
    checkpoint = run.checkpoint(200)
    record, info = trajectories.play_recorded_round(run, checkpoint, "expert", seed=0)
    assert isinstance(record, RoundRecord)
    # The recorded round is round 0 of the batched evaluation (seed 0): same game.
    batched = evaluate.play_rounds(load_model(run, checkpoint), run.load_config(), "expert", 1, 0)
    assert info["outcome"] == batched.outcome[0]
    assert record.times[-1] == pytest.approx(batched.time_s[0])
    assert record.times[-1] == pytest.approx(info["time_s"])
    assert np.all(np.diff(record.times) > 0)

    again = trajectories.record_round(run, checkpoint, "expert", seed=0)
    np.testing.assert_array_equal(again.states, record.states)  # deterministic

    back = round_record_from_acmi(read_acmi(write_acmi(tmp_path / "round.acmi", record)))
    np.testing.assert_allclose(back.times, record.times, atol=1e-3)
    np.testing.assert_allclose(back.states[..., :3], record.states[..., :3], atol=0.05)
    np.testing.assert_array_equal(back.health, record.health)
    assert [(e.kind, e.shooter, e.target) for e in back.events] == [
        (e.kind, e.shooter, e.target) for e in record.events
    ]


def test_plot_round_3d_writes_a_png_with_events(tmp_path: Path) -> None:
    t = np.linspace(0.0, 35.0, 351)
    states = np.zeros((len(t), 2, 7))
    states[:, 0, 0], states[:, 0, 2] = 300.0 * t, 6000.0 + 10.0 * t
    states[:, 1, 1], states[:, 1, 2] = 250.0 * t, 7000.0 - 20.0 * t
    states[:, :, 3] = 300.0
    health = np.full((len(t), 2), 3)
    health[200:, 1] = 2
    events = [RoundEvent(20.0, "hit", 0, 1), RoundEvent(35.0, "crash", -1, 1)]
    path = trajectories.plot_round_3d(RoundRecord(t, states, health, events),
                                      tmp_path / "out" / "fig.png", "a title")
    assert path == tmp_path / "out" / "fig.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in path.parent.iterdir()] == ["fig.png"]  # no temporary left


def test_write_fig12_writes_both_files_and_skips_missing_scenarios(runs_root: Path,
                                                                   tmp_path: Path) -> None:
    out = tmp_path / "reports"
    written = trajectories.write_fig12(runs_root, out)
    assert [w["scenario"] for w in written] == ["fig9a"]  # fig9b has no evaluated run
    entry = written[0]
    assert set(entry) == {"scenario", "run", "checkpoint", "figure", "acmi", "outcome",
                          "duration_s", "wins_vs_expert"}
    assert Path(entry["figure"]) == out / "figures" / "fig12a.png"
    assert Path(entry["acmi"]) == out / "acmi" / "fig12a.acmi"
    assert Path(entry["figure"]).read_bytes()[:4] == b"\x89PNG"
    acmi = read_acmi(entry["acmi"])
    assert set(acmi.objects) == {"101", "102"}
    # The chosen checkpoint is the best of the evaluated seeds (the unevaluated seed 2 is not).
    candidates = [RunPaths.of(runs_root, "fig10", "lstm_dqn_her", "fig9a", s) for s in (0, 1)]
    best_run, best_path, best_record = trajectories.best_checkpoint(candidates)
    assert (entry["run"], entry["checkpoint"]) == (str(best_run.root), str(best_path))
    assert entry["wins_vs_expert"] == best_record["opponents"]["expert"]["wins"]
    assert entry["outcome"] in ("win", "loss", "draw")
    assert entry["duration_s"] == pytest.approx(
        round_record_from_acmi(acmi).times[-1], abs=1e-3)
    assert not (out / "figures" / "fig12b.png").exists()

    assert trajectories.write_fig12(tmp_path / "no_runs", tmp_path / "empty") == []


def test_fig12_flies_the_runs_of_the_reading_asked_for(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Under the default reading Fig. 12 looks for the runs labelled by that reading's rules
    (``fig9a-<digest>``), under the paper's for ``fig9a`` itself."""
    asked: list[str] = []
    monkeypatch.setattr(trajectories, "_fig12_runs",
                        lambda root, experiment, algo, label: asked.append(label) or [])
    assert trajectories.write_fig12(tmp_path, tmp_path / "out", "default") == []
    assert trajectories.write_fig12(tmp_path, tmp_path / "out") == []
    digest = r"-[0-9a-f]{8}"
    assert [a.split("-")[0] for a in asked] == ["fig9a", "fig9b"] * 2
    assert all(re.fullmatch(rf"fig9[ab]{digest}", a) for a in asked[:2])
    assert asked[2:] == ["fig9a", "fig9b"]


def test_fig12_finds_the_model_in_whichever_root_holds_it(runs_root: Path,
                                                          tmp_path: Path) -> None:
    """Results exported without models, then Fig. 12's model alone beside them: the figure
    flies the checkpoint it flies from the runs root itself, and with several roots the
    one whose model is on disk."""
    from benchmark.experiments.export import export_checkpoints, export_run

    results = tmp_path / "results"
    for run in (RunPaths.of(runs_root, "fig10", "lstm_dqn_her", "fig9a", s) for s in (0, 1)):
        export_run(run, results / run.root.relative_to(runs_root))
    assert trajectories.fig12_choices(results) == []  # no model: nothing to fly
    (choice,) = trajectories.fig12_choices(runs_root)
    (from_both,) = trajectories.fig12_choices([results, runs_root])
    assert from_both["checkpoint"] == choice["checkpoint"]
    (copy,) = export_checkpoints(runs_root, results, [choice["checkpoint"]])
    assert copy == results / choice["checkpoint"].relative_to(runs_root)
    assert copy.read_bytes() == choice["checkpoint"].read_bytes()
    (found,) = trajectories.fig12_choices(results)
    assert found["checkpoint"] == copy and found["evaluation"] == choice["evaluation"]
    assert [p.name for p in results.rglob("*.zip")] == [copy.name]  # that model alone
    with pytest.raises(ValueError, match="not under the runs root"):
        export_checkpoints(tmp_path / "elsewhere", results, [choice["checkpoint"]])


def test_bench_export_fig12_models_copies_the_checkpoint_fig12_flies(runs_root: Path,
                                                                    tmp_path: Path) -> None:
    import shutil

    from benchmark.cli import main

    runs = tmp_path / "runs"
    shutil.copytree(runs_root, runs)
    for seed in (0, 1):  # finished, as `bench export` wants them
        run = RunPaths.of(runs, "fig10", "lstm_dqn_her", "fig9a", seed)
        write_json_atomic(run.train_done, {"wall_s": 1.0})
        write_json_atomic(run.eval_done, {"evaluations": 2})
    (choice,) = trajectories.fig12_choices(runs)
    out = tmp_path / "exported"
    assert main(["export", str(out), "--runs", str(runs), "--fig12-models"]) == 0
    assert sorted(out.rglob("*.zip")) == [out / choice["checkpoint"].relative_to(runs)]
    (again,) = trajectories.fig12_choices(out)
    assert again["evaluation"] == choice["evaluation"]
