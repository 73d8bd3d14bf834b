"""Progress bars for long loops (Monte Carlo runs, trips with a very small dt, batches).

Long loops take a ``progress(done, total)`` callback; :func:`terminal_bar` gives one that draws
a rich progress bar on stderr when stderr is a terminal (and does nothing elsewhere, so that
logs and pipes stay clean).
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator

Tick = Callable[[float, float], None]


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
