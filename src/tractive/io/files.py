"""Reading input files so that every failure is a one-line :class:`ParameterError`.

Missing files, directories, unreadable or non-UTF-8 bytes and TOML syntax errors are reported
with the file (and the line where known); :func:`line_of` finds the line of a key in TOML text
so that schema errors can name it too.
"""

from __future__ import annotations

import os
import re
import tomllib
from collections.abc import Callable, Mapping
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

from tractive.errors import ParameterError, UnknownPresetError

T = TypeVar("T")

_TOML_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")
_TOML_END = re.compile(r"\s*\(at end of document\)\s*$")


def exists(path: str | Path, file: bool = False) -> bool:
    """``os.path.exists`` (or ``isfile``) that is False, not an error, for impossible names
    (too long, an embedded NUL byte). (os.path: a pathlib object costs a few microseconds, a
    tenth of a drive cycle's run, on every preset name a run is given.)"""
    try:
        return os.path.isfile(path) if file else os.path.exists(path)
    except (OSError, ValueError):
        return False


def read_text(path: str | Path, kind: str) -> str:
    """The UTF-8 text of the file at ``path`` (a leading byte-order mark is dropped).

    ``kind`` (``"vehicle"``, ``"route"``, ...) is the field named in the error.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise ParameterError(kind, f"file not found: {p}") from None
    except IsADirectoryError:
        raise ParameterError(kind, f"is a directory, not a file: {p}") from None
    except PermissionError:
        raise ParameterError(kind, f"permission denied: {p}") from None
    except (OSError, ValueError) as exc:  # e.g. a name too long, an embedded NUL
        raise ParameterError(
            kind, f"cannot read {p}: {getattr(exc, 'strerror', None) or exc}"
        ) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ParameterError(
            kind,
            f"not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})",
            f"{p}, line {line}",
        ) from None
    return text.removeprefix("\ufeff")


def parse_toml(text: str, kind: str, where: str) -> dict[str, Any]:
    """Parse TOML text; syntax errors name ``where`` and the line."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _TOML_AT.search(msg)
        if m:
            where = f"{where}, line {m.group(1)}"
            msg = msg[: m.start()]
        elif _TOML_END.search(msg):
            msg = _TOML_END.sub(" at the end of the file", msg)
        raise ParameterError(kind, f"invalid TOML: {msg}", where) from None
    except RecursionError:
        raise ParameterError(kind, "invalid TOML: nested too deeply", where) from None


def read_toml(path: str | Path, kind: str) -> tuple[dict[str, Any], str]:
    """Parsed TOML of the file at ``path`` and its text."""
    text = read_text(path, kind)
    return parse_toml(text, kind, str(Path(path))), text


_NAME = r"""([A-Za-z0-9_\-."' ]+?)"""
_ARRAY_HEADER = re.compile(rf"^\s*\[\[\s*{_NAME}\s*\]\]\s*(#.*)?$")
_HEADER = re.compile(rf"^\s*\[\s*{_NAME}\s*\]\s*(#.*)?$")
_KEY = re.compile(r"""^\s*("[^"]*"|'[^']*'|[A-Za-z0-9_-]+)\s*=""")


def _parts(name: str) -> list[str]:
    return [p.strip().strip("\"'") for p in name.split(".")]


def line_of(text: str | None, loc: tuple[str | int, ...]) -> int | None:
    """Best-effort line number (1-based) of the key or table at ``loc`` in TOML ``text``.

    ``loc`` is a path such as ``("simulation", "duraton")`` or ``("classes", 1, "law")``.
    Returns the line of the deepest key or table header on that path, or None.
    """
    if not text or not loc:
        return None
    counts: dict[tuple[str | int, ...], int] = {}
    table: tuple[str | int, ...] = ()
    best: tuple[int, int] | None = None  # (matched depth, line)

    def consider(path: tuple[str | int, ...], line: int) -> None:
        nonlocal best
        n = len(path)
        if n and tuple(loc[:n]) == path and (best is None or n > best[0]):
            best = (n, line)

    in_string: str | None = None  # inside a multi-line string: no keys or headers there
    for i, raw in enumerate(text.splitlines(), start=1):
        was_in_string = in_string is not None
        for quote in ('"""', "'''"):
            if (in_string in (None, quote)) and raw.count(quote) % 2 == 1:
                in_string = None if in_string == quote else quote
        if was_in_string:
            continue
        m = _ARRAY_HEADER.match(raw)
        if m:
            base: tuple[str | int, ...] = tuple(_parts(m.group(1)))
            k = counts.get(base, 0)
            counts[base] = k + 1
            table = (*base, k)
            consider(base, i)  # the array itself (e.g. an unknown [[limit]])
            consider(table, i)
            continue
        m = _HEADER.match(raw)
        if m:
            table = tuple(_parts(m.group(1)))
            consider(table, i)
            continue
        m = _KEY.match(raw)
        if m:
            consider((*table, m.group(1).strip("\"'")), i)
    return best[1] if best else None


