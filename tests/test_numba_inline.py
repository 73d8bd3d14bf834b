"""tractive._numba_inline: numba's IR inliner copies a callee's blocks with one memo."""

from __future__ import annotations

import numpy as np
import pytest

from tractive import _numba_inline

numba = pytest.importorskip("numba")


def test_fix_applies_to_the_installed_numba():
    """The kernels import the fix (tractive._jit); with the numba this project pins it must find
    the lines it replaces (a numba release that changed them needs the fix checked again)."""
    import tractive.physics.step  # noqa: F401 - a kernel module: jit_for applied the fix

    assert _numba_inline.APPLIED is True, "numba's inline_ir changed: check tractive._numba_inline"
    from numba.core import inline_closurecall

    code = inline_closurecall.InlineWorker.inline_ir.__code__
    (copy_ir,) = [c for c in code.co_consts if getattr(c, "co_name", "") == "copy_ir"]
    assert "memo" in copy_ir.co_varnames  # the one memo of all blocks' copies


def _clip_sum(x, lo, hi):
    total = 0.0
    for v in x:
        if v < lo:
            total += lo
        elif v > hi:
            total += hi
        else:
            total += v
    return total


def test_inlined_helpers_with_branches_and_loops_compute_what_python_does():
    """A helper of several blocks (a loop, three branches) inlined twice into one function, and
    a helper that inlines it again, give what the plain Python functions give."""
    _numba_inline.apply()
    clip_sum = numba.njit(inline="always")(_clip_sum)

    @numba.njit(inline="always")
    def nested(x, k):
        s = 0.0
        for j in range(k):
            s += clip_sum(x, -j, j)
        return s

    @numba.njit
    def outer(x):
        return clip_sum(x, -1.0, 1.0) - 2.0 * clip_sum(x, 0.0, 0.5) + nested(x, 3)

    def outer_py(x):
        nested_py = sum(_clip_sum(x, -j, j) for j in range(3))
        return _clip_sum(x, -1.0, 1.0) - 2.0 * _clip_sum(x, 0.0, 0.5) + nested_py

    x = np.random.default_rng(7).normal(0.0, 2.0, 101)
    assert outer(x) == pytest.approx(outer_py(x), rel=1e-12)
