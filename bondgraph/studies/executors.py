"""Where the runs of a study go: this process, a process pool, any concurrent.futures executor, or Dask.

The runs are cut into chunks (about 16 per worker, so that the progress bar
moves and the workers stay busy to the end). Every chunk carries its first
run's number and the swept values; the study itself (:class:`~.plan.Task`)
reaches each worker once:

- ``"serial"``: in this process, one run at a time (a linear model with
  constant inputs: up to 64 at a time, batched);
- ``"processes"``: a :class:`concurrent.futures.ProcessPoolExecutor` with a
  worker per core, made for the study and closed after it; each worker gets
  the study in its initializer and ignores Ctrl-C (the caller handles it);
- a :class:`concurrent.futures.Executor` of one's own: the study is pickled
  once here and sent with every chunk as bytes, unpickled and compiled once
  per worker process;
- a ``dask.distributed.Client``: the study is scattered to every worker once
  (``broadcast=True``); chunks are submitted and gathered as they complete.

Whatever the executor, the results are put in their place by run number, so
the dataset does not depend on the order in which chunks finish. Dask is
imported only when a Client or a scheduler address is given.

Everything is refused before the first run: a scheduler address that is not
``tcp://HOST:PORT`` (or ``dask://``, ``ws://``, ``wss://``) before any
connection is tried (:func:`scheduler_address`), and inputs that cannot be
pickled for a process pool, by name (an executor left to choose runs such a
study in this process instead).
"""

from __future__ import annotations

import ipaddress
import math
import os
import pickle
import re
import signal
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import describe
from ..errors import BondGraphError, ParameterError
from ..simulation.progress import DELAY, wanted
from .plan import Task
from .runs import Chunk, evaluate, evaluate_payload

__all__ = ["SCHEMES", "SERIAL_LIMIT", "Outcome", "connect", "is_dask_client", "run_study", "scheduler_address"]

#: Studies of at most this many runs run in this process when no executor is named (and so does the
#: exact response of a linear model without step metrics, batched, whatever the number of runs).
SERIAL_LIMIT = 8
_CHUNKS_PER_WORKER = 16
_BATCH = 64  # runs of the exact linear response computed together in this process
#: The schemes of a scheduler address a study connects to by itself (``dask://`` is ``tcp://``). A TLS or
#: in-process scheduler needs a Client made by the caller (with its security settings), passed as the executor.
SCHEMES = ("tcp", "dask", "ws", "wss")
_ADDRESS = "tcp://HOST:PORT (or dask://, ws://, wss://)"
_LABEL = r"[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?"  # of a host name (an IPv4 address is one too)
_HOST = re.compile(rf"{_LABEL}(?:\.{_LABEL})*\Z")
_PORT = re.compile(r"[0-9]{1,5}\Z")


@dataclass
class Outcome:
    """The results of every run (NaN where not run), which ran, and whether the study completed."""

    outputs: np.ndarray
    final: np.ndarray
    eigenvalues: np.ndarray
    metrics: np.ndarray
    errors: list[str]
    ran: np.ndarray
    complete: bool
    executor: str
    interrupted: bool = False  # stopped by Ctrl-C (or a KeyboardInterrupt from the progress callback)


def is_dask_client(value: object) -> bool:
    """True for a ``distributed.Client``, told by its class's module, without importing dask."""
    return any(
        kind.__name__ == "Client" and kind.__module__.split(".")[0] == "distributed" for kind in type(value).__mro__
    )


