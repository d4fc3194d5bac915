"""The runner's configs: shipped files load; bad ones fail naming file, field, allowed values."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    ConfigError,
    DerivedExperiment,
    Experiment,
    list_experiments,
    load_experiment,
    load_hyperparams,
    load_paper_results,
    load_profile,
    load_profiles,
    parse_overrides,
    resolve_run,
)
from envs.scenario import config_dir

# The paper's Table 3 under docs/reading.md §8's row reading: (alpha, gamma, eps0, tau, batch).
TABLE_3 = {
    "lstm_dqn_her": (0.001, 0.9, 0.99, 0.005, 512),
    "lstm_dqn": (0.001, 0.9, 0.99, 0.005, 512),
    "dqn": (0.002, 0.95, 0.99, 0.005, 1024),
    "ddqn": (0.001, 0.91, 0.99, 1.0, 2048),  # tau "None": hard copy
    "dueling_dqn": (0.003, 0.93, 0.99, 0.005, 1024),
}


def _write(tmp_path: Path, name: str, data: object) -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


def _shipped(name: str) -> dict:
    return yaml.safe_load((config_dir() / name).read_text())


def test_shipped_configs_load() -> None:
    hyperparams = load_hyperparams()
    assert set(hyperparams.algorithms) == set(ALGORITHM_ORDER)
    assert set(list_experiments()) >= {"fig10", "fig11", "fig12"}
    fig10, fig11, fig12 = (load_experiment(n) for n in ("fig10", "fig11", "fig12"))
    assert isinstance(fig10, Experiment) and fig10.scenarios == ["fig9a", "fig9b"]
    assert isinstance(fig11, Experiment) and fig11.scenarios == ["fig9c"]
    assert fig11.checkpoint_every == 1000 and fig11.evaluation.rounds == 100
    assert set(fig11.evaluation.opponents) == {"expert", "pursuit", "evade", "straight", "random"}
    assert isinstance(fig12, DerivedExperiment) and fig12.uses.experiment == "fig10"
    assert set(load_profiles()) == {"smoke", "quick", "medium", "large", "ablation", "paper"}
    claims = load_paper_results()
    assert claims.win_rate_vs_expert["lstm_dqn_her"] == pytest.approx(0.60)
    assert claims.convergence_episode.fig10["fig9a"]["lstm_dqn"] == 700


@pytest.mark.parametrize("algo", ALGORITHM_ORDER)
def test_table_3_values(algo: str) -> None:
    merged = load_hyperparams().merged(algo)
    alpha, gamma, eps0, tau, batch = TABLE_3[algo]
    assert merged["learning_rate"] == alpha and merged["gamma"] == gamma
    assert merged["exploration_initial_eps"] == eps0 and merged["tau"] == tau
    assert merged["batch_size"] == batch and merged["buffer_size"] == 1_000_000
    if algo.startswith("lstm"):
        assert merged["sequence_length"] == 100


def test_profile_changes_budgets_only() -> None:
    hyperparams, experiment = load_hyperparams(), load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    configs = {
        name: resolve_run(experiment, "lstm_dqn_her", "fig9c", 0, name, load_profile(name),
                          hyperparams, reading="paper")
        for name in ("smoke", "quick", "paper")
    }
    budget_keys = {"profile", "timesteps", "evaluation"}
    paper = configs["paper"].as_json()
    for config in configs.values():
        stored = config.as_json()
        for key in set(stored) - budget_keys:
            assert stored[key] == paper[key], key
        assert {k: v for k, v in stored["evaluation"].items() if k != "rounds"} == {
            k: v for k, v in paper["evaluation"].items() if k != "rounds"}
    assert configs["paper"].timesteps == experiment.timesteps
    assert configs["smoke"].timesteps < configs["quick"].timesteps


def test_overrides_reach_hyperparameters_and_run_keys() -> None:
    hyperparams, experiment = load_hyperparams(), load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    overrides = parse_overrides(["learning_rate=5e-4", "minimax=true", "timesteps=3000",
                                 "evaluation.rounds=10", "policy_kwargs.net_arch=[32, 32]"])
    config = resolve_run(experiment, "dqn", "fig9c", 3, "smoke", load_profile("smoke"),
                         hyperparams, overrides, reading="paper")
    assert config.hyperparams["learning_rate"] == 5e-4
    assert config.minimax is True and config.timesteps == 3000
    assert config.evaluation.rounds == 10
    assert config.hyperparams["policy_kwargs"]["net_arch"] == [32, 32]


def test_exploration_cap_is_resolved_into_the_stored_fraction() -> None:
    """``exploration_max_decisions`` keeps epsilon's decay within the first N decisions
    whatever the budget: where it binds the run stores the fraction it trains with (the
    same config as that fraction given directly), where it does not the config is the one
    without it (runs it leaves alone keep their identity); a bad value names the key."""
    hyperparams, experiment = load_hyperparams(), load_experiment("fig11")
    assert isinstance(experiment, Experiment)

    def stored(*overrides: str) -> dict:
        return resolve_run(experiment, "dqn", "fig9c", 0, "smoke", load_profile("smoke"),
                           hyperparams, parse_overrides(["timesteps=4000", *overrides]),
                           reading="paper").as_json()

    assert stored()["hyperparams"]["exploration_fraction"] == 0.3  # Table 3: 1,200 decisions
    assert stored("exploration_max_decisions=400") == stored("exploration_fraction=0.1")
    assert stored("exploration_max_decisions=1200") == stored()
    assert stored("exploration_max_decisions=5000") == stored()
    assert stored("timesteps=8000", "exploration_max_decisions=400") == stored(
        "timesteps=8000", "exploration_fraction=0.05")
    for bad in ("0", "-3", "fast", "true", "1.5"):
        with pytest.raises(ConfigError, match="exploration_max_decisions: expected a "
                                              "positive integer, got"):
            stored(f"exploration_max_decisions={bad}")


def test_unknown_hyperparameter_override_names_allowed_ones() -> None:
    hyperparams, experiment = load_hyperparams(), load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    with pytest.raises(ConfigError, match=r"learning_rat.*allowed: .*learning_rate"):
        resolve_run(experiment, "dqn", "fig9c", 0, "smoke", load_profile("smoke"), hyperparams,
                    parse_overrides(["learning_rat=0.1"]), reading="paper")
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        parse_overrides(["learning_rate"])
    with pytest.raises(ConfigError, match="timesteps: expected a positive integer"):
        resolve_run(experiment, "dqn", "fig9c", 0, "smoke", load_profile("smoke"), hyperparams,
                    parse_overrides(["timesteps=-5"]), reading="paper")


def test_ill_typed_overrides_fail_in_one_line_before_training(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from benchmark.cli import main

    hyperparams, experiment = load_hyperparams(), load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    cases = {"learning_rate=abc": r"--set learning_rate='abc': expected float \| Callable",
             "batch_size=0.5": r"--set batch_size=0.5: expected int",
             "train_freq=often": r"--set train_freq='often': expected int \| tuple\[int, str\]"}
    for text, pattern in cases.items():
        for algo in ("dqn", "lstm_dqn_her"):
            with pytest.raises(ConfigError, match=pattern):
                resolve_run(experiment, algo, "fig9c", 0, "smoke", load_profile("smoke"),
                            hyperparams, parse_overrides([text]), reading="paper")
    runs = tmp_path / "runs"
    assert main(["train", "dqn", "--profile", "smoke", "--runs", str(runs),
                 "--set", "learning_rate=abc"]) == 2
    out = capsys.readouterr().out.strip()
    assert out.count("\n") == 0 and "learning_rate='abc': expected float" in out
    assert not runs.exists()


def test_unknown_key_names_file_field_and_allowed(tmp_path: Path) -> None:
    data = _shipped("experiments/fig11.yaml")
    data["evaluation"]["round"] = 100
    path = _write(tmp_path, "bad.yaml", data)
    with pytest.raises(ConfigError) as error:
        load_experiment(path)
    message = str(error.value)
    assert str(path) in message and "evaluation.round" in message
    assert "allowed here: network, opponents, rounds, seed" in message


def test_wrong_type_and_bad_values(tmp_path: Path) -> None:
    data = _shipped("experiments/fig11.yaml")
    data["checkpoint_every"] = "often"
    data["evaluation"]["opponents"] = ["expert", "ace"]
    data["algorithms"] = ["dqn", "rainbow"]
    with pytest.raises(ConfigError) as error:
        load_experiment(_write(tmp_path, "bad.yaml", data))
    message = str(error.value)
    assert "field 'checkpoint_every'" in message and "'often'" in message
    assert "unknown opponent 'ace'" in message and "straight" in message
    assert "unknown algorithm 'rainbow'" in message and "lstm_dqn_her" in message


def test_unknown_scenario(tmp_path: Path) -> None:
    data = _shipped("experiments/fig10.yaml")
    data["scenarios"] = ["fig9z"]
    with pytest.raises(ConfigError, match=r"unknown scenario 'fig9z'; allowed: fig9a, fig9b"):
        load_experiment(_write(tmp_path, "bad.yaml", data))


def test_missing_files_and_names(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"absent\.yaml: experiment file not found"):
        load_experiment(tmp_path / "absent.yaml")
    with pytest.raises(ConfigError,
                       match=r"no experiment named 'fig99'; available: ablations, fig10"):
        load_experiment("fig99")
    with pytest.raises(ConfigError,
                       match="unknown profile; allowed: smoke, quick, medium, large, "
                             "ablation, paper"):
        load_profile("huge")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_paper_results(_write(tmp_path, "broken.yaml", "win_rate_vs_expert: [1,"))


def test_hyperparams_file_checks_each_algorithm(tmp_path: Path) -> None:
    data = _shipped("hyperparams.yaml")
    data["algorithms"]["dqn"]["hyperparams"]["sequence_length"] = 100  # DQN takes no sequences
    path = _write(tmp_path, "hyperparams.yaml", data)
    with pytest.raises(ConfigError) as error:
        load_hyperparams(path)
    message = str(error.value)
    assert str(path) in message and "algorithms.dqn.hyperparams" in message
    assert "sequence_length" in message and "allowed:" in message
    data = _shipped("hyperparams.yaml")
    data["algorithms"]["ddqn"]["env_id"] = "CartPole-v1"
    with pytest.raises(ConfigError, match=r"algorithms\.ddqn\.env_id"):
        load_hyperparams(_write(tmp_path, "hyperparams.yaml", data))


def test_profile_validation(tmp_path: Path) -> None:
    path = _write(tmp_path, "profiles.yaml", {"tiny": {"timesteps": 0, "seeds": [0]}})
    with pytest.raises(ConfigError, match=r"(?s)profile 'tiny'.*field 'timesteps'"):
        load_profiles(path)
    path = _write(tmp_path, "profiles.yaml", {"tiny": {"timesteps": 10, "seeds": [-1]}})
    with pytest.raises(ConfigError, match="non-negative"):
        load_profiles(path)