def where_at(where: str, text: str | None, loc: tuple[str | int, ...]) -> str:
    """``where`` with ``, line N`` added when the line of ``loc`` is found in ``text``."""
    line = line_of(text, loc)
    return f"{where}, line {line}" if line else where


# ---- built-in presets (data files in the package) ----------------------------------------------
@cache
def preset_names(folder: str, suffix: str = ".toml") -> list[str]:
    """Names of the presets in ``tractive/data/<folder>`` (files ending in ``suffix``)."""
    root = resources.files("tractive") / "data" / folder
    return sorted(p.name[: -len(suffix)] for p in root.iterdir() if p.name.endswith(suffix))


def preset_text(kind: str, folder: str, name: str, suffix: str = ".toml") -> tuple[str, str]:
    """(key, text) of a built-in preset: the name is matched without case, ``_`` as ``-``;
    an unknown name is an :class:`~tractive.errors.UnknownPresetError` listing the known ones."""
    key = str(name).strip().lower().replace("_", "-")
    names = preset_names(folder, suffix)
    if key not in names:
        raise UnknownPresetError(kind, str(name), names)
    root = resources.files("tractive") / "data" / folder
    return key, (root / f"{key}{suffix}").read_text(encoding="utf-8")


def preset_toml(kind: str, folder: str, name: str, label: str) -> tuple[dict[str, Any], str, str]:
    """(data, where, text) of a built-in TOML preset (:func:`preset_text`), ``where`` naming it
    as ``"<label> <key>"`` for errors."""
    key, text = preset_text(kind, folder, name)
    where = f"{label} {key}"
    return parse_toml(text, kind, where), where, text


def preset_model(from_dict: Callable[..., T], kind: str, folder: str, name: str, label: str) -> T:
    """A built-in TOML preset as its model (the one reading of every TOML preset kind):
    ``from_dict(data, where=, text=)`` of :func:`preset_toml`, so that an error names the preset
    and the line."""
    data, where, text = preset_toml(kind, folder, name, label)
    return from_dict(data, where=where, text=text)


_PRESETS: dict[tuple[Callable[[str], Any], str], Any] = {}
"""The names :func:`load_spec` resolved to a built-in preset: (preset function, name) -> the
preset (the preset functions cache their objects, so this holds the same ones)."""


def _no_entry(path: str) -> bool:
    """True when nothing (file, directory, link) is at ``path``: ``os.access``, which answers
    without raising, unlike the ``os.stat`` of ``isfile`` for a missing name (an exception:
    about 1 µs of a drive cycle's 100 µs run); impossible names count as nothing there."""
    try:
        return not os.access(path, os.F_OK)
    except (OSError, ValueError):
        return True


def load_spec(
    spec: Any,
    cls: type,
    preset: Callable[[str], Any],
    readers: Mapping[str, Callable[[str], Any]],
    default: Callable[[str], Any],
    field: str,
) -> Any:
    """The object a user names, the one rule of every loader: ``spec`` itself when it is a
    ``cls``; a file read by the reader of its (lower-case) suffix in ``readers``; any other
    existing file by ``default``; else the built-in ``preset(spec)``. Anything that is neither
    a ``cls`` nor text or a path is refused as ``field`` (an import report, a number).

    A name resolved to a preset once is looked up again only while nothing of that name
    exists (a file created later is read); files are read on every call."""
    if isinstance(spec, cls):
        return spec
    if not isinstance(spec, str | os.PathLike):
        inner = getattr(spec, field, None)
        hint = f"; pass its .{field}" if isinstance(inner, cls) else ""
        raise ParameterError(field, f"expected a {cls.__name__}, a preset name or a file path "
                             f"(got {type(spec).__name__}{hint})")  # fmt: skip
    text = str(spec)
    key = (preset, text)
    hit = _PRESETS.get(key)
    if hit is not None and _no_entry(text):
        return hit
    reader = readers.get(os.path.splitext(text)[1].lower())
    if reader is not None:
        return reader(text)
    if exists(text, file=True):
        return default(text)
    try:
        obj = preset(text)
    except UnknownPresetError:
        if os.path.isdir(text):  # (was "unknown preset '/some/dir'")
            raise ParameterError(
                field, f"{text} is a directory; give a file or a preset name"
            ) from None
        raise
    if len(_PRESETS) >= 1024:  # bounded: names are user input
        _PRESETS.clear()
    _PRESETS[key] = obj
    return obj