def scheduler_address(address: str, argument: str = "executor") -> str:
    """The address a Dask Client connects to, from ``tcp://HOST:PORT`` or ``dask://HOST:PORT``, checked.

    The host is a name or an IP address (an IPv6 one in brackets), the port
    a number from 1 to 65535; ``dask://`` is read as ``tcp://``. Nothing is
    connected to.

    Raises
    ------
    ParameterError
        Naming ``argument`` and the address, saying what was expected.

    Examples
    --------
    >>> scheduler_address("dask://127.0.0.1:8786"), scheduler_address("tcp://[::1]:8786")
    ('tcp://127.0.0.1:8786', 'tcp://[::1]:8786')
    >>> scheduler_address("tcp://127.0.0.1:abc")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: executor 'tcp://127.0.0.1:abc': expected a port from 1 to 65535 ..., found 'abc'
    """
    where = f"{argument} {address!r}"
    scheme, separator, rest = address.partition("://")
    kind = scheme  # as dask spells them: in lower case
    if not separator or kind not in SCHEMES:
        found = f"the scheme {scheme!r}" if separator else "no scheme"
        hint = ("; a TLS or in-process scheduler needs a dask.distributed.Client of your own, passed as the executor"
                if kind.lower() in ("tls", "inproc") else "")
        raise ParameterError(f"{where}: expected a Dask scheduler address {_ADDRESS}, found {found}{hint}",
                             [argument])
    if rest.startswith("["):  # [IPv6]:port
        close = rest.find("]")
        host, after = (rest[1:close], rest[close + 1:]) if close > 0 else (rest, "")
        port = after[1:] if after.startswith(":") else None
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise ParameterError(f"{where}: expected an IPv6 address in [brackets], found {rest!r}",
                                 [argument]) from None
        shown = f"[{host}]"
    else:
        host, colon, port_text = rest.rpartition(":")
        host, port = (host, port_text) if colon else (rest, None)
        if not _HOST.match(host):
            found = repr(host) if host else "none"
            raise ParameterError(f"{where}: expected a host name or an IP address before :PORT, found {found}",
                                 [argument])
        shown = host
    if port is None:
        raise ParameterError(f"{where}: expected HOST:PORT, found no port", [argument])
    if not _PORT.match(port) or not 1 <= int(port) <= 65535:
        raise ParameterError(f"{where}: expected a port from 1 to 65535 after the host, found {port!r}", [argument])
    return f"{'tcp' if kind == 'dask' else kind}://{shown}:{int(port)}"


def connect(address: str, timeout: float) -> Any:
    """A Client of the Dask scheduler at ``address`` (see :func:`scheduler_address`), within ``timeout`` seconds."""
    target = scheduler_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise ParameterError(
            f"executor {address!r}: a Dask scheduler needs dask.distributed; install it with "
            "pip install \"dask[distributed]\"", ["executor"],
        ) from None
    try:
        return Client(target, timeout=timeout, set_as_default=False)
    except Exception as error:  # a timeout, a refused connection, or the comm layer's own complaint
        text = " ".join(str(error).split()) or type(error).__name__
        raise BondGraphError(
            f"executor {address!r}: no Dask scheduler answered at {target} within {timeout:g} s ({text}); "
            "start one (dask scheduler) or check the address"
        ) from None


def _workers(executor: object) -> int:
    count = getattr(executor, "_max_workers", None)
    if isinstance(count, int) and count > 0:
        return count
    return _cores()


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _chunks(runs: int, workers: int, limit: int | None = None) -> Iterator[tuple[int, int]]:
    size = max(1, math.ceil(runs / (workers * _CHUNKS_PER_WORKER)))
    if limit is not None:
        size = min(size, limit)
    for start in range(0, runs, size):
        yield start, min(runs, start + size)


class _Progress:
    """A tqdm bar of runs done (rate, ETA), a callback ``f(done, total)``, or nothing."""

    def __init__(self, total: int, progress: object, description: str) -> None:
        self.total, self.done = total, 0
        self.callback: Callable[[int, int], object] | None = None
        self.bar: Any = None
        if callable(progress):
            self.callback = progress
        elif wanted(progress):  # type: ignore[arg-type]
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=description, unit="run", delay=DELAY, file=sys.stderr,
                            dynamic_ncols=True, leave=True)

    def advance(self, runs: int) -> None:
        self.done += runs
        if self.bar is not None:
            self.bar.update(runs)
        if self.callback is not None:
            self.callback(self.done, self.total)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class _Collector:
    def __init__(self, task: Task, runs: int) -> None:
        n, k, r, m = len(task.eqs.states), len(task.times), len(task.outputs), len(task.metrics)
        self.task = task
        self.outputs = np.full((runs, r, k), math.nan)
        self.final = np.full((runs, n), math.nan)
        self.eigenvalues = np.full((runs, n), complex(math.nan, math.nan))
        self.metrics = np.full((runs, r, m), math.nan)
        self.errors = ["not run (the study was interrupted)"] * runs
        self.ran = np.zeros(runs, dtype=bool)

    def add(self, chunk: Chunk, values: np.ndarray, names: tuple[str, ...]) -> None:
        part = slice(chunk.start, chunk.start + chunk.done)
        self.outputs[part] = chunk.outputs[: chunk.done]
        self.final[part] = chunk.final[: chunk.done]
        self.eigenvalues[part] = chunk.eigenvalues[: chunk.done]
        self.metrics[part] = chunk.metrics[: chunk.done]
        self.errors[part] = chunk.errors[: chunk.done]
        self.ran[part] = True
        if self.task.fail_fast:
            for i in range(chunk.start, chunk.start + chunk.done):
                if self.errors[i]:
                    shown = ", ".join(f"{n} = {v:g}" for n, v in zip(names, values[i]))
                    raise BondGraphError(f"run {i} ({shown}) failed: {self.errors[i]}")

    def outcome(self, complete: bool, executor: str, interrupted: bool = False) -> Outcome:
        return Outcome(self.outputs, self.final, self.eigenvalues, self.metrics, self.errors, self.ran,
                       complete, executor, interrupted)


