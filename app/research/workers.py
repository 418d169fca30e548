"""Where runs execute: a local process pool, or Ray tasks (a local instance or a cluster).

Both take plain picklable work items (`RunConfig`s) and a module-level function,
and yield (item, result) as runs finish, in completion order. Ray is the
distributed engine; nothing here schedules work across machines by itself.
"""

from __future__ import annotations

import multiprocessing
import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, TypeVar

from app.errors import InputError

Item = TypeVar("Item")
Result = TypeVar("Result")


class Executor(ABC):
    """Runs `fn(item)` for many items; yields (item, fn(item)) as each finishes."""

    workers: int

    @abstractmethod
    def map_unordered(self, fn: Callable[[Item], Result],
                      items: Iterable[Item]) -> Iterator[tuple[Item, Result]]:
        ...

    def close(self) -> None:  # noqa: B027 - optional hook
        pass

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def default_workers() -> int:
    """The CPUs this process may run on (Linux's affinity mask; elsewhere all of them)."""
    if hasattr(os, "sched_getaffinity"):  # Linux only; macOS and Windows lack it
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


class LocalPool(Executor):
    """A pool of `workers` spawned processes (spawn: MuJoCo and threads do not survive fork)."""

    def __init__(self, workers: int | None = None, spawn_single: bool = False) -> None:
        """spawn_single: run even a single worker in its own process (benchmarks compare
        1 and 2 processes); by default one worker runs in this process."""
        self.workers = workers or default_workers()
        if self.workers < 1:
            raise InputError(f"--workers must be >= 1, got {self.workers}")
        self.spawn_single = spawn_single
        self._pool: ProcessPoolExecutor | None = None

    def map_unordered(self, fn: Callable[[Item], Result],
                      items: Iterable[Item]) -> Iterator[tuple[Item, Result]]:
        work = list(items)
        if not work:
            return
        if self.workers == 1 and not self.spawn_single:  # the same code in this process
            for item in work:
                yield item, fn(item)
            return
        ctx = multiprocessing.get_context("spawn")
        pool = self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx)
        try:
            pending: dict[Future[Result], Item] = {}
            queue = iter(work)
            for item in queue:  # keep a bounded backlog so an interrupt loses little
                pending[pool.submit(fn, item)] = item
                if len(pending) >= 2 * self.workers:
                    break
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    item = pending.pop(fut)
                    yield item, fut.result()
                    nxt = next(queue, None)
                    if nxt is not None:
                        pending[pool.submit(fn, nxt)] = nxt
        except BaseException:
            # Interrupted: do not wait for the runs in flight (they are not stored).
            self.close(wait=False)
            raise
        finally:
            self.close()

    def close(self, wait: bool = True) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=True)
            self._pool = None


class RayPool(Executor):
    """Ray tasks. address "auto": join a running local instance or start one (with
    `num_cpus`); any other address joins that cluster. Shuts down what it started."""

    def __init__(self, address: str = "auto", num_cpus: int | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise InputError("--ray needs Ray: pip install 'haptic-teleop[distributed]'") \
                from None
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            def init(**where: Any) -> None:  # quietly: no dashboard, no workers' logs here
                ray.init(**where, include_dashboard=False, log_to_driver=False)

            if address == "auto":
                try:
                    init(address="auto")
                except ConnectionError:
                    init(num_cpus=num_cpus)
            else:
                try:
                    init(address=address)
                except ConnectionError as exc:
                    raise InputError(f"--ray {address}: cannot join the Ray cluster ({exc})") \
                        from None
            self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))

    def map_unordered(self, fn: Callable[[Item], Result],
                      items: Iterable[Item]) -> Iterator[tuple[Item, Result]]:
        ray = self._ray
        remote = ray.remote(num_cpus=1)(fn)
        pending: dict[Any, Item] = {}  # ray.ObjectRef -> its item
        queue = iter(list(items))
        for item in queue:
            pending[remote.remote(item)] = item
            if len(pending) >= 2 * self.workers:
                break
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                item = pending.pop(ref)
                yield item, ray.get(ref)
                nxt = next(queue, None)
                if nxt is not None:
                    pending[remote.remote(nxt)] = nxt

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()
            self._started = False


def make_executor(workers: int | None, ray_address: str | None) -> Executor:
    if ray_address is not None:
        return RayPool(ray_address, num_cpus=workers)
    return LocalPool(workers)
