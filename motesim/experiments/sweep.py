"""Run many :class:`~motesim.experiments.spec.RunSpec` s into a :class:`~motesim.experiments.store.ResultStore`:
in-process, on a local process pool, or on a Dask distributed cluster.

    specs = expand("rect-grid", {"radio.k": ["1", "1.15", "1.3"]}, seeds=range(1, 21))
    rows = run_sweep(specs, ResultStore("out/results.sqlite"), jobs=2)

Each run's row is stored as soon as it finishes. Runs already in the store are skipped, so a rerun of a killed or
finished sweep only does what is missing. A run that raises is recorded with status ``error`` and its message; a run
that kills its worker process (``os._exit``, a segfault, the OOM killer) breaks a local pool: the pool is rebuilt, the
runs that were in flight are retried one at a time so the guilty one is found, and a run that kills its worker
``max_crashes`` times on its own is recorded with status ``crashed``. On Dask the scheduler first retries a task
whose worker died (``distributed.scheduler.allowed-failures``); when it gives up (``KilledWorker``) the same
one-at-a-time search follows.
"""

from __future__ import annotations

import importlib
import functools
import multiprocessing
import os
import pickle
import re
import signal
import sys
import threading
import time
import traceback
from collections import deque
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from motesim.experiments.spec import RunSpec, SweepError
from motesim.experiments.store import ResultStore, clean_row

Runner = Callable[[RunSpec], Mapping[str, Any]]


@dataclass(frozen=True)
class RunOutcome:
    """What a worker sends back for one run: the row, or the error message and traceback; the run's wall and CPU
    time."""

    row: dict[str, Any] | None
    error: str | None
    traceback: str | None
    wall: float
    cpu: float | None = None


class RunTimeout(Exception):
    """A run went on past its time limit (raised inside the run, so the worker survives)."""


def _alarm(signum: int, frame: Any) -> None:
    raise RunTimeout("the run went on past its time limit")


def execute(runner: Runner, spec: RunSpec, timeout: float | None = None) -> RunOutcome:
    """Run ``runner(spec)`` and catch its failure; this is what runs in the worker. With ``timeout`` (seconds of
    wall time; POSIX, in a process's main thread) a run still going then is stopped with :class:`RunTimeout`."""
    timed = (timeout is not None and hasattr(signal, "setitimer")
             and threading.current_thread() is threading.main_thread())
    start, cpu = time.perf_counter(), time.process_time()
    previous = signal.signal(signal.SIGALRM, _alarm) if timed else None
    try:
        if timed and timeout is not None:
            signal.setitimer(signal.ITIMER_REAL, timeout)
        try:
            row = runner(spec)
        finally:
            if timed:
                signal.setitimer(signal.ITIMER_REAL, 0)
        if not isinstance(row, Mapping):
            raise TypeError(f"the runner returned {type(row).__name__}, not a mapping of metric names to values")
        cleaned = clean_row(row)
    except (Exception, SystemExit) as exc:
        if isinstance(exc, RunTimeout):
            message = f"RunTimeout: stopped after {timeout:g} s of wall time"
        else:
            message = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        return RunOutcome(None, message, traceback.format_exc(), time.perf_counter() - start,
                       time.process_time() - cpu)
    finally:
        if timed:
            signal.signal(signal.SIGALRM, previous)
    return RunOutcome(cleaned, None, None, time.perf_counter() - start, time.process_time() - cpu)


Task = Callable[[RunSpec], RunOutcome]
"""``execute`` bound to a runner and a time limit: what the backends send to their workers."""


def default_runner() -> Runner:
    from motesim.experiments.runner import run_spec

    return run_spec


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


# --- executors -------------------------------------------------------------------------------------------------


class _Backend:
    """Where runs go: ``slots`` runs at a time through an :class:`Executor`."""

    name = "in-process"
    slots = 1
    executor: Executor | None = None

    def submit(self, task: Task, spec: RunSpec) -> Future[RunOutcome]:
        future: Future[RunOutcome] = Future()
        future.set_result(task(spec))
        return future

    def rebuild(self) -> None:
        pass

    def close(self, cancel: bool = False) -> None:
        pass


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle; it stops the workers


