"""Progress for long loops and for the first compilation of the numba kernels.

Long loops (Monte Carlo runs, trips with a very small dt, batches) take a ``progress(done,
total)`` callback; :func:`terminal_bar` gives one that draws a rich progress bar on stderr when
stderr is a terminal (and does nothing elsewhere, so that logs and pipes stay clean).

The kernels are compiled on their first run after an install (then loaded from numba's cache).
Modules that define kernels call :func:`watch_compiles` when they are imported; a caller (the
command line) that wants to say so sets :func:`on_first_compile`, which is called once, when
numba actually starts compiling (a cache load does not count).
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any

Tick = Callable[[float, float], None]

_notice: list[Callable[[], None]] = []
_watching: list[bool] = []


def on_first_compile(callback: Callable[[], None] | None) -> None:
    """Call ``callback`` once when numba starts compiling a kernel (None: stop)."""
    _notice.clear()
    if callback is not None:
        _notice.append(callback)


def watch_compiles() -> None:
    """Listen to numba's compile events (once per process; called by the kernel modules)."""
    if _watching:
        return
    from numba.core import event

    class _FirstCompile(event.Listener):  # type: ignore[misc]
        def on_start(self, ev: Any) -> None:
            while _notice:
                _notice.pop()()

        def on_end(self, ev: Any) -> None:
            pass

    event.register("numba:compile", _FirstCompile())
    _watching.append(True)


@contextlib.contextmanager
def terminal_bar(label: str, total: float, enabled: bool = True) -> Iterator[Tick]:
    """Yield ``tick(done, total)`` that advances a progress bar on stderr; a no-op when
    ``enabled`` is False or stderr is not a terminal."""
    if not enabled or not sys.stderr.isatty():
        yield lambda done, total: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    cols = (TextColumn(label), BarColumn(), TextColumn("{task.percentage:>3.0f} %"))
    err = Console(stderr=True)
    with Progress(*cols, TimeRemainingColumn(), console=err, transient=True) as bar:
        task = bar.add_task(label, total=total)
        yield lambda done, total: bar.update(task, completed=done, total=total)