def _ignore_interrupts(token: str, payload: bytes) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the caller, which stops the study
    _PAYLOADS[token] = payload


_PAYLOADS: dict[str, bytes] = {}
#: What a pool or a cluster raises when a worker dies under a chunk (by name: dask is optional).
_LOST_WORKER = frozenset({"BrokenProcessPool", "BrokenExecutor", "KilledWorker", "CommClosedError"})


def _pooled(token: str, start: int, values: np.ndarray) -> Chunk:
    return evaluate_payload(token, _PAYLOADS[token], start, values)


def _payload(task: Task, executor: str) -> bytes:
    """``task`` pickled for other processes; an input that does not pickle is refused by name."""
    try:
        return pickle.dumps(task)
    except Exception as error:  # PicklingError, or the AttributeError / TypeError of an object pickle refuses
        reason = error
        items = task.u.items() if isinstance(task.u, Mapping) else [("", task.u)]
        for name, given in items:
            try:
                pickle.dumps(given)
            except Exception as found:  # any failure names this input
                argument = f"u[{name!r}]" if name else "u"
                qualified = getattr(given, "__qualname__", None)
                shown = f"the function {qualified}" if callable(given) and qualified else describe(given)
                raise ParameterError(
                    f"{argument}: executor {executor!r} sends the study to its workers pickled, and {shown} cannot "
                    f"be pickled ({type(found).__name__}: {found}); give a formula of t as text ('sin(t)'), a "
                    "function defined at the top level of a module, or executor='serial'",
                    [str(name) or "u"],
                ) from None
        raise ParameterError(
            f"executor {executor!r}: the study cannot be sent to other processes ({type(reason).__name__}: "
            f"{reason}); use executor='serial'", ["executor"],
        ) from None


