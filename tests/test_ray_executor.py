"""``bench reproduce --executor ray``: a real local Ray instance gives the same stored results
as the local process pool, finished runs are skipped, a returned run directory is
installed all at once or not at all, and a driver without the cluster's token is refused
with an error saying how to give it (the test cluster runs with RAY_AUTH_MODE=token)."""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

from benchmark.experiments.planning import PlannedRun, plan_runs
from benchmark.experiments.portable_kernels import PORTABLE_KERNELS
from benchmark.experiments.ray_executor import (
    ExecutorError,
    check_ray_arguments,
    execute_on_ray,
    pack_run_directory,
    unpack_run_directory,
)
from benchmark.experiments.runs import RunPaths, write_json_atomic

pytestmark = [pytest.mark.xdist_group("ray"), pytest.mark.slow]

# The same short reproduction for both executors: fig11's five algorithms, one seed, with
# gradient steps after learning starts at 1000 decisions.
REPRODUCE = ["reproduce", "fig11", "--profile", "smoke", "--reading", "paper", "--seeds", "0",
             "--set", "timesteps=1400", "--jobs", "2", "--no-report"]
RAY_PORT_FLAGS = ("--port", "--node-manager-port", "--object-manager-port",
                  "--ray-client-server-port", "--dashboard-agent-listen-port",
                  "--dashboard-agent-grpc-port", "--metrics-export-port",
                  "--runtime-env-agent-port", "--dashboard-port")


def _bench(*args: str) -> list[str]:
    return [sys.executable, "-m", "benchmark.cli", *args]


def _free_ports(count: int) -> list[int]:
    sockets = [socket.socket() for _ in range(count)]
    try:
        for sock in sockets:
            sock.bind(("127.0.0.1", 0))
        return [sock.getsockname()[1] for sock in sockets]
    finally:
        for sock in sockets:
            sock.close()


def _stored_results(runs_root: Path, experiment: str) -> dict[str, object]:
    """Every stored result that must not depend on where or how a run was executed."""
    out: dict[str, object] = {}
    for config in sorted((runs_root / experiment).glob("*/*/seed_*/config.json")):
        paths = RunPaths(config.parent)
        key = str(paths.root.relative_to(runs_root))
        out[key + "/config"] = paths.load_config()
        out[key + "/episodes"] = pd.read_csv(paths.episodes_csv).to_dict("list")
        out[key + "/eval"] = paths.evaluations()
        out[key + "/checkpoints"] = [step for step, _ in paths.checkpoints()]
    return out


@pytest.fixture(scope="module")
def ray_token() -> Iterator[tuple[str, Path]]:
    """A fresh token for the test cluster, in a file of its own (never ``~/.ray``)."""
    token_dir = Path(tempfile.mkdtemp(prefix="tzray-token-"))
    token_path = token_dir / "auth_token"
    token_path.write_text(secrets.token_hex(32))
    token_path.chmod(0o600)
    try:
        yield token_path.read_text(), token_path
    finally:
        shutil.rmtree(token_dir, ignore_errors=True)


