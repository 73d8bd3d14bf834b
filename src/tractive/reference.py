"""The pure-Python references of the kernels: their sources, uncompiled.

``load()`` executes the physics step (:mod:`tractive.physics.step`), the shared kernel helpers,
the route driver's rules (:mod:`tractive.drive.route_driver`) and the route and cycle kernels
(:mod:`tractive.drive.route_kernel`, :mod:`tractive.drive.cycle_kernel`) under module names
ending in ``_reference``, and ``load_micro()`` executes the microsimulation kernel
(:mod:`tractive.microsim.laws`, ``bookkeeping`` and ``kernel``) as
``tractive.microsim.laws_reference`` and so on; their ``njit`` decorators are then the
identity, so the same functions run as plain Python (each reference module calls the other
reference modules). Tests compare the compiled kernels against them step by step.
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Callable
from functools import cache
from pathlib import Path
from types import ModuleType

_HERE = Path(__file__).parent


def _load(filename: str) -> ModuleType:
    """Execute the kernel file ``filename`` (below ``tractive/``) as the module of its own name
    with ``_reference`` appended (``physics/step.py``: ``tractive.physics.step_reference``)."""
    name = "tractive." + filename.removesuffix(".py").replace("/", ".") + "_reference"
    path = _HERE / filename
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _loader(name: str, filename: str, doc: str) -> Callable[[], ModuleType]:
    """The public, cached ``load_*`` function ``name`` of one kernel file (one definition for
    the helper files instead of one look-alike function each)."""

    def load_file() -> ModuleType:
        return _load(filename)

    load_file.__name__ = load_file.__qualname__ = name
    load_file.__doc__ = doc
    return cache(load_file)


load_limits = _loader(
    "load_limits", "physics/limits.py", "The uncompiled traction limits of the tables."
)
load_elevation = _loader(
    "load_elevation", "physics/elevation.py", "The uncompiled elevation gain of a step."
)
load_step = _loader("load_step", "physics/step.py", "The uncompiled physics step.")
load_map = _loader(
    "load_map", "drive/_kernel_map.py", "The uncompiled motor-map helpers of the trip kernels."
)
load_engine = _loader(
    "load_engine", "drive/_kernel_engine.py", "The uncompiled combustion-engine helpers."
)
load_common = _loader(
    "load_common",
    "drive/_kernel_common.py",
    "The uncompiled helpers of the trip kernels (calling the uncompiled step).",
)
load_hybrid = _loader(
    "load_hybrid",
    "drive/_kernel_hybrid.py",
    "The uncompiled hybrid helpers of the trip kernels (calling the uncompiled helpers).",
)
load_driver = _loader(
    "load_driver",
    "drive/route_driver.py",
    "The uncompiled rules of the route driver (calling the uncompiled helpers).",
)


@cache
def load() -> ModuleType:
    """The uncompiled trip kernels: one module with the names of the physics step, the route
    driver and the cycle follower (and the record constants), like :mod:`tractive.kernel`."""
    from tractive.physics import records

    route = _load("drive/route_kernel.py")
    cycle = _load("drive/cycle_kernel.py")
    out = ModuleType("tractive.kernel_reference", "The uncompiled trip kernels.")
    for mod in (records, load_step(), load_common(), load_hybrid(), load_driver(), route, cycle):
        out.__dict__.update({k: v for k, v in vars(mod).items() if not k.startswith("__")})
    return out


@cache
def load_micro() -> ModuleType:
    """The uncompiled microsimulation kernel (calling the uncompiled physics step): its files
    in the order they call each other; each finds the uncompiled modules it calls in
    ``sys.modules``."""
    load_step()
    for part in ("laws", "bookkeeping"):
        _load(f"microsim/{part}.py")
    return _load("microsim/kernel.py")
