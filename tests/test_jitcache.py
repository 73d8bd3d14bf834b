"""The kernel cache guard (tractive._jitcache): the lock between processes and the stamp of the
inlined sources."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from tractive import _jitcache

PACKAGE = Path(_jitcache.__file__).resolve().parent
PYTHON_ONLY = {"_jit", "_jitcache", "_checks", "units", "errors", "reference"}
"""Modules that kernel modules import for their Python wrappers (or, ``reference``, for their
uncompiled copies) only: nothing of them is compiled."""


def _tractive_imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.startswith("tractive."):
                module = node.module.removeprefix("tractive.")
                for alias in node.names:  # ``from tractive.microsim import laws``: a module
                    sub = f"{module}.{alias.name}"
                    is_module = (PACKAGE / (sub.replace(".", "/") + ".py")).is_file()
                    out.add(sub if is_module else module)
    return out


def _file_of(module: str) -> str:
    rel = module.replace(".", "/")
    return f"{rel}/__init__.py" if (PACKAGE / rel).is_dir() else f"{rel}.py"


def test_kernel_sources_list_every_compiled_module_and_what_they_import():
    listed = set(_jitcache.KERNEL_SOURCES)
    assert all((PACKAGE / rel).is_file() for rel in listed)
    compiled = {
        str(p.relative_to(PACKAGE))
        for p in PACKAGE.rglob("*.py")
        if "\n@njit(" in p.read_text(encoding="utf-8")
    }
    assert compiled <= listed, compiled - listed
    for rel in compiled:  # what compiled code can read: the names these modules import
        for module in _tractive_imports(PACKAGE / rel) - PYTHON_ONLY:
            assert _file_of(module) in listed, f"{rel} imports {module}, not in KERNEL_SOURCES"


def test_every_kernel_stamp_includes_the_inlined_sources():
    from tractive.drive import route_kernel
    from tractive.physics import step

    stamp = _jitcache.kernel_sources_stamp()
    assert stamp == _jitcache.kernel_sources_stamp.__wrapped__()
    assert [s[0] for s in stamp] == list(_jitcache.KERNEL_SOURCES)
    assert all(size > 0 for _, _, size in stamp)
    for kernel in (route_kernel.route_run, step.graded):
        cache_file = kernel._cache._cache_file
        assert cache_file._source_stamp[1] == stamp
        assert cache_file._tractive_guarded


def test_a_kernel_waits_for_another_process_that_holds_the_cache_lock(tmp_path, monkeypatch):
    """A process that saves to the cache holds its lock exclusively; a kernel's cache load in
    this process must wait for it (so no process reads an index half-way through a save)."""
    (tmp_path / "guarded_mod.py").write_text(
        textwrap.dedent(
            """
            from tractive._jit import jit_for

            njit, _ = jit_for(__name__)


            @njit(cache=True)
            def plus_one(x):
                return x + 1.0
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    mod = importlib.import_module("guarded_mod")
    cache_dir = Path(mod.plus_one._cache._cache_path)  # __pycache__ or NUMBA_CACHE_DIR's
    cache_dir.mkdir(parents=True, exist_ok=True)
    released = tmp_path / "released"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import fcntl, os, time\n"
            f"fd = os.open({str(cache_dir / _jitcache.LOCK_NAME)!r}, os.O_RDWR | os.O_CREAT)\n"
            "fcntl.flock(fd, fcntl.LOCK_EX)\n"
            "print('locked', flush=True)\n"
            "time.sleep(3.0)\n"
            f"open({str(released)!r}, 'w').write(repr(time.time()))\n"
            "fcntl.flock(fd, fcntl.LOCK_UN)\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
        assert mod.plus_one(1.0) == 2.0
        done = time.time()
    finally:
        holder.wait(timeout=30)
        sys.modules.pop("guarded_mod", None)
    assert done >= float(released.read_text()), "the kernel did not wait for the lock"
    assert list(cache_dir.glob("guarded_mod.plus_one-*.nbi")), "the kernel was not cached"


def test_a_process_waits_for_another_compiling_the_same_kernel_and_loads_its_result(
    tmp_path, monkeypatch
):
    """While one process compiles a kernel (it holds the kernel's lock), another that needs the
    same kernel waits and then loads it from the cache instead of compiling it again."""
    (tmp_path / "compiled_once.py").write_text(
        textwrap.dedent(
            """
            from tractive._jit import jit_for

            njit, _ = jit_for(__name__)


            @njit(cache=True)
            def plus_two(x):
                return x + 2.0
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    released = tmp_path / "released"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            f"sys.path.insert(0, {str(tmp_path)!r})\n"
            "import compiled_once\n"
            "from tractive import _jitcache\n"
            "cf = compiled_once.plus_two._cache._cache_file\n"
            "path = cf._cache_path + '/' + cf._index_name + '.lock'\n"
            "with _jitcache.kernel_lock(path):\n"
            "    print('locked', flush=True)\n"
            "    time.sleep(2.0)\n"
            "    assert compiled_once.plus_two(1.0) == 3.0\n"  # compiles and saves
            f"    open({str(released)!r}, 'w').write(repr(time.time()))\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        mod = importlib.import_module("compiled_once")
        assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
        assert mod.plus_two(1.0) == 3.0
        done = time.time()
    finally:
        assert holder.wait(timeout=60) == 0
        sys.modules.pop("compiled_once", None)
    assert done >= float(released.read_text()), "the kernel did not wait for the compile lock"
    stats = mod.plus_two.stats
    assert sum(stats.cache_hits.values()) == 1 and not stats.cache_misses, (
        "the waiting process compiled the kernel again instead of loading it"
    )


def test_the_kernel_lock_is_reentrant_and_excludes_other_processes(tmp_path):
    """kernel_lock held twice in this process (a kernel compiling a second signature of itself)
    stays held until the outer hold ends; meanwhile another process cannot take it."""
    path = str(tmp_path / "k.lock")
    probe = (
        "import fcntl, os, sys\n"
        f"fd = os.open({path!r}, os.O_RDWR | os.O_CREAT)\n"
        "try:\n"
        "    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)\n"
        "except BlockingIOError:\n"
        "    sys.exit(3)\n"
    )

    def other_gets_it() -> bool:
        code = subprocess.run([sys.executable, "-c", probe], check=False).returncode
        assert code in (0, 3)
        return code == 0

    with _jitcache.kernel_lock(path):
        with _jitcache.kernel_lock(path):
            assert not other_gets_it()
        assert not other_gets_it(), "the inner release let the lock go"
    assert other_gets_it()


def test_a_forked_child_opens_its_own_lock_file(tmp_path):
    """flock does not exclude two holders of one open file, which a fork shares: the child
    (a web job process) must not reuse its parent's descriptor."""
    import os

    parent_fd = _jitcache._fd(str(tmp_path))
    assert parent_fd is not None
    pid = os.fork()
    if pid == 0:  # the child: its own descriptor, or exit code 1
        os._exit(0 if _jitcache._fd(str(tmp_path)) not in (None, parent_fd) else 1)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