def _probe() -> int:
    return os.getpid()


class _LocalBackend(_Backend):
    def __init__(self, jobs: int) -> None:
        self.slots = jobs
        self.name = f"{jobs} local worker process{'es' if jobs > 1 else ''}"
        # fork (Linux): workers start as copies of this process, so a script without an ``if __name__ ==
        # "__main__"`` guard, or read from stdin, works as it does with jobs=1. The pool is started before the
        # progress bar's thread, and the bar is paused while a broken pool is rebuilt. Elsewhere (macOS, where
        # fork is unsafe with system frameworks; Windows) workers are spawned and re-import the main script.
        self._context = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        if self._context.get_start_method() == "spawn":
            main_file = getattr(sys.modules.get("__main__"), "__file__", None)
            if main_file is not None and not os.path.exists(main_file):
                raise SweepError(f"worker processes cannot start from a main script that is not a file "
                                 f"({main_file}): they re-import it; run the script from a file, or use jobs=1")
        importlib.import_module("motesim.mission")  # imported once here rather than in every worker
        self.executor = self._new()

    def _new(self) -> ProcessPoolExecutor:
        pool = ProcessPoolExecutor(self.slots, mp_context=self._context, initializer=_worker_init)
        try:
            pool.submit(_probe).result(timeout=120)
        except (BrokenProcessPool, TimeoutError) as exc:
            pool.shutdown(wait=False, cancel_futures=True)
            raise SweepError(f"local worker processes could not start ({exc or type(exc).__name__}); "
                             f"see the messages above, or run with jobs=1") from None
        return pool

    def submit(self, task: Task, spec: RunSpec) -> Future[RunOutcome]:
        assert self.executor is not None
        try:
            return self.executor.submit(task, spec)
        except BrokenProcessPool as exc:  # broke since the last result was read: this spec is only a suspect
            future: Future[RunOutcome] = Future()
            future.set_exception(exc)
            return future

    def rebuild(self) -> None:
        self.close(cancel=True)
        self.executor = self._new()

    def close(self, cancel: bool = False) -> None:
        pool = self.executor
        if not isinstance(pool, ProcessPoolExecutor):
            return
        if cancel:
            # ProcessPoolExecutor cannot stop a running call; end its workers (they run nothing else of ours)
            for process in list((getattr(pool, "_processes", None) or {}).values()):
                if process.is_alive():
                    process.terminate()
        pool.shutdown(wait=True, cancel_futures=cancel)


MAX_TIMEOUT = 7 * 24 * 3600.0
"""The longest per-run timeout (a week of wall time): far beyond any run, and within what setitimer takes."""
CONNECT_DEADLINE = 10.0
"""Seconds to connect to a Dask scheduler and hear its answer to an ``identity`` request, in all."""
_ADDRESS = re.compile(r"(?:tcp://)?(?P<host>\[[0-9A-Fa-f:.]{2,45}\]|[A-Za-z0-9][A-Za-z0-9.\-]{0,252}):"
                      r"(?P<port>[0-9]{1,5})/?")


def check_address(address: Any) -> str:
    """``address`` if it names a Dask scheduler motesim can reach: ``tcp://HOST:PORT`` (or ``HOST:PORT``), or an
    in-process ``inproc://`` one; a :class:`SweepError` naming it otherwise (``tls://`` needs certificates motesim
    has no option for, ``ucx://`` a UCX build)."""
    if not isinstance(address, str) or not address.strip():
        raise SweepError(f"the scheduler address must be a string such as tcp://10.0.0.5:8786, got {address!r}")
    text = address.strip()
    if text.startswith("inproc://") and len(text) < 300:
        return text
    scheme = text.split("://", 1)[0] if "://" in text else "tcp"
    if scheme != "tcp":
        raise SweepError(f"--scheduler {text[:80]}: the {scheme[:20]}:// protocol is not supported; give the "
                         "scheduler's tcp:// address, e.g. tcp://10.0.0.5:8786")
    match = _ADDRESS.fullmatch(text)
    if match is None or not 1 <= int(match.group("port")) <= 65535:
        raise SweepError(f"--scheduler {text[:80]}: expected tcp://HOST:PORT with a port from 1 to 65535, e.g. "
                         "tcp://10.0.0.5:8786")
    return text if text.startswith("tcp://") else f"tcp://{text}"


