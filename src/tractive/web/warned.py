"""The warnings of one request (a plausibility warning such as "85 W meant as 85 kW?", a rounded
input), answered with it: every JSON answer with a warning carries ``"warnings": [...]``, the
lines the command line prints as ``warning: ...``.

Python's warnings go to one global hook, and the endpoints run in a thread pool: the hook
appends to the list of the request whose context it runs in (a context variable, which the
thread pool carries over to the endpoint's thread); outside a request it shows the warning as
before. The tractive warning categories are shown every time (not once per call site), so that
the second request with the same mistake hears of it too.
"""

from __future__ import annotations

import threading
import warnings
from contextvars import ContextVar
from typing import Any

from tractive.errors import (
    PlausibilityWarning,
    RoundedInputWarning,
    ScenarioWarning,
    warning_line,
)

CATEGORIES = (PlausibilityWarning, RoundedInputWarning, ScenarioWarning)
"""The warnings a request answers with."""

_REQUEST: ContextVar[list[str] | None] = ContextVar("tractive_request_warnings", default=None)
_before: list[Any] = [warnings.showwarning]  # the hook ours passes other warnings on to
_inside = threading.local()  # a hook installed after ours may call ours again: not twice


def _show(message: Any, category: Any, *args: Any, **kwargs: Any) -> None:
    """The warnings hook: a warning of :data:`CATEGORIES` in a request goes to its list; any
    other to the hook before ours (Python's own when that one calls back into this one)."""
    lines = _REQUEST.get()
    if lines is not None and issubclass(category, CATEGORIES):
        text = warning_line(message)
        if text not in lines:
            lines.append(text)
        return
    if getattr(_inside, "on", False):
        warnings._showwarning_orig(message, category, *args, **kwargs)  # type: ignore[attr-defined]
        return
    _inside.on = True
    try:
        _before[0](message, category, *args, **kwargs)
    finally:
        _inside.on = False


def install() -> None:
    """Route the warnings of :data:`CATEGORIES` to the request they occur in, shown every
    time unless a filter before says otherwise (``-W ignore::...`` is kept). Called at the
    start of every request: code that sets the warnings hook or filters of the process for a
    while (``warnings.catch_warnings``, a test runner) puts its own back when it is done, and
    the next request installs this one again. (While such code holds the hook, the warnings
    of requests go where it sends them.)"""
    if warnings.showwarning is not _show:
        _before[0] = warnings.showwarning
        warnings.showwarning = _show
    for category in CATEGORIES:
        if not any(f[0] == "always" and f[2] is category for f in warnings.filters):
            warnings.filterwarnings("always", category=category, append=True)


class CollectWarnings:
    """ASGI middleware: each request starts with an empty list of warnings."""

    def __init__(self, app: Any) -> None:
        self.app = app

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] == "http":
            install()
        token = _REQUEST.set([] if scope["type"] == "http" else None)
        try:
            await self.app(scope, receive, send)
        finally:
            _REQUEST.reset(token)


def with_warnings(obj: Any) -> Any:
    """``obj`` (a JSON answer) with the request's warnings as ``"warnings"`` when there are
    any and it is an object."""
    lines = _REQUEST.get()
    if lines and isinstance(obj, dict):
        return {**obj, "warnings": list(lines)}
    return obj
