"""``bench reproduce --executor ray``: each planned run as one task on a Ray cluster.

A run is one Ray task with ``num_cpus=1`` and ``max_calls=1``: a fresh worker process per
run, as the local pool's ``max_tasks_per_child=1``, so no run depends on what ran before it
in the same interpreter. At most ``--jobs`` runs are in flight (longest first, as the local
pool); Ray's CPU accounting places them on the cluster's nodes. ``--address`` is required:
no Ray instance is started behind the user's back (``auto`` finds one started on this machine
with ``ray start --head``).

The nodes need not share a filesystem with the driver: a task trains and evaluates into a
temporary directory on its own node and returns the finished run directory as zip bytes.
The driver checks that the returned ``config.json`` is the planned config, unpacks into a
hidden sibling of ``<runs>/<experiment>/<algo>/<scenario>/seed_<n>/`` and renames it into
place, so a run directory either is absent, is a leftover of an unfinished run (trained
again next time), or is complete. Progress tuples ``(label, phase, done, total)`` travel
through a small actor the driver polls.

A task that raises or whose worker dies is reported as failed and not retried
(``max_retries=0``), as a crashed process of the local pool; re-running ``bench reproduce``
trains it again. A driver that is killed takes its tasks with it (Ray ends a dead job's
workers); their scratch directories (``tzsg3d-run-*`` in the node's temporary folder) may be
left behind. Every node needs this project installed in the same Python environment as
the driver (same Python, ``ray`` and ``torch`` versions), as for any Ray job.

Ray's token authentication (``RAY_AUTH_MODE=token``, the default of Ray 2.61) needs the
driver to hold the cluster's token: in ``RAY_AUTH_TOKEN``, in the file ``RAY_AUTH_TOKEN_PATH``
names, or in ``~/.ray/auth_token`` (``ray get-auth-token`` on the head node prints it). A
missing or wrong token is an :class:`ExecutorError` saying how to give it, at once rather
than after Ray's retries. The driver passes the tasks no token: their workers are the
cluster's processes and use the token their node was started with. A cluster started with
``RAY_AUTH_MODE=disabled``, or with a Ray that has no token authentication, takes a driver
with the same setting and no token.
"""

from __future__ import annotations

import io
import os
import shutil
import socket
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from benchmark.experiments.configs import RunConfig
from benchmark.experiments.planning import PlannedRun
from benchmark.experiments.portable_kernels import kernel_settings
from benchmark.experiments.runs import RunPaths, read_json
from benchmark.experiments.task import execute_run
from benchmark.experiments.training import differing_keys

INSTALL_HINT = "pip install 'tzsg3d[ray]'"
_POLL_S = 0.2
_CONNECT_TIMEOUT_S = 10.0
_UNPACKING = ".unpack-"
_REPLACED = ".replaced-"

OnMessage = Callable[[str, str, int, int], None]
OnFinished = Callable[[PlannedRun, "dict[str, Any] | None", "BaseException | None"], None]


class ExecutorError(Exception):
    """The Ray executor cannot start: missing package, bad or unreachable ``--address``, or
    a cluster this driver cannot authenticate to (no or a wrong token)."""


def check_ray_arguments(executor: str, address: str | None) -> None:
    """Refuse flag combinations that cannot work, before any run is planned.

    ``--address`` is required with ``--executor ray`` (no local instance is started
    behind the user's back: ``auto`` connects to one started with ``ray start --head``).
    """
    if executor != "ray":
        if address is not None:
            raise ExecutorError("--address is used only with --executor ray "
                                f"(got --executor {executor})")
        return
    if not address:
        raise ExecutorError("--executor ray needs --address: the Ray cluster's HOST:PORT "
                            "(e.g. 127.0.0.1:6379), ray://HOST:PORT, or auto for a cluster "
                            "started on this machine with `ray start --head`")
    _import_ray()


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as error:
        raise ExecutorError(f"--executor ray needs the optional package ray, which is not "
                            f"installed ({error}); install it with {INSTALL_HINT}") from error
    return ray