def probe_scheduler(address: str, deadline: float = CONNECT_DEADLINE) -> None:
    """Connect to ``address`` and ask for its identity, all within ``deadline`` seconds: a listener that never
    answers, answers garbage or is no Dask scheduler is a :class:`SweepError` naming the address, never a hang."""
    import asyncio
    import socket
    import time as _clock

    from distributed.comm import connect

    started, stated = _clock.monotonic(), deadline
    match = _ADDRESS.fullmatch(address)
    if match is not None:  # a refused or unreachable port is told at once, not after Dask's retries
        try:
            socket.create_connection((match.group("host").strip("[]"), int(match.group("port"))),
                                     timeout=deadline).close()
        except OSError as exc:
            raise SweepError(f"cannot connect to the Dask scheduler at {address}: {exc.strerror or exc}") from None
        deadline = max(0.5, deadline - (_clock.monotonic() - started))

    async def ask() -> Any:
        comm = await asyncio.wait_for(connect(address, timeout=deadline), deadline)
        try:
            await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), deadline)
            return await asyncio.wait_for(comm.read(), deadline)
        finally:
            comm.abort()

    async def bounded() -> Any:
        return await asyncio.wait_for(ask(), deadline)

    try:
        answer = asyncio.run(bounded()) if not address.startswith("inproc://") else {"type": "Scheduler"}
    except (TimeoutError, asyncio.TimeoutError):
        raise SweepError(f"cannot connect to the Dask scheduler at {address}: no answer within {stated:g} s") \
            from None
    except Exception as exc:  # noqa: BLE001 - whatever a stranger sends (MemoryError on a garbage length too)
        raise SweepError(f"cannot connect to the Dask scheduler at {address}: {type(exc).__name__}: "
                         f"{str(exc)[:200]}") from None
    if not isinstance(answer, dict) or answer.get("type") != "Scheduler":
        raise SweepError(f"{address} answered, but not as a Dask scheduler ({str(answer)[:100]})")


class _DaskBackend(_Backend):
    def __init__(self, address: str) -> None:
        address = check_address(address)
        try:
            from distributed import Client
        except ImportError:
            raise SweepError(f"--scheduler {address} needs Dask distributed, which is not installed: "
                             f"pip install 'motesim[cluster]'") from None
        probe_scheduler(address)
        try:
            self.client = Client(address, timeout=f"{CONNECT_DEADLINE:g}s")
        except Exception as exc:  # noqa: BLE001 - the probe answered, the client failed: name it, whatever it was
            raise SweepError(f"cannot connect to the Dask scheduler at {address}: {type(exc).__name__}: "
                             f"{str(exc)[:200]}") from None
        workers = self.client.nthreads()
        if not workers:
            try:
                self.client.wait_for_workers(1, timeout=30)
            except (OSError, TimeoutError) as exc:
                self.client.close()
                raise SweepError(f"the Dask scheduler at {address} has no workers: {exc}") from None
            workers = self.client.nthreads()
        self.slots = max(1, sum(workers.values()))
        self.name = f"Dask cluster {address} ({len(workers)} workers, {self.slots} threads)"
        self.executor = self.client.get_executor(pure=False)

    def submit(self, task: Task, spec: RunSpec) -> Future[RunOutcome]:
        assert self.executor is not None
        return self.executor.submit(task, spec)

    def close(self, cancel: bool = False) -> None:
        assert self.executor is not None
        self.executor.shutdown(wait=not cancel)
        self.client.close()


