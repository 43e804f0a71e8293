"""Where a command's independent tasks run: a local process pool (`local`, the default) or a Ray cluster.

Both backends run a top-level function `fn(item, shared)` over a list of items and yield
`(index, result)` as tasks finish (in item order with `ordered=True`), so the caller, the driver, alone
writes results: resume, fsync and the progress bar behave the same on either backend.

`shared` names the files every task reads ({name: (folder, [relative file names])}: model weights, the
text encoder). Locally each task gets the folders themselves. On Ray their bytes go into the object
store once; each node unpacks them once, into a folder named by their sha256, and tasks get those
folders. A Ray task that fails is retried once; if it fails again, its result is a `TaskFailed` and the
run goes on. Ctrl-C (or any error in the driver) cancels every task not yet finished.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import signal
import socket
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

from mapnav.errors import MapnavError

BACKENDS = ("local", "ray")
RAY_INSTALL_HINT = "pip install 'mapnav[ray]' (in a checkout: pip install -e '.[ray]')"
RAY_RETRIES = 1  # a failed Ray task runs once more before it is reported
RAY_CONNECT_TIMEOUT_S = 5.0
RAY_CANCEL_GRACE_S = 3.0  # how long an interrupted task has to stop before its worker is killed
RAY_OBJECT_STORE_BYTES = 1 << 30  # a Ray started in-process: room for a run's shared files and results

SharedFiles = dict[str, tuple[Path, list[str]]]  # name -> (folder, file names relative to it)


@dataclass(frozen=True)
class TaskFailed:
    """A task that failed on every try: its last error, one line."""

    error: str


class WorkerDied(MapnavError):
    """A local worker process ended without finishing its task: one line on stderr, exit 1 (not bad input)."""

    exit_code = 1


class TasksFailed(MapnavError):
    """Some tasks failed after their retry; the others finished and were written: exit 1."""

    exit_code = 1


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver handles Ctrl-C and stops the workers


class LocalBackend:
    """`workers` spawned processes (concurrent.futures: a worker that dies is reported, where
    multiprocessing.Pool would wait forever), or the calling process itself when workers is 1."""

    name = "local"

    def __init__(self, workers: int, died_message: str = "a worker process died (killed or out of memory)") -> None:
        if workers < 1:
            raise MapnavError(f"--workers must be at least 1, got {workers}")
        self.workers = workers
        self.died_message = died_message

    def __enter__(self) -> "LocalBackend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        pass

    def describe(self) -> str:
        return f"{self.workers} worker(s)"

    def map(self, fn: Callable[[Any, dict[str, Path]], Any], items: Sequence, *, shared: SharedFiles | None = None,
            ordered: bool = False, worker_init: tuple[Callable, tuple] | None = None) -> Iterator[tuple[int, Any]]:
        """Yield (index, fn(item, folders)) per item; a task's exception ends the run (it is raised here)."""
        folders = {name: Path(root) for name, (root, _) in (shared or {}).items()}
        if not items:
            return
        if self.workers <= 1:
            for i, item in enumerate(items):
                yield i, fn(item, folders)
            return
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        init_fn, init_args = worker_init if worker_init is not None else (None, ())
        ex = ProcessPoolExecutor(max_workers=min(self.workers, len(items)), mp_context=mp.get_context("spawn"),
                                 initializer=_init_local_worker, initargs=(init_fn, init_args))
        try:
            futures = [ex.submit(fn, item, folders) for item in items]
            index = {f: i for i, f in enumerate(futures)}
            for fut in (futures if ordered else as_completed(futures)):
                yield index[fut], fut.result()
        except BrokenProcessPool:
            _stop_executor(ex)
            raise WorkerDied(self.died_message) from None
        except BaseException:  # Ctrl-C, SIGTERM, an error in a task or in the caller (GeneratorExit)
            _stop_executor(ex)
            raise
        ex.shutdown(wait=True)


def _init_local_worker(init_fn, init_args) -> None:
    _ignore_sigint()
    if init_fn is not None:
        init_fn(*init_args)