# -- on the worker ---------------------------------------------------------------------------
class ProgressInbox:
    """Actor state: the progress tuples sent by the tasks, until the driver takes them."""

    def __init__(self) -> None:
        self.items: list[tuple[str, str, int, int]] = []

    def put(self, item: tuple[str, str, int, int]) -> None:
        self.items.append(item)

    def take(self) -> list[tuple[str, str, int, int]]:
        items, self.items = self.items, []
        return items


class _InboxSink:
    """The queue-like ``messages`` of :func:`execute_run`, sending to the inbox actor.

    Sends do not wait; :meth:`flush` waits for the last one (an actor runs one caller's
    calls in order), so every message of a run has arrived before its result does.
    """

    def __init__(self, inbox: Any) -> None:
        self.inbox = inbox
        self.last: Any = None

    def put(self, item: tuple[str, str, int, int]) -> None:
        self.last = self.inbox.put.remote(item)

    def flush(self) -> None:
        if self.last is not None:
            import ray

            ray.get(self.last)


def train_in_temporary_directory(config: RunConfig, inbox: Any,
                                 ) -> tuple[dict[str, Any], bytes]:
    """Train and evaluate one run on this node; its summary and its directory as zip bytes."""
    sink = _InboxSink(inbox)
    with tempfile.TemporaryDirectory(prefix="tzsg3d-run-") as scratch:
        root = Path(scratch) / f"seed_{config.seed}"
        result = execute_run(config, str(root), sink)
        sink.flush()
        return result, pack_run_directory(root)