def _backend(jobs: int | None, scheduler: str | None, runs: int) -> _Backend:
    if scheduler is not None:
        if jobs is not None:
            raise SweepError("give either jobs (local worker processes) or a scheduler (a Dask cluster), not both")
        return _DaskBackend(scheduler)
    if jobs is None:
        jobs = default_jobs()
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise SweepError(f"jobs must be a positive number of worker processes, got {jobs!r}")
    return _Backend() if jobs == 1 else _LocalBackend(min(jobs, runs))  # no idle workers for a short sweep


# --- progress --------------------------------------------------------------------------------------------------


def _console() -> Any:
    from rich.console import Console

    return Console(stderr=True)


class _Progress:
    """A rich progress bar on stderr (runs done / total, errors, elapsed, ETA), silent when stderr is not a
    terminal or ``enabled`` is false."""

    def __init__(self, enabled: bool, total: int, skipped: int, where: str) -> None:
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                                   TimeRemainingColumn)

        console = _console()
        self.errors = 0
        self._bar = Progress(TextColumn("[bold]sweep[/bold]"), BarColumn(), MofNCompleteColumn(),
                             TextColumn("{task.fields[errors]}"), TimeElapsedColumn(), TextColumn("ETA"),
                             TimeRemainingColumn(), TextColumn("[dim]{task.fields[where]}"), console=console,
                             transient=False, disable=not (enabled and console.is_terminal))
        note = f"{where}; {skipped} done earlier" if skipped else where
        self._task = self._bar.add_task("sweep", total=total, errors="", where=note)

    def __enter__(self) -> "_Progress":
        self._bar.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._bar.stop()

    def pause(self) -> None:
        """Stop the refresh thread (so that worker processes can be forked safely)."""
        self._bar.stop()

    def resume(self) -> None:
        self._bar.start()

    def advance(self, failed: bool) -> None:
        self.errors += failed
        label = f"[red]{self.errors} failed[/red]" if self.errors else ""
        self._bar.update(self._task, advance=1, errors=label)


# --- the sweep -------------------------------------------------------------------------------------------------


def run_sweep(specs: Sequence[RunSpec], store: ResultStore, *, jobs: int | None = None, scheduler: str | None = None,
              progress: bool = True, runner: Runner | None = None, retry_errors: bool = False,
              max_crashes: int = 2, timeout: float | None = None) -> list[dict[str, Any]]:
    """Run the ``specs`` not yet recorded in ``store`` and return the rows of all of them, in the order given.

    ``jobs``: worker processes (default: every core this process may use; 1 runs in this process, no pool);
    ``scheduler``: the address of a Dask distributed scheduler (``tcp://host:8786``) instead. ``runner`` maps a
    spec to its row (default :func:`motesim.experiments.runner.run_spec`); for worker processes it must pickle
    (a module-level function, in a module or the main script). ``retry_errors`` also reruns the runs recorded as
    ``error`` or ``crashed``. ``timeout`` stops a run still going after that many seconds of wall time and records
    it as an error (in-process and on local workers; on Dask, runs in worker threads are not stopped). A run that
    kills its worker ``max_crashes`` times when run alone is recorded as ``crashed``. Raises :class:`SweepError`
    if the executor cannot be used."""
    runner = runner or default_runner()
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                or not 0 < timeout <= MAX_TIMEOUT):
        raise SweepError(f"timeout must be a positive number of seconds, at most {MAX_TIMEOUT:g} (a week), got "
                         f"{timeout!r}")
    if not isinstance(max_crashes, int) or max_crashes < 1:
        raise SweepError(f"max_crashes must be a positive integer, got {max_crashes!r}")
    keys = [spec.key() for spec in specs]
    finished = store.done(("ok",) if retry_errors else ("ok", "error", "crashed"))
    pending: dict[str, RunSpec] = {}
    for spec, key in zip(specs, keys):
        if key not in finished:
            pending.setdefault(key, spec)
    unique = len(set(keys))
    if pending:
        backend = _backend(jobs, scheduler, len(pending))
        try:
            if isinstance(backend, _LocalBackend):  # Dask sends functions with cloudpickle, which takes lambdas too
                _check_picklable(runner)
            with _Progress(progress, len(pending), unique - len(pending), backend.name) as bar:
                _drive(backend, functools.partial(execute, runner, timeout=timeout), pending, store, bar,
                       max_crashes)
        except BaseException:
            backend.close(cancel=True)
            raise
        backend.close()
    rows = store.rows_for(specs)
    missing = [spec for spec, row in zip(specs, rows) if row is None]
    if missing:  # every run was recorded above; a store changed under us is the only way here
        raise SweepError(f"{store.path}: no row for {missing[0].label()} after the sweep")
    return [row for row in rows if row is not None]