@pytest.fixture(scope="module")
def ray_address(ray_token: tuple[str, Path]) -> Iterator[str]:
    """A separate Ray head on free ports (2 CPUs) with token authentication, stopped with
    its process group; while it runs, this process (its in-process drivers and the ``bench``
    subprocesses) holds its token in RAY_AUTH_TOKEN, with RAY_AUTH_MODE=token."""
    token, token_path = ray_token
    ray_script = Path(sys.executable).parent / "ray"
    temp_dir = tempfile.mkdtemp(prefix="tzray-")  # short: Ray's socket paths have a limit
    ports = _free_ports(len(RAY_PORT_FLAGS))
    command = [str(ray_script), "start", "--head", "--block", "--num-cpus", "2",
               "--include-dashboard=false", "--disable-usage-stats",
               "--node-ip-address", "127.0.0.1", "--object-store-memory", str(200 * 2**20),
               "--temp-dir", temp_dir]
    for flag, port in zip(RAY_PORT_FLAGS, ports, strict=True):
        command += [flag, str(port)]
    log_path = Path(temp_dir) / "ray_start.log"
    # The cluster's processes lack the kernel settings the drivers run under: the tasks
    # must get them from the driver, or the executors' results would differ in the bits.
    env = {key: value for key, value in os.environ.items() if key not in PORTABLE_KERNELS}
    env["RAY_USAGE_STATS_ENABLED"] = "0"
    # Token authentication asked for, not left to Ray's default (which differs between
    # versions); the cluster reads its token from the file, the drivers from the variable.
    env.pop("RAY_AUTH_TOKEN", None)
    env.update(RAY_AUTH_MODE="token", RAY_AUTH_TOKEN_PATH=str(token_path))
    with log_path.open("w") as log:
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env,
                                   start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while "Ray runtime started" not in log_path.read_text():
            assert process.poll() is None, log_path.read_text()[-3000:]
            assert time.monotonic() < deadline, log_path.read_text()[-3000:]
            time.sleep(0.2)
        with pytest.MonkeyPatch.context() as driver:  # undone before the cluster stops
            driver.setenv("RAY_AUTH_MODE", "token")
            driver.setenv("RAY_AUTH_TOKEN", token)
            driver.delenv("RAY_AUTH_TOKEN_PATH", raising=False)
            yield f"127.0.0.1:{ports[0]}"
    finally:
        _stop_process_group(process)
        shutil.rmtree(temp_dir, ignore_errors=True)


def _stop_process_group(process: subprocess.Popen) -> None:
    """SIGTERM (Ray drains for up to 30 s), then SIGKILL whatever of the group is left."""
    try:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=10)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        pass
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)


@pytest.fixture(scope="module")
def both_executors(ray_address: str, tmp_path_factory: pytest.TempPathFactory,
                   ) -> tuple[Path, Path, str]:
    root = tmp_path_factory.mktemp("executors")
    ray_runs, local_runs = root / "ray", root / "local"
    # The drivers run under settings the cluster lacks (see ray_address): the same bits on
    # both sides need the tasks to run under the driver's kernel settings.
    driver_env = {**os.environ, **PORTABLE_KERNELS}
    on_ray = subprocess.run(
        _bench(*REPRODUCE, "--runs", str(ray_runs), "--executor", "ray",
               "--address", ray_address),
        capture_output=True, text=True, timeout=600, env=driver_env)
    assert on_ray.returncode == 0, on_ray.stdout[-3000:] + on_ray.stderr[-3000:]
    local = subprocess.run(_bench(*REPRODUCE, "--runs", str(local_runs)),
                           capture_output=True, text=True, timeout=600, env=driver_env)
    assert local.returncode == 0, local.stdout[-3000:] + local.stderr[-3000:]
    return ray_runs, local_runs, on_ray.stdout


def test_ray_and_local_pool_store_the_same_results(
    both_executors: tuple[Path, Path, str], ray_address: str
) -> None:
    ray_runs, local_runs, stdout = both_executors
    on_ray = _stored_results(ray_runs, "fig11")
    assert len(on_ray) == 5 * 4  # five algorithms, four kinds of result each
    assert on_ray == _stored_results(local_runs, "fig11")
    assert stdout.count("done fig11") == 5
    for run in (RunPaths(p.parent) for p in ray_runs.glob("fig11/*/*/seed_0/config.json")):
        assert run.train_done.is_file() and run.eval_done.is_file()
        assert [e["timesteps"] for e in run.evaluations()] == [1000, 1400]
    assert not list(ray_runs.glob("fig11/*/*/.seed_*"))  # no staging directory left behind
    manifest = json.loads((ray_runs / "manifest.json").read_text())
    assert manifest["executor"] == "ray"
    assert manifest["invocations"][-1]["address"] == ray_address
    assert json.loads((local_runs / "manifest.json").read_text())["executor"] == "local"