def _stop_executor(ex) -> None:
    """Cancel what has not started and end the workers now (Ctrl-C must not wait for running tasks)."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=5)


def import_ray():
    """The ray module, or one MapnavError line saying how to install it."""
    try:
        import ray
    except ModuleNotFoundError:
        raise MapnavError(f"--backend ray needs Ray, which is not installed: {RAY_INSTALL_HINT}") from None
    return ray


def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of a `HOST:PORT` or `ray://HOST:PORT` address; None for `auto` and the like."""
    rest = address.split("://", 1)[1] if "://" in address else address
    host, sep, port = rest.rpartition(":")
    if not sep or not port.isdigit():
        return None
    return host.strip("[]") or "127.0.0.1", int(port)


def _check_reachable(address: str) -> None:
    # ray.init retries an unreachable address for minutes, logging to stderr: ask the socket first.
    hp = _host_port(address)
    if hp is None:
        return
    try:
        socket.create_connection(hp, timeout=RAY_CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise MapnavError(f"cannot reach a Ray cluster at {address}: {exc.strerror or exc} (start one with "
                          "`ray start --head`, or leave out --address for a local Ray)") from None


class RayBackend:
    """Tasks on a Ray cluster at `address` (HOST:PORT, ray://HOST:PORT or auto), or on a Ray started in
    this process with `num_cpus` CPUs when address is None. One task per item, one CPU each."""

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None) -> None:
        ray = import_ray()
        self.address = address
        self._owned = False  # whether close() ends this process's Ray connection (not a caller's)
        if ray.is_initialized():
            if address:
                raise MapnavError("Ray is already initialised in this process; cannot connect to --address too")
            return
        if address:
            _check_reachable(address)
        kwargs: dict[str, Any] = dict(address=address, log_to_driver=False, logging_level=logging.WARNING)
        if not address:
            # worker_niceness 0: Ray's default runs task workers 15 nice levels below the driver, which on a
            # busy machine made every episode 1.3x slower than in a local worker process.
            kwargs.update(address="local", num_cpus=num_cpus, object_store_memory=RAY_OBJECT_STORE_BYTES,
                          include_dashboard=False, _system_config={"worker_niceness": 0})
        try:
            try:
                ray.init(**kwargs)
            except Exception:
                if address:
                    raise
                # Ray gives its raylet 30 s to register: on an overloaded machine a second start succeeds.
                ray.shutdown()
                ray.init(**kwargs)
        except Exception as exc:  # Ray raises plain Exception too (a node that timed out starting)
            where = f"at {address}" if address else "in this process"
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise MapnavError(f"cannot start or reach Ray {where}: {first}") from None
        self._owned = True

    def __enter__(self) -> "RayBackend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._owned:
            import ray

            ray.shutdown()
            self._owned = False

    def cpus(self) -> int:
        import ray

        return max(1, int(ray.cluster_resources().get("CPU", 1)))

    def describe(self) -> str:
        return f"Ray at {self.address}, {self.cpus()} CPU(s)" if self.address else f"Ray, {self.cpus()} CPU(s)"

    def map(self, fn: Callable[[Any, dict[str, Path]], Any], items: Sequence, *, shared: SharedFiles | None = None,
            ordered: bool = False, worker_init: tuple[Callable, tuple] | None = None) -> Iterator[tuple[int, Any]]:
        """Yield (index, result or TaskFailed) per item as tasks finish; at most 2 tasks per cluster CPU
        are queued at a time, so a large run holds few results and Ctrl-C has few tasks to cancel."""
        import ray

        if not items:
            return
        task = ray.remote(_ray_task).options(num_cpus=1, max_retries=RAY_RETRIES, retry_exceptions=True)
        files = _put_shared(shared) if shared else None
        window = max(4, 2 * self.cpus())
        pending: dict[Any, int] = {}
        ready: dict[int, Any] = {}  # finished out of order, waiting for their turn (ordered=True)
        submitted = emitted = 0
        try:
            while emitted < len(items):
                while submitted < len(items) and len(pending) < window:
                    pending[task.remote(fn, items[submitted], files, worker_init)] = submitted
                    submitted += 1
                done, _ = ray.wait(list(pending), num_returns=1, timeout=0.5)
                for ref in done:
                    i = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayError as exc:
                        result = TaskFailed(_one_line(exc))
                    if not ordered:
                        emitted += 1
                        yield i, result
                        continue
                    ready[i] = result
                    while emitted in ready:
                        yield emitted, ready.pop(emitted)
                        emitted += 1
        except BaseException:  # Ctrl-C, SIGTERM, an error in the caller (GeneratorExit): stop the rest
            _cancel(list(pending))
            raise


