"""The PostgreSQL test server: optuna storage on it, and how binaries are found or installed."""

from __future__ import annotations

import os
import socket
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

import optuna
import postgres_server
import psycopg2
import pytest
import sqlalchemy
from postgres_server import (
    PostgresSetupError,
    PostgresUnavailable,
    find_server_bindir,
    install_command_prefix,
    install_server_package,
    running_postgres_url,
    start_server,
)

pytestmark = pytest.mark.xdist_group("postgres")


def _write_script(path: Path, body: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return path


def _fake_server_bindir(
    directory: Path, tools: tuple[str, ...] = ("initdb", "pg_ctl", "postgres")
) -> Path:
    for tool in tools:
        _write_script(directory / tool, "exit 0\n")
    return directory


@pytest.fixture(scope="module")
def server_bindir() -> Path:
    """Binaries for tests that start a private server; skips and fails like ``postgres_url``."""
    bindir = postgres_server.find_server_bindir()
    if bindir is None and os.environ.get(postgres_server.URL_ENV):
        pytest.skip(f"no local server binaries; {postgres_server.URL_ENV} names the server")
    try:
        return bindir or postgres_server.find_or_install_server_bindir()
    except PostgresUnavailable as reason:
        pytest.skip(f"PostgreSQL unavailable: {reason}")
    except PostgresSetupError as error:
        pytest.fail(f"PostgreSQL set-up failed: {error}", pytrace=False)


# --- the real server --------------------------------------------------------------------------


def test_optuna_study_persists_across_connections(postgres_url: str) -> None:
    study = optuna.create_study(storage=postgres_url, study_name="quadratic-persist")
    study.optimize(lambda trial: (trial.suggest_float("x", -10, 10) - 2) ** 2, n_trials=5)

    reloaded = optuna.load_study(storage=postgres_url, study_name="quadratic-persist")

    assert len(reloaded.trials) == 5
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in reloaded.trials)
    assert reloaded.best_value == pytest.approx(study.best_value)
    assert reloaded.best_params == study.best_params


def test_sqlalchemy_connects_to_the_test_database(postgres_url: str) -> None:
    engine = sqlalchemy.create_engine(postgres_url)
    try:
        with engine.connect() as connection:
            assert connection.execute(sqlalchemy.text("select 1")).scalar_one() == 1
    finally:
        engine.dispose()


def test_stop_shuts_the_server_down_and_removes_its_files(server_bindir: Path) -> None:
    server = start_server(server_bindir)
    psycopg2.connect(host="127.0.0.1", port=server.port, user="postgres", dbname="postgres").close()

    server.stop()

    assert not server.base_dir.exists()
    with pytest.raises(psycopg2.OperationalError):
        psycopg2.connect(
            host="127.0.0.1", port=server.port, user="postgres", dbname="postgres"
        ).close()