def test_second_ray_invocation_skips_finished_runs(
    both_executors: tuple[Path, Path, str], ray_address: str
) -> None:
    ray_runs, _, _ = both_executors
    stamps = {p: p.stat().st_mtime_ns for p in ray_runs.glob("fig11/*/*/seed_0/**/*")
              if p.is_file()}
    again = subprocess.run(
        _bench(*REPRODUCE, "--runs", str(ray_runs), "--executor", "ray",
               "--address", ray_address),
        capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stdout[-2000:] + again.stderr[-2000:]
    assert "5 runs (5 already finished)" in again.stdout
    assert stamps == {p: p.stat().st_mtime_ns for p in stamps}


def test_progress_reaches_the_driver_and_a_failed_run_does_not_stop_the_others(
    ray_address: str, tmp_path: Path
) -> None:
    planned = plan_runs(["fig11"], "smoke", [0], tmp_path / "runs", {"timesteps": 1000},
                        reading="paper")
    good = next(run for run in planned if run.config.algo == "dqn")
    bad = PlannedRun(good.config.model_copy(update={"algo": "no_such_algo"}),
                     RunPaths.of(tmp_path / "runs", "fig11", "no_such_algo", "fig9c", 0))
    events: list[tuple[str, ...]] = []

    def on_message(label: str, phase: str, done: int, total: int) -> None:
        events.append(("message", label, phase, f"{done}/{total}"))

    def on_finished(run: PlannedRun, result: dict | None, error: BaseException | None) -> None:
        events.append(("finished", run.label, "ok" if error is None else repr(error)))
        if result is not None:
            assert result["root"] == str(run.paths.root)

    execute_on_ray([bad, good], 2, ray_address, on_message, on_finished)
    finished = {event[1]: event[2] for event in events if event[0] == "finished"}
    assert finished[good.label] == "ok"
    assert "no_such_algo" in finished[bad.label]
    assert good.finished and not bad.paths.root.exists()
    own = [event for event in events if event[1] == good.label]
    assert ("message", good.label, "train", "1000/1000") in own
    assert own[-2:] == [("message", good.label, "evaluate", "1/1"), ("finished", good.label, "ok")]


# What a driver without the cluster's token runs: the error execute_on_ray raises, as JSON.
_CONNECT = """
import json, sys
from benchmark.experiments.ray_executor import ExecutorError, execute_on_ray
try:
    execute_on_ray([], 1, sys.argv[1], print, print)
except ExecutorError as error:
    print(json.dumps({"type": type(error).__name__, "message": str(error)}))
else:
    print(json.dumps({"type": None}))
"""


def _driver_env(token: str | None, home: Path) -> dict[str, str]:
    """This process's environment with ``token`` (or none at all) for the cluster."""
    env = {**os.environ, "RAY_AUTH_MODE": "token", "HOME": str(home), "COLUMNS": "1000"}
    env.pop("RAY_AUTH_TOKEN_PATH", None)
    env.pop("RAY_AUTH_TOKEN", None)
    if token is not None:
        env["RAY_AUTH_TOKEN"] = token
    return env


def _skip_without_token_authentication() -> None:
    ray = pytest.importorskip("ray")
    if not hasattr(ray.exceptions, "AuthenticationError"):
        pytest.skip(f"ray {ray.__version__} has no token authentication")


@pytest.mark.parametrize("wrong", [True, False], ids=["wrong-token", "no-token"])
def test_driver_without_the_clusters_token_is_refused_with_the_fix(
    ray_address: str, ray_token: tuple[str, Path], wrong: bool, tmp_path: Path
) -> None:
    _skip_without_token_authentication()
    token = secrets.token_hex(32) if wrong else None
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-c", _CONNECT, ray_address],
                          capture_output=True, text=True, timeout=120,
                          env=_driver_env(token, tmp_path))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert time.monotonic() - started < 60  # refused at once, not after Ray's retries
    error = json.loads(done.stdout.strip().splitlines()[-1])
    assert error["type"] == "ExecutorError", done.stdout[-2000:] + done.stderr[-2000:]
    message = error["message"]
    assert "\n" not in message
    assert message.startswith(f"--address {ray_address}: cannot authenticate to the Ray "
                              f"cluster (")
    for fix in ("RAY_AUTH_MODE=token", "RAY_AUTH_TOKEN=<token>", "RAY_AUTH_TOKEN_PATH=<file>",
                "`ray get-auth-token` on the head node", "RAY_AUTH_MODE=disabled"):
        assert fix in message
    assert ray_token[0] not in message