def _cancel(refs: list) -> None:
    """Drop the queued tasks and interrupt the running ones; kill the workers of those still running after
    RAY_CANCEL_GRACE_S. Force-cancelling a task whose reply is already on its way can abort the driver
    inside Ray ("Tried to complete task that was not pending"), so every task is first asked to stop."""
    import ray

    def cancel_each(batch: list, force: bool) -> None:
        for ref in reversed(batch):  # the queued ones first, so none starts on a freed CPU
            try:
                ray.cancel(ref, force=force)
            except Exception:  # a Ray already going down (Ctrl-C reaches its processes too)
                pass

    if not refs:
        return
    cancel_each(refs, force=False)
    try:
        _, left = ray.wait(refs, num_returns=len(refs), timeout=RAY_CANCEL_GRACE_S)
    except Exception:
        return
    cancel_each(left, force=True)


def _one_line(exc: BaseException) -> str:
    """The original error of a Ray task failure, one line."""
    cause = getattr(exc, "cause", None)
    err = cause if isinstance(cause, BaseException) else exc
    text = " ".join(str(err).split()) or type(err).__name__
    return f"{type(err).__name__}: {text}"[:500]


def _put_shared(shared: SharedFiles) -> tuple[str, list, list[str]]:
    """(sha256 of the files, [object ref of their bytes], names): read and put into the store once."""
    import ray

    digest = hashlib.sha256()
    bundle: dict[str, dict[str, bytes]] = {}
    for name, (root, rels) in sorted(shared.items()):
        bundle[name] = {}
        for rel in sorted(rels):
            path = Path(root) / rel
            try:
                data = path.read_bytes()
            except OSError as exc:
                raise MapnavError(f"cannot read {path} to share with the Ray workers: {exc.strerror or exc}") from None
            bundle[name][rel] = data
            digest.update(f"{name}\0{rel}\0{len(data)}\0".encode())
            digest.update(data)
    # The ref travels inside a list so Ray does not fetch the bytes for every task; a worker fetches
    # them only when its node has no unpacked copy yet.
    return digest.hexdigest(), [ray.put(bundle)], sorted(shared)


_WORKER_INIT_DONE: set = set()  # per Ray worker process: the worker_init calls already made


def _ray_task(fn, item, files, worker_init):
    """Runs on a Ray worker: unpack the shared files (once per node), init (once per process), run."""
    if worker_init is not None:
        key = (getattr(worker_init[0], "__module__", ""), getattr(worker_init[0], "__qualname__", ""),
               repr(worker_init[1]))
        if key not in _WORKER_INIT_DONE:
            worker_init[0](*worker_init[1])
            _WORKER_INIT_DONE.add(key)
    folders = _unpack_shared(*files) if files is not None else {}
    return fn(item, folders)


def shared_cache_root() -> Path:
    """Where Ray workers unpack shared files, one folder per content sha256."""
    return Path(tempfile.gettempdir()) / "mapnav-ray"


def _unpack_shared(digest: str, ref_box: list, names: list[str]) -> dict[str, Path]:
    root = shared_cache_root() / digest[:32]
    if not root.is_dir():  # only complete copies are ever renamed into place
        import ray

        bundle = ray.get(ref_box[0])
        root.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".unpacking-", dir=root.parent))
        for name, files in bundle.items():
            for rel, data in files.items():
                path = tmp / name / rel
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(data)
        try:
            os.rename(tmp, root)
        except OSError:  # another worker on this node was first
            shutil.rmtree(tmp, ignore_errors=True)
    return {name: root / name for name in names}


def make_backend(name: str, workers: int, address: str | None = None,
                 died_message: str = "a worker process died (killed or out of memory)"):
    """The backend a command's --backend/--address/--workers ask for (address None: RAY_ADDRESS, else
    a Ray started in this process with `workers` CPUs)."""
    if name not in BACKENDS:
        raise MapnavError(f"unknown backend {name!r}; valid backends: {', '.join(BACKENDS)}")
    if workers < 1:
        raise MapnavError(f"--workers must be at least 1, got {workers}")
    if name == "local":
        if address:
            raise MapnavError("--address is for --backend ray")
        return LocalBackend(workers, died_message)
    return RayBackend(address or os.environ.get("RAY_ADDRESS") or None, num_cpus=workers)