def test_start_failure_reports_the_server_log_and_cleans_up(
    server_bindir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    created: list[Path] = []
    real_mkdtemp = tempfile.mkdtemp

    def recording_mkdtemp(**kwargs: str) -> str:
        created.append(Path(real_mkdtemp(**kwargs)))
        return str(created[-1])

    monkeypatch.setattr(postgres_server.tempfile, "mkdtemp", recording_mkdtemp)
    monkeypatch.setitem(postgres_server.SERVER_SETTINGS, "shared_buffers", "'lots'")

    with pytest.raises(PostgresSetupError, match="shared_buffers"):
        start_server(server_bindir)

    assert created and not created[0].exists()


def test_start_moves_to_another_port_when_the_chosen_one_is_taken(
    server_bindir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as squatter:
        squatter.bind(("127.0.0.1", 0))
        squatter.listen()
        taken_port = squatter.getsockname()[1]
        real_free_port = postgres_server._free_loopback_port
        ports = iter([taken_port])
        monkeypatch.setattr(
            postgres_server, "_free_loopback_port", lambda: next(ports, None) or real_free_port()
        )

        server = start_server(server_bindir)
        try:
            assert server.port != taken_port
            assert postgres_server.PORT_TAKEN_MESSAGE in server.log_text()
            psycopg2.connect(
                host="127.0.0.1", port=server.port, user="postgres", dbname="tzsg3d_test"
            ).close()
        finally:
            server.stop()


def test_url_from_the_environment_is_used_without_starting_a_server(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def must_not_run() -> Path:
        raise AssertionError("a server was looked for although the URL was given")

    monkeypatch.setenv(postgres_server.URL_ENV, "postgresql+psycopg2://ci@db.example:5432/ci")
    monkeypatch.setattr(postgres_server, "find_or_install_server_bindir", must_not_run)

    with running_postgres_url() as url:
        assert url == "postgresql+psycopg2://ci@db.example:5432/ci"


# --- finding the binaries ---------------------------------------------------------------------


def test_find_picks_the_newest_complete_debian_version(tmp_path: Path) -> None:
    lib_root = tmp_path / "lib"
    _fake_server_bindir(lib_root / "9.6" / "bin")
    _fake_server_bindir(lib_root / "15" / "bin")
    _fake_server_bindir(lib_root / "16" / "bin", tools=("pg_config",))  # client tools only

    found = find_server_bindir(pg_config=None, lib_root=lib_root, search_path=str(tmp_path))

    assert found == lib_root / "15" / "bin"


def test_find_trusts_pg_config_only_when_its_bindir_has_the_server(tmp_path: Path) -> None:
    lib_root = tmp_path / "lib"
    _fake_server_bindir(lib_root / "13" / "bin")
    client_only = tmp_path / "client"
    _write_script(client_only / "pg_config", f"echo {client_only}\n")
    server_dir = _fake_server_bindir(tmp_path / "server")
    _write_script(server_dir / "pg_config", f"echo {server_dir}\n")

    assert find_server_bindir(lib_root=lib_root, search_path=str(client_only)) == (
        lib_root / "13" / "bin"
    )
    assert find_server_bindir(lib_root=lib_root, search_path=str(server_dir)) == server_dir


def test_find_follows_an_initdb_symlink_on_path(tmp_path: Path) -> None:
    real_bindir = _fake_server_bindir(tmp_path / "opt" / "pgsql" / "bin")
    path_dir = tmp_path / "path"
    path_dir.mkdir()
    (path_dir / "initdb").symlink_to(real_bindir / "initdb")

    assert find_server_bindir(
        pg_config=None, lib_root=tmp_path / "none", search_path=str(path_dir)
    ) == (real_bindir)
    assert (
        find_server_bindir(pg_config=None, lib_root=tmp_path / "none", search_path=str(tmp_path))
        is None
    )


# --- deciding whether the server can be installed ------------------------------------------------


def _which(available: set[str]) -> Callable[[str], str | None]:
    """A stand-in for shutil.which that knows only ``available``."""
    return lambda name: f"/usr/bin/{name}" if name in available else None


def test_install_needs_apt_get() -> None:
    with pytest.raises(PostgresUnavailable, match="apt-get is absent"):
        install_command_prefix(0, which=_which({"sudo"}))


def test_root_installs_directly() -> None:
    assert install_command_prefix(0, which=_which({"apt-get"})) == []


def test_non_root_installs_through_passwordless_sudo() -> None:
    prefix = install_command_prefix(
        1000, which=_which({"apt-get", "sudo"}), sudo_works=lambda: True
    )
    assert prefix == ["sudo", "-n"]


@pytest.mark.parametrize(
    ("available", "sudo_works"),
    [({"apt-get"}, True), ({"apt-get", "sudo"}, False)],
    ids=["no-sudo", "sudo-asks-password"],
)
def test_non_root_without_passwordless_sudo_cannot_install(
    available: set[str], sudo_works: bool
) -> None:
    with pytest.raises(PostgresUnavailable, match="not running as root"):
        install_command_prefix(1000, which=_which(available), sudo_works=lambda: sudo_works)


# --- installing with apt-get ------------------------------------------------------------------


def _fake_apt_get(tmp_path: Path, lib_root: Path, *, fail_always: bool = False) -> Path:
    """An apt-get that knows no packages until `update` ran, then "installs" fake binaries."""
    log = tmp_path / "apt.log"
    lists = tmp_path / "lists-fetched"
    bindir = lib_root / "17" / "bin"
    if fail_always:
        body = f'echo "$DEBIAN_FRONTEND $*" >> {log}\necho "E: dpkg was interrupted"\nexit 100\n'
    else:
        body = (
            f'echo "$DEBIAN_FRONTEND $*" >> {log}\n'
            f'if [ "$1" = update ]; then touch {lists}; exit 0; fi\n'
            f'if [ ! -e {lists} ]; then echo "E: Unable to locate package"; exit 100; fi\n'
            f"mkdir -p {bindir}\n"
            "for tool in initdb pg_ctl postgres; do\n"
            f'  echo "#!/bin/sh" > {bindir}/$tool; chmod +x {bindir}/$tool\n'
            "done\n"
        )
    return _write_script(tmp_path / "bin" / "apt-get", body)


def test_install_fetches_package_lists_when_the_package_is_unknown(tmp_path: Path) -> None:
    lib_root = tmp_path / "lib"
    apt_get = _fake_apt_get(tmp_path, lib_root)

    bindir = install_server_package(
        [],
        apt_get=str(apt_get),
        find=lambda: find_server_bindir(pg_config=None, lib_root=lib_root, search_path=""),
        lock_path=tmp_path / "install.lock",
    )

    assert bindir == lib_root / "17" / "bin"
    assert (tmp_path / "apt.log").read_text().splitlines() == [
        "noninteractive install -y --no-install-recommends postgresql",
        "noninteractive update",
        "noninteractive install -y --no-install-recommends postgresql",
    ]


def test_install_failure_carries_apt_output(tmp_path: Path) -> None:
    lib_root = tmp_path / "lib"
    apt_get = _fake_apt_get(tmp_path, lib_root, fail_always=True)

    with pytest.raises(PostgresSetupError, match="dpkg was interrupted"):
        install_server_package(
            [],
            apt_get=str(apt_get),
            find=lambda: find_server_bindir(pg_config=None, lib_root=lib_root, search_path=""),
            lock_path=tmp_path / "install.lock",
        )


def test_install_is_skipped_when_another_worker_installed_meanwhile(tmp_path: Path) -> None:
    apt_get = _fake_apt_get(tmp_path, tmp_path / "lib", fail_always=True)
    installed = _fake_server_bindir(tmp_path / "installed")

    bindir = install_server_package(
        [], apt_get=str(apt_get), find=lambda: installed, lock_path=tmp_path / "install.lock"
    )

    assert bindir == installed
    assert not (tmp_path / "apt.log").exists()
