"""A throw-away PostgreSQL server for tests that need a real optuna RDB storage.

Order of preference: a server named by ``TZSG3D_TEST_POSTGRES_URL``; the local server
binaries; Debian's ``postgresql`` package installed on the spot (CI machines start bare).
``PostgresUnavailable`` means the tests cannot run here (skip); ``PostgresSetupError``
means a step that should have worked did not (fail, with the output that says why).
"""

from __future__ import annotations

import os
import pwd
import re
import shlex
import shutil
import socket
import subprocess
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from envs.files import exclusive_lock

URL_ENV = "TZSG3D_TEST_POSTGRES_URL"
DEBIAN_LIB_ROOT = Path("/usr/lib/postgresql")
SERVER_OS_USER = "postgres"  # created by Debian's package; the server refuses to run as root
SUPERUSER = "postgres"
DATABASE = "tzsg3d_test"
INSTALL_LOCK = Path(tempfile.gettempdir()) / "tzsg3d-postgres-install.lock"
START_TIMEOUT_S = 60
START_ATTEMPTS = 3  # a free port can be taken by another process before the server binds it
PORT_TAKEN_MESSAGE = "Address already in use"

# Settings for a disposable cluster: no durability, loopback only, socket in its own dir.
SERVER_SETTINGS = {
    "listen_addresses": "'127.0.0.1'",
    "fsync": "off",
    "synchronous_commit": "off",
    "full_page_writes": "off",
    "shared_buffers": "'16MB'",
}


class PostgresUnavailable(Exception):
    """No server can be had on this machine: no binaries and no way to install them."""


class PostgresSetupError(RuntimeError):
    """Installing or starting the server failed where it should have worked."""


def _run(command: Sequence[str], cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run a command capturing stdout and stderr together, never raising on a non-zero exit."""
    return subprocess.run(
        list(command),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        check=False,
        cwd=cwd,
    )


def _is_server_bindir(directory: Path) -> bool:
    """A directory counts only if it holds the server tools (libpq-dev ships pg_config alone)."""
    return all(os.access(directory / tool, os.X_OK) for tool in ("initdb", "pg_ctl", "postgres"))


def _version_key(directory: Path) -> tuple[int, ...]:
    """``/usr/lib/postgresql/9.6`` < ``.../15``: compare versions as numbers, not strings."""
    return tuple(int(part) for part in re.findall(r"\d+", directory.name)) or (-1,)


def find_server_bindir(
    pg_config: str | None = "pg_config",
    lib_root: Path = DEBIAN_LIB_ROOT,
    search_path: str | None = None,
) -> Path | None:
    """The directory holding initdb/pg_ctl/postgres, or None when this machine has none.

    Looks at ``pg_config --bindir``, then the newest ``<lib_root>/*/bin``, then ``initdb`` on
    ``search_path`` (default PATH), following a symlink there to the real directory.
    """
    pg_config_path = shutil.which(pg_config, path=search_path) if pg_config else None
    if pg_config_path:
        result = _run([pg_config_path, "--bindir"])
        if result.returncode == 0 and _is_server_bindir(Path(result.stdout.strip())):
            return Path(result.stdout.strip())
    if lib_root.is_dir():
        versions = sorted(lib_root.iterdir(), key=_version_key, reverse=True)
        for version_dir in versions:
            if _is_server_bindir(version_dir / "bin"):
                return version_dir / "bin"
    initdb = shutil.which("initdb", path=search_path)
    if initdb:
        for directory in (Path(initdb).parent, Path(initdb).resolve().parent):
            if _is_server_bindir(directory):
                return directory
    return None


def install_command_prefix(
    euid: int,
    which: Callable[[str], str | None] = shutil.which,
    sudo_works: Callable[[], bool] | None = None,
) -> list[str]:
    """The prefix giving apt-get root rights: ``[]`` as root, else ``["sudo", "-n"]`` if it works.

    Raises PostgresUnavailable, saying why, when apt-get is absent or no root rights can be
    had without a password.
    """
    if which("apt-get") is None:
        raise PostgresUnavailable(
            "no PostgreSQL server binaries (looked at `pg_config --bindir`, "
            f"{DEBIAN_LIB_ROOT}/*/bin and initdb on PATH) and apt-get is absent, so the "
            f"server cannot be installed; set {URL_ENV} to a running server's URL"
        )
    if euid == 0:
        return []
    if which("sudo") is not None:
        works = sudo_works() if sudo_works else _run(["sudo", "-n", "true"]).returncode == 0
        if works:
            return ["sudo", "-n"]
    raise PostgresUnavailable(
        "no PostgreSQL server binaries (looked at `pg_config --bindir`, "
        f"{DEBIAN_LIB_ROOT}/*/bin and initdb on PATH), and installing the `postgresql` "
        "package needs root: not running as root and `sudo -n` is unavailable or asks for a "
        f"password; install it by hand or set {URL_ENV} to a running server's URL"
    )


