"""numba's on-disk kernel cache, made safe for several processes and for edited sources.

numba's cache (``cache=True``) has three gaps that matter to tractive, whose kernels are compiled
by several processes at once (``tractive serve --workers N``, a Dask study's workers, a test
run beside a command) and inline functions of other modules:

* **Concurrent writers.** ``IndexDataCacheFile.save`` reads the function's index, picks the
  first free data file number for a new signature and writes index and data. Two processes
  that compile different signatures of one function at the same time can both pick number 1:
  the index then maps one signature to the other's machine code, and the next process that
  loads it crashes (numba issues 4807 and 10128). :func:`guard_cache` holds an exclusive
  ``flock`` on one lock file per cache directory while a process saves, and a shared one while
  it loads, so the index and its data files change together.
* **Edited inlined sources.** An index is valid while the stamp (mtime, size) of the file that
  defines the function is unchanged; the index key also hashes the function's own bytecode,
  but not the functions it inlines or calls from other modules (``physics/step.py`` inlined
  into the trip kernels, the records' field offsets). After such an edit numba would load stale
  code. :func:`guard_cache` extends every kernel's stamp with the stamps of all
  :data:`KERNEL_SOURCES`, so an edit to any of them recompiles every kernel once.
* **The same kernel compiled twice.** Two processes that need a kernel the cache does not hold
  yet would both compile it (a minute for the largest kernels): a test run on two workers,
  two job processes, the Dask workers of a study. :func:`guard_cache` also holds an exclusive
  ``flock`` per kernel (a ``.lock`` file beside its index) while a process compiles one of its
  signatures, and looks in the cache again once it has the lock: the second process waits and
  loads what the first compiled. A kernel that calls another (not inlined) takes the callee's
  lock while it holds its own; calls go one way (no kernel calls itself through another), so
  two processes cannot wait for each other.

Where ``fcntl`` is missing (Windows) the locks are skipped; the stamp still applies.
"""

from __future__ import annotations

import contextlib
import functools
import os
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

KERNEL_SOURCES = (
    "constants.py",
    "physics/records.py",
    "physics/limits.py",
    "physics/elevation.py",
    "physics/step.py",
    "drive/_kernel_common.py",
    "drive/_kernel_map.py",
    "drive/_kernel_engine.py",
    "drive/_kernel_hybrid.py",
    "drive/route_driver.py",
    "drive/route_kernel.py",
    "drive/cycle_kernel.py",
    "microsim/layout.py",
    "microsim/laws.py",
    "microsim/bookkeeping.py",
    "microsim/kernel.py",
    "traffic/spacing.py",
)
"""The package's files (relative to ``src/tractive``) whose code or constants end up in the
compiled kernels: every module with ``@njit`` functions and the modules they import names
from (``tests/test_jitcache.py`` keeps the list complete)."""

LOCK_NAME = "tractive-numba.lock"
"""The lock file in each numba cache directory."""

_PACKAGE = Path(__file__).resolve().parent
_held = threading.local()
_fds: dict[str, int] = {}  # lock file -> its open descriptor in this process
_fds_lock = threading.Lock()
_thread_turn = threading.RLock()
_kernel_holds: dict[str, int] = {}  # kernel lock file -> holds in this process

KERNEL_LOCK_WAIT = 900.0
"""Seconds a process waits for another that compiles the same kernel before it compiles the
kernel itself (a process stopped in a debugger, say, must not stop the others for ever); the
largest kernel compiles in about a minute on 2 cores."""


def _after_fork() -> None:
    global _fds_lock, _thread_turn
    # the parent's descriptors: closed in the child (closing does not release the parent's
    # locks), and the locks new (a thread of the parent may have held them at the fork)
    for fd in _fds.values():
        with contextlib.suppress(OSError):
            os.close(fd)
    _fds.clear()
    _kernel_holds.clear()
    _fds_lock = threading.Lock()
    _thread_turn = threading.RLock()


if hasattr(os, "register_at_fork"):
    # a forked child (a job process) shares its parent's open lock files, and flock does not
    # exclude holders of one open file: the child opens its own
    os.register_at_fork(after_in_child=_after_fork)


@functools.cache
def kernel_sources_stamp() -> tuple[tuple[str, float, int], ...]:
    """(file, mtime, size) of each of :data:`KERNEL_SOURCES` (once per process)."""
    out = []
    for rel in KERNEL_SOURCES:
        try:
            st = (_PACKAGE / rel).stat()
        except OSError:
            out.append((rel, 0.0, -1))
        else:
            out.append((rel, st.st_mtime, st.st_size))
    return tuple(out)