def _check_picklable(runner: Runner) -> None:
    try:
        pickle.dumps(runner)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise SweepError(f"the runner {getattr(runner, '__qualname__', runner)!r} cannot be sent to worker "
                         f"processes ({exc}); define it at module level, or run with jobs=1") from None


def _worker_died(exc: BaseException) -> bool:
    """A local pool broken by a dead worker, or Dask giving up on a task whose workers died."""
    return isinstance(exc, BrokenProcessPool) or type(exc).__name__ == "KilledWorker"


def _drive(backend: _Backend, task: Task, pending: Mapping[str, RunSpec], store: ResultStore, bar: _Progress,
           max_crashes: int) -> None:
    queue = deque(pending.items())
    suspects: deque[tuple[str, RunSpec]] = deque()  # in flight when a pool broke: rerun one at a time
    crashes: dict[str, int] = {}
    inflight: dict[Future[RunOutcome], tuple[str, RunSpec]] = {}
    window = 2 * backend.slots

    def record(key: str, spec: RunSpec, outcome: RunOutcome, status: str | None = None) -> None:
        store.add(spec, outcome.row, outcome.error, outcome.wall, status=status, traceback=outcome.traceback,
                  key=key, cpu=outcome.cpu)
        bar.advance(outcome.error is not None)

    while queue or suspects or inflight:
        if suspects:
            if not inflight:
                key, spec = suspects.popleft()
                inflight[backend.submit(task, spec)] = (key, spec)
        else:
            while queue and len(inflight) < window:
                key, spec = queue.popleft()
                inflight[backend.submit(task, spec)] = (key, spec)
        alone = len(inflight) == 1
        done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
        broken = False
        for future in done:
            key, spec = inflight.pop(future)
            try:
                outcome = future.result()
            except Exception as exc:
                if not _worker_died(exc):
                    raise SweepError(f"{backend.name} failed running {spec.label()}: "
                                     f"{type(exc).__name__}: {exc}") from exc
                broken = broken or isinstance(exc, BrokenProcessPool)
                if not alone:  # any of the runs in flight may have done it: find out one at a time
                    suspects.append((key, spec))
                    continue
                crashes[key] = crashes.get(key, 0) + 1
                if crashes[key] < max_crashes:
                    suspects.append((key, spec))
                else:
                    message = (f"the run killed its worker {crashes[key]} times when run alone "
                               f"({type(exc).__name__}: {exc})")
                    record(key, spec, RunOutcome(None, message, None, 0.0), status="crashed")
                continue
            record(key, spec, outcome)
        if broken:
            for future, (key, spec) in list(inflight.items()):
                if future.done() and future.exception() is None:
                    record(key, spec, future.result())
                else:
                    suspects.append((key, spec))
            inflight.clear()
            bar.pause()
            try:
                backend.rebuild()
            finally:
                bar.resume()


__all__ = ["RunOutcome", "RunTimeout", "default_jobs", "execute", "run_sweep"]