def install_server_package(
    prefix: Sequence[str],
    apt_get: str = "apt-get",
    find: Callable[[], Path | None] = find_server_bindir,
    lock_path: Path = INSTALL_LOCK,
) -> Path:
    """Install Debian's ``postgresql`` and return its bindir; apt lists are fetched on failure.

    Raises PostgresSetupError with apt's output when the install fails or leaves no binaries.
    """
    # Serialise installs across test workers: apt holds its own lock and fails, not waits.
    with exclusive_lock(lock_path):
        already = find()  # another worker may have installed it while this one waited
        if already is not None:
            return already
        apt = [*prefix, "env", "DEBIAN_FRONTEND=noninteractive", apt_get]
        install = [*apt, "install", "-y", "--no-install-recommends", "postgresql"]
        transcript: list[str] = []
        result = _run(install)
        transcript.append(f"$ {shlex.join(install)}\n{result.stdout}")
        if result.returncode != 0:  # typically "Unable to locate package": no lists yet
            update = _run([*apt, "update"])
            transcript.append(f"$ {shlex.join([*apt, 'update'])}\n{update.stdout}")
            result = _run(install)
            transcript.append(f"$ {shlex.join(install)}\n{result.stdout}")
        if result.returncode != 0:
            raise PostgresSetupError(
                "installing PostgreSQL with apt-get failed:\n" + "\n".join(transcript)
            )
        bindir = find()
        if bindir is None:
            raise PostgresSetupError(
                "apt-get installed `postgresql` but no server binaries were found afterwards:\n"
                + "\n".join(transcript)
            )
        return bindir


def find_or_install_server_bindir() -> Path:
    """The server binaries, installing them first when this machine has none."""
    bindir = find_server_bindir()
    if bindir is not None:
        return bindir
    return install_server_package(install_command_prefix(os.geteuid()))


def _free_loopback_port() -> int:
    """A port that is free now on 127.0.0.1 (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _server_user_command(command: Sequence[str]) -> list[str]:
    """``command`` as the OS user that may run the server: ourselves, or `postgres` as root."""
    if os.geteuid() != 0:
        return list(command)
    if shutil.which("runuser"):
        return ["runuser", "-u", SERVER_OS_USER, "--", *command]
    return ["su", "-s", "/bin/sh", SERVER_OS_USER, "-c", shlex.join(command)]


def _hand_to_server_user(base_dir: Path) -> None:
    """As root, give the cluster's directory to the `postgres` user, which must exist."""
    if os.geteuid() != 0:
        return
    try:
        server_user = pwd.getpwnam(SERVER_OS_USER)
    except KeyError:
        raise PostgresSetupError(
            f"running as root, PostgreSQL refuses to start as root and there is no "
            f"`{SERVER_OS_USER}` system user to run it as (Debian's `postgresql` package "
            "creates it)"
        ) from None
    os.chown(base_dir, server_user.pw_uid, server_user.pw_gid)