def pack_run_directory(root: Path) -> bytes:
    """Every file under ``root`` as a zip archive (paths relative to ``root``)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED,
                         compresslevel=1) as archive:
        for path in sorted(p for p in root.rglob("*") if p.is_file()):
            archive.write(path, path.relative_to(root).as_posix())
    return buffer.getvalue()


# -- on the driver ---------------------------------------------------------------------------
def unpack_run_directory(archive: bytes, run: PlannedRun) -> None:
    """Install the finished run ``archive`` at ``run.paths.root``, all at once.

    Refused (nothing installed) when the archive lacks ``train_done.json`` or
    ``eval_done.json`` or its ``config.json`` is not the planned config. An unfinished
    directory already there is replaced.
    """
    target = run.paths.root
    target.parent.mkdir(parents=True, exist_ok=True)
    _remove_leftovers(target)
    staging = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}{_UNPACKING}"))
    try:
        with zipfile.ZipFile(io.BytesIO(archive)) as files:
            for name in files.namelist():
                if name.startswith("/") or ".." in Path(name).parts:
                    raise ValueError(f"{target}: returned archive holds an unsafe path {name!r}")
            files.extractall(staging)
        _check_returned_run(RunPaths(staging), run, target)
        if target.exists():
            aside = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}{_REPLACED}"))
            os.replace(target, aside / target.name)
            os.replace(staging, target)
            shutil.rmtree(aside)
        else:
            os.replace(staging, target)
    finally:
        if staging.exists():
            shutil.rmtree(staging)


def _check_returned_run(returned: RunPaths, run: PlannedRun, target: Path) -> None:
    for path in (returned.config, returned.train_done, returned.eval_done):
        if not path.is_file():
            raise ValueError(f"{target}: the returned run has no {path.name}")
    stored = read_json(returned.config)
    changed = differing_keys(stored, run.config)
    if changed:
        raise ValueError(f"{target / 'config.json'}: the returned run was trained with "
                         f"another config than planned (differs in: {', '.join(changed)})")


def _remove_leftovers(target: Path) -> None:
    """Staging and set-aside directories of this run left by a driver killed mid-unpack."""
    for prefix in (_UNPACKING, _REPLACED):
        for path in target.parent.glob(f".{target.name}{prefix}*"):
            shutil.rmtree(path, ignore_errors=True)


def execute_on_ray(todo: list[PlannedRun], jobs: int, address: str,
                   on_message: OnMessage, on_finished: OnFinished) -> None:
    """Run ``todo`` on the Ray cluster at ``address``, at most ``jobs`` at a time."""
    ray = _import_ray()
    _check_reachable(address)
    try:
        ray.init(address=address, log_to_driver=False, configure_logging=False)
    except Exception as error:  # ray raises ConnectionError, ValueError, RuntimeError...
        if _is_authentication_error(ray, error):
            raise ExecutorError(_authentication_message(address, error)) from error
        raise ExecutorError(f"--address {address}: cannot connect to a Ray cluster "
                            f"({type(error).__name__}: {error})") from error
    try:
        inbox = ray.remote(num_cpus=0)(ProgressInbox).remote()
        # The workers are the cluster's processes, not the driver's children: they get the
        # driver's kernel settings explicitly, so a run gives the same bits as locally.
        kernels = {key: value for key, value in kernel_settings().items() if value is not None}
        task = ray.remote(num_cpus=1, max_calls=1, max_retries=0,
                          runtime_env={"env_vars": kernels})(train_in_temporary_directory)
        waiting = list(todo)
        in_flight: dict[Any, PlannedRun] = {}
        while waiting or in_flight:
            while waiting and len(in_flight) < jobs:
                run = waiting.pop(0)
                in_flight[task.remote(run.config, inbox)] = run
            ready, _ = ray.wait(list(in_flight), num_returns=1, timeout=_POLL_S)
            for item in ray.get(inbox.take.remote()):
                on_message(*item)
            for reference in ready:
                run = in_flight.pop(reference)
                try:
                    result, archive = ray.get(reference)
                    unpack_run_directory(archive, run)
                except Exception as error:  # a failed run must not stop the others
                    on_finished(run, None, _cause(error))
                else:
                    on_finished(run, {**result, "root": str(run.paths.root)}, None)
    finally:
        ray.shutdown()


def _check_reachable(address: str) -> None:
    """Fail fast on a HOST:PORT where nothing listens (``ray.init`` would retry for minutes)."""
    if address == "auto" or "://" in address:
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise ExecutorError(f"--address {address}: expected HOST:PORT, ray://HOST:PORT or auto")
    try:
        socket.create_connection((host, int(port)), timeout=_CONNECT_TIMEOUT_S).close()
    except OSError as error:
        raise ExecutorError(f"--address {address}: no Ray cluster answers there ({error}); "
                            f"start one with `ray start --head --port {port}` or give the "
                            f"address of a running one") from error


def _is_authentication_error(ray: Any, error: Exception) -> bool:
    """Whether ``ray.init`` failed on token authentication (a Ray without it has no such error)."""
    authentication_error = getattr(ray.exceptions, "AuthenticationError", None)
    return authentication_error is not None and isinstance(error, authentication_error)


def _authentication_message(address: str, error: Exception) -> str:
    """One line: Ray's reason (its first sentence, without its long advice) and the fix."""
    reason = " ".join(str(getattr(error, "message", None) or error).split())
    reason = reason.split(". ")[0].rstrip(".")
    return (f"--address {address}: cannot authenticate to the Ray cluster ({reason}); give "
            f"this driver the cluster's token with RAY_AUTH_MODE=token and RAY_AUTH_TOKEN="
            f"<token> or RAY_AUTH_TOKEN_PATH=<file> (default ~/.ray/auth_token; `ray "
            f"get-auth-token` on the head node prints it), or set RAY_AUTH_MODE=disabled "
            f"if the cluster was started with RAY_AUTH_MODE=disabled")


def _cause(error: Exception) -> BaseException:
    """The exception raised inside the task rather than Ray's wrapper around it."""
    cause = getattr(error, "cause", None)
    return cause if isinstance(cause, BaseException) else error