def run_study(task: Task, values: np.ndarray, names: tuple[str, ...], executor: object, progress: object,
              description: str) -> Outcome:
    """Every run of ``task`` (``values[r]``: the swept parameters of run ``r``) on ``executor``.

    Everything about the executor is checked before the first run: an input
    that cannot be sent to other processes is refused by name (with no
    executor named, the study then runs in this process).
    """
    runs = values.shape[0]
    collector = _Collector(task, runs)
    bar = _Progress(runs, progress, description)
    owned: Any = None
    label = "serial"
    payload: bytes | None = None
    try:
        if executor is None:
            batched = task.exact and not task.metrics  # thousands of runs a second here: a pool only adds cost
            executor = "processes" if runs > SERIAL_LIMIT and _cores() > 1 and not batched else "serial"
            if executor == "processes":
                try:
                    payload = _payload(task, "processes")
                except ParameterError:  # an input only this process can call: no pool
                    executor = "serial"
        if isinstance(executor, str) and "://" in executor:
            scheduler_address(executor)  # an address sweep did not connect to: refused with the reason
        if executor == "serial":
            for start, stop in _chunks(runs, 1, _BATCH if task.exact else 1):
                chunk = evaluate(task, start, values[start:stop])
                collector.add(chunk, values, names)
                bar.advance(chunk.done)
            return collector.outcome(True, label)
        if executor == "processes":
            payload = payload or _payload(task, "processes")
            owned = ProcessPoolExecutor(max_workers=_cores(), initializer=_ignore_interrupts,
                                        initargs=(task.token, payload))
            label = f"processes ({_cores()})"
            futures = {owned.submit(_pooled, task.token, start, values[start:stop]): (start, stop)
                       for start, stop in _chunks(runs, _cores())}
            outcome = _gather(futures, as_completed, collector, bar, values, names, label, None)
            if outcome.complete:
                pool, owned = owned, None
                pool.shutdown(wait=True)
            return outcome
        if is_dask_client(executor):
            return _dask(task, executor, values, names, collector, bar)
        if isinstance(executor, Executor):
            label = type(executor).__name__
            payload = _payload(task, label)
            futures = {executor.submit(evaluate_payload, task.token, payload, start, values[start:stop]): (start, stop)
                       for start, stop in _chunks(runs, _workers(executor))}
            return _gather(futures, as_completed, collector, bar, values, names, label, None)
        raise ParameterError(
            "executor: expected 'serial', 'processes', a concurrent.futures.Executor, a dask.distributed.Client "
            f"or a scheduler address ('tcp://host:port'), found {describe(executor)}", ["executor"],
        )
    except KeyboardInterrupt:  # Ctrl-C, or a progress callback that stops the study
        return collector.outcome(False, label, interrupted=True)
    finally:
        bar.close()
        if owned is not None:  # interrupted, or a worker lost: stop the pool now
            _stop(owned)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut ``pool`` down at once: the chunks not started are cancelled, the workers still in one are ended.

    The workers ignore Ctrl-C, and a worker left to finish its chunk would
    keep the interrupted command alive for as long as the chunk takes.
    """
    workers = list((getattr(pool, "_processes", None) or {}).values())  # no public handle before Python 3.14
    pool.shutdown(wait=False, cancel_futures=True)
    for worker in workers:
        if worker.is_alive():
            worker.terminate()
    for worker in workers:
        worker.join(timeout=5.0)


def _gather(
    futures: dict[Any, tuple[int, int]], completed: Callable[..., Any], collector: _Collector, bar: _Progress,
    values: np.ndarray, names: tuple[str, ...], label: str, shutdown: Callable[..., Any] | None,
    cancel: Callable[[list[Any]], Any] | None = None,
) -> Outcome:
    finished = False
    try:
        for future in completed(list(futures)):
            try:
                chunk = future.result()
            except Exception as error:  # a run's own failure is in its chunk: this is the worker itself
                if type(error).__name__ not in _LOST_WORKER:
                    raise
                warnings.warn(
                    f"a worker of the study was lost ({type(error).__name__}: {error}); the runs done so far "
                    "are returned, marked incomplete (attrs['complete'] is False)",
                    RuntimeWarning, stacklevel=2,
                )
                return collector.outcome(False, label)
            collector.add(chunk, values, names)
            bar.advance(chunk.done)
        finished = True
        return collector.outcome(True, label)
    except KeyboardInterrupt:  # Ctrl-C, or a progress callback that stops the study
        return collector.outcome(False, label, interrupted=True)
    finally:
        if not finished:
            pending = [f for f in futures if not f.done()]
            if cancel is not None:
                cancel(pending)
            else:
                for future in pending:
                    future.cancel()
            if shutdown is not None:
                shutdown(wait=False, cancel_futures=True)


def _dask(task: Task, client: Any, values: np.ndarray, names: tuple[str, ...], collector: _Collector,
          bar: _Progress) -> Outcome:
    from distributed import as_completed as dask_completed

    threads = client.nthreads()
    workers = max(1, sum(threads.values()) if threads else 1)
    shared = client.scatter(task, broadcast=True, hash=False)
    futures: dict[Any, tuple[int, int]] = {}
    for start, stop in _chunks(values.shape[0], workers):
        future: Future[Chunk] = client.submit(evaluate, shared, start, values[start:stop], pure=False)
        futures[future] = (start, stop)
    try:
        return _gather(futures, dask_completed, collector, bar, values, names, f"dask ({workers} threads)", None,
                       cancel=client.cancel)
    finally:
        client.cancel([shared])