@dataclass
class PostgresServer:
    """A cluster started by ``start_server``; ``stop`` shuts it down and deletes its files."""

    bindir: Path
    base_dir: Path
    port: int

    @property
    def data_dir(self) -> Path:
        return self.base_dir / "data"

    @property
    def log_file(self) -> Path:
        return self.base_dir / "server.log"

    @property
    def url(self) -> str:
        return f"postgresql+psycopg2://{SUPERUSER}@127.0.0.1:{self.port}/{DATABASE}"

    def log_text(self) -> str:
        return self.log_file.read_text(errors="replace") if self.log_file.exists() else ""

    def stop(self) -> None:
        """Fast shutdown (running transactions are rolled back), then remove the cluster."""
        if (self.data_dir / "postmaster.pid").exists():
            _run(
                _server_user_command(
                    [str(self.bindir / "pg_ctl"), "stop", "-D", str(self.data_dir)]
                    + ["-m", "fast", "-w", "-t", str(START_TIMEOUT_S)]
                ),
                cwd=self.base_dir,
            )
        shutil.rmtree(self.base_dir, ignore_errors=True)


def _write_settings(data_dir: Path, port: int, socket_dir: Path) -> None:
    """Append the test settings to postgresql.conf (later lines win), no shell quoting needed."""
    settings = {**SERVER_SETTINGS, "port": str(port), "unix_socket_directories": f"'{socket_dir}'"}
    lines = "".join(f"{name} = {value}\n" for name, value in settings.items())
    with open(data_dir / "postgresql.conf", "a") as conf:
        conf.write("\n# disposable test cluster\n" + lines)


def _create_database(port: int) -> None:
    """Create the test database over TCP, which also proves the server accepts connections."""
    import psycopg2

    connection = psycopg2.connect(
        host="127.0.0.1", port=port, user=SUPERUSER, dbname="postgres", connect_timeout=10
    )
    try:
        connection.autocommit = True  # CREATE DATABASE cannot run inside a transaction
        with connection.cursor() as cursor:
            cursor.execute(f"CREATE DATABASE {DATABASE}")
    finally:
        connection.close()


def _start_on_free_port(server: PostgresServer) -> None:
    """pg_ctl start, picking another port when someone took the chosen one first."""
    for attempt in range(1, START_ATTEMPTS + 1):
        server.port = _free_loopback_port()
        _write_settings(server.data_dir, server.port, server.base_dir)
        log_before = len(server.log_text())
        start = [str(server.bindir / "pg_ctl"), "start", "-D", str(server.data_dir)]
        start += ["-l", str(server.log_file), "-w", "-t", str(START_TIMEOUT_S)]
        result = _run(_server_user_command(start), cwd=server.base_dir)
        if result.returncode == 0:
            return
        port_taken = PORT_TAKEN_MESSAGE in server.log_text()[log_before:]
        if not port_taken or attempt == START_ATTEMPTS:
            raise PostgresSetupError(
                f"pg_ctl start on port {server.port} failed:\n{result.stdout}\n"
                f"server log ({server.log_file}):\n{server.log_text()}"
            )


def start_server(bindir: Path) -> PostgresServer:
    """initdb a fresh trust-auth cluster in the temp dir and start it on a free loopback port.

    Raises PostgresSetupError with initdb's output or the server log when either fails.
    """
    base_dir = Path(tempfile.mkdtemp(prefix="tzsg3d-pg-"))
    server = PostgresServer(bindir=bindir, base_dir=base_dir, port=0)
    try:
        _hand_to_server_user(base_dir)
        initdb = [str(bindir / "initdb"), "-D", str(server.data_dir), "-U", SUPERUSER]
        initdb += ["--auth=trust", "--encoding=UTF8", "--locale=C", "--no-sync"]
        result = _run(_server_user_command(initdb), cwd=base_dir)
        if result.returncode != 0:
            raise PostgresSetupError(f"initdb failed ({shlex.join(initdb)}):\n{result.stdout}")
        _start_on_free_port(server)
        try:
            _create_database(server.port)
        except Exception as error:
            raise PostgresSetupError(
                f"the server started on port {server.port} but creating database {DATABASE} "
                f"failed: {error}\nserver log:\n{server.log_text()}"
            ) from error
        return server
    except BaseException:
        server.stop()
        raise


@contextmanager
def running_postgres_url() -> Iterator[str]:
    """A usable PostgreSQL URL for as long as the context lasts.

    Raises PostgresUnavailable (skip) or PostgresSetupError (fail); see the module docstring.
    """
    external = os.environ.get(URL_ENV)
    if external:
        yield external
        return
    server = start_server(find_or_install_server_bindir())
    try:
        yield server.url
    finally:
        server.stop()