def test_bench_reproduce_with_a_wrong_token_is_an_error_not_a_traceback(
    ray_address: str, tmp_path: Path
) -> None:
    _skip_without_token_authentication()
    done = subprocess.run(
        _bench(*REPRODUCE, "--runs", str(tmp_path / "runs"), "--executor", "ray",
               "--address", ray_address),
        capture_output=True, text=True, timeout=300,
        env=_driver_env(secrets.token_hex(32), tmp_path))
    assert done.returncode == 2, done.stdout[-2000:] + done.stderr[-2000:]
    assert "Traceback" not in done.stdout + done.stderr
    (line,) = [line for line in done.stdout.splitlines() if line.startswith("error:")]
    assert line.startswith(f"error: --address {ray_address}: cannot authenticate")
    assert "RAY_AUTH_TOKEN=<token>" in line
    assert not list((tmp_path / "runs").glob("fig11/*/*/seed_0/train_done.json"))


def test_unreachable_address_is_an_error_naming_the_flag(tmp_path: Path) -> None:
    (port,) = _free_ports(1)
    done = subprocess.run(
        _bench(*REPRODUCE, "--runs", str(tmp_path / "runs"), "--executor", "ray",
               "--address", f"127.0.0.1:{port}"),
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stdout[-2000:] + done.stderr[-2000:]
    assert f"--address 127.0.0.1:{port}: no Ray cluster answers there" in done.stdout
    assert not list((tmp_path / "runs").glob("fig11/*/*/seed_0/train_done.json"))


# -- without a cluster ------------------------------------------------------------------------
@pytest.mark.parametrize(("executor", "address", "message"), [
    ("ray", None, "--executor ray needs --address"),
    ("local", "127.0.0.1:6379", "--address is used only with --executor ray"),
])
def test_flag_combinations_that_cannot_work_are_refused(
    executor: str, address: str | None, message: str
) -> None:
    with pytest.raises(ExecutorError, match=message):
        check_ray_arguments(executor, address)
    check_ray_arguments("local", None)


def test_missing_ray_names_the_flag_and_the_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # makes `import ray` raise ImportError
    with pytest.raises(ExecutorError, match=r"--executor ray .*pip install 'tzsg3d\[ray\]'"):
        check_ray_arguments("ray", "auto")


def _finished_run(root: Path, config: dict[str, object]) -> None:
    paths = RunPaths(root)
    write_json_atomic(paths.config, config)
    write_json_atomic(paths.evaluation(1000), {"timesteps": 1000})
    (paths.checkpoints_dir).mkdir(parents=True)
    paths.checkpoint(1000).write_bytes(b"model bytes")
    write_json_atomic(paths.train_done, {"timesteps": 1000})
    write_json_atomic(paths.eval_done, {"checkpoints": 1})


def test_returned_run_replaces_an_unfinished_directory(tmp_path: Path) -> None:
    config = {"experiment": "fig11", "algo": "dqn", "scenario": "fig9c", "seed": 0}
    worker = tmp_path / "worker" / "seed_0"
    _finished_run(worker, config)
    planned = PlannedRun(config, RunPaths.of(tmp_path / "runs", "fig11", "dqn", "fig9c", 0))
    planned.paths.checkpoints_dir.mkdir(parents=True)
    (planned.paths.checkpoints_dir / "step_0000500.zip").write_bytes(b"cut short")
    unpack_run_directory(pack_run_directory(worker), planned)
    assert planned.finished
    assert [step for step, _ in planned.paths.checkpoints()] == [1000]
    assert planned.paths.checkpoint(1000).read_bytes() == b"model bytes"
    assert sorted(p.name for p in planned.paths.root.parent.iterdir()) == ["seed_0"]


def test_returned_run_with_another_config_is_not_installed(tmp_path: Path) -> None:
    planned_config = {"experiment": "fig11", "algo": "dqn", "scenario": "fig9c", "seed": 0,
                      "learning_rate": 1e-3}
    worker = tmp_path / "worker" / "seed_0"
    _finished_run(worker, {**planned_config, "learning_rate": 0.5})
    planned = PlannedRun(planned_config,
                         RunPaths.of(tmp_path / "runs", "fig11", "dqn", "fig9c", 0))
    with pytest.raises(ValueError, match=r"config.json: .*another config.*learning_rate"):
        unpack_run_directory(pack_run_directory(worker), planned)
    assert list(planned.paths.root.parent.iterdir()) == []  # nothing, not even staging