def _fd(path: str) -> int | None:
    """An open descriptor of the lock file ``path`` (one per process), None if it cannot be
    created (a directory that does not exist yet holds no cache to protect); a failure is not
    kept: the next call tries again."""
    with _fds_lock:
        fd = _fds.get(path)
        if fd is None:
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
            except OSError:
                return None
            _fds[path] = fd
        return fd


@contextlib.contextmanager
def cache_lock(directory: str, exclusive: bool) -> Iterator[None]:
    """Hold the cache directory's lock (exclusive to save, shared to load). Re-entrant within a
    thread; threads of one process take turns (numba compiles under one global lock anyway)."""
    if fcntl is None or getattr(_held, "holding", False):
        yield
        return
    fd = _fd(os.path.join(directory, LOCK_NAME))
    if fd is None:
        yield
        return
    with _thread_turn:
        fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        _held.holding = True
        try:
            yield
        finally:
            _held.holding = False
            fcntl.flock(fd, fcntl.LOCK_UN)


@contextlib.contextmanager
def kernel_lock(path: str) -> Iterator[None]:
    """Hold the exclusive lock of one kernel (its lock file ``path``) while this process
    compiles it, waiting at most :data:`KERNEL_LOCK_WAIT` s for another process (then going on
    without it). Re-entrant within the process (a kernel compiling a second signature of
    itself). Taken inside numba's compiler lock (:func:`_lock_compiles`), as every other lock
    of this module, so that two threads cannot take the two in opposite orders."""
    if fcntl is None:
        yield
        return
    with _thread_turn:
        fd = _fd(path)
        holds = _kernel_holds.get(path, 0)
        locked = fd is not None and (holds > 0 or _flock_within(fd, KERNEL_LOCK_WAIT))
        if locked:
            _kernel_holds[path] = holds + 1
        try:
            yield
        finally:
            if locked and fd is not None:
                _kernel_holds[path] -= 1
                if _kernel_holds[path] == 0:
                    with contextlib.suppress(OSError):
                        fcntl.flock(fd, fcntl.LOCK_UN)


def _flock_within(fd: int, seconds: float) -> bool:
    """Take the exclusive flock of ``fd``, polling for at most ``seconds``; False when it could
    not be had (another process kept it, or the file system does not lock)."""
    deadline = time.monotonic() + seconds
    pause = 0.01
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            if time.monotonic() >= deadline:
                return False
            time.sleep(pause)
            pause = min(2.0 * pause, 0.25)
        except OSError:  # e.g. ENOLCK on a network file system: compile without the lock
            return False


def guard_cache(dispatcher: Any) -> Any:
    """``dispatcher`` (a numba ``@njit(cache=True)`` function) with its cache file guarded as
    the module docstring says; returned unchanged when it has no file cache."""
    cache_file = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    if cache_file is None or getattr(cache_file, "_tractive_guarded", False):
        return dispatcher
    cache_file._source_stamp = (cache_file._source_stamp, kernel_sources_stamp())
    directory = cache_file._cache_path
    load: Callable[..., Any] = cache_file.load
    save: Callable[..., Any] = cache_file.save

    def locked_load(key: Any) -> Any:
        with cache_lock(directory, exclusive=False):
            return load(key)

    def locked_save(key: Any, data: Any) -> None:
        with cache_lock(directory, exclusive=True):
            save(key, data)

    cache_file.load = locked_load
    cache_file.save = locked_save
    cache_file._tractive_guarded = True
    _lock_compiles(dispatcher, os.path.join(directory, cache_file._index_name + ".lock"))
    return dispatcher


def _lock_compiles(dispatcher: Any, path: str) -> None:
    """Make ``dispatcher.compile`` hold the kernel's lock (:func:`kernel_lock`) for a signature
    it has not compiled or loaded in this process yet; numba's ``compile`` itself looks in the
    cache first, so a process that waited loads the other's result."""
    from numba.core import sigutils
    from numba.core.compiler_lock import global_compiler_lock

    compile_one: Callable[[Any], Any] = dispatcher.compile

    def locked_compile(sig: Any) -> Any:
        args, _ = sigutils.normalize_signature(sig)
        if tuple(args) in dispatcher.overloads:
            return compile_one(sig)
        # numba's compiler lock first (re-entrant; numba's compile takes it anyway): a compile
        # already inside it that reaches this kernel takes the locks in the same order
        with global_compiler_lock, kernel_lock(path):
            return compile_one(sig)

    dispatcher.compile = locked_compile


def guarded_njit(njit: Callable[..., Any]) -> Callable[..., Any]:
    """numba's ``njit`` whose cached functions go through :func:`guard_cache`."""

    @functools.wraps(njit)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if len(args) == 1 and callable(args[0]) and not kwargs:  # bare @njit: no cache
            return njit(args[0])
        deco = njit(*args, **kwargs)
        if not kwargs.get("cache"):
            return deco
        return lambda f: guard_cache(deco(f))

    return wrapper
