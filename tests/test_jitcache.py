"""The kernel cache guard (tractive._jitcache): the lock between processes and the stamp of the
inlined sources."""

from __future__ import annotations

import ast
import importlib
import select
import subprocess
import sys
import time
from pathlib import Path

from tractive import _jitcache

PACKAGE = Path(_jitcache.__file__).resolve().parent
PYTHON_ONLY = {"_jit", "_jitcache", "_checks", "units", "errors", "reference"}
"""Modules that kernel modules import for their Python wrappers (or, ``reference``, for their
uncompiled copies) only: nothing of them is compiled."""


KERNEL_MODULE = """
from tractive._jit import jit_for

njit, _ = jit_for(__name__)
"""
"""The head of a kernel module the tests write (a kernel file of their own)."""

KERNEL = """

@njit(cache=True)
def {name}(x):
    return x + {add}
"""


def _write_kernels(tmp_path: Path, module: str, **kernels: float) -> None:
    """Write ``module``.py into ``tmp_path`` with one cached kernel ``name(x) = x + add`` for
    each of ``kernels`` (name=add)."""
    body = "".join(KERNEL.format(name=n, add=repr(a)) for n, a in kernels.items())
    (tmp_path / f"{module}.py").write_text(KERNEL_MODULE + body)


def _first_line(proc: subprocess.Popen[str], seconds: float = 60.0) -> str:
    """The first line a helper process prints, waiting at most ``seconds`` (then it is killed)."""
    assert proc.stdout is not None
    ready, _, _ = select.select([proc.stdout], [], [], seconds)
    if not ready:
        proc.kill()
        raise AssertionError(f"the helper process printed nothing in {seconds} s")
    return proc.stdout.readline().strip()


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
    _write_kernels(tmp_path, "guarded_mod", plus_one=1.0)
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
        assert _first_line(holder) == "locked"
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
    _write_kernels(tmp_path, "compiled_once", plus_two=2.0)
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
        assert _first_line(holder) == "locked"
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


DEADLOCK_SCRIPT = """
import os, subprocess, sys, threading, time
sys.path.insert(0, {path!r})
import numba
import two_kernels

cf = two_kernels.k1._cache._cache_file
lock1 = os.path.join(cf._cache_path, cf._index_name + ".lock")
holder = subprocess.Popen([sys.executable, "-c",
    "import fcntl, os, time\\n"
    f"fd = os.open({{lock1!r}}, os.O_RDWR | os.O_CREAT)\\n"
    "fcntl.flock(fd, fcntl.LOCK_EX); print('held', flush=True); time.sleep(2)"],
    stdout=subprocess.PIPE, text=True)
assert holder.stdout.readline().strip() == "held"

@numba.njit
def f(x):  # a plain jit function (the user's) calling a tractive kernel
    return two_kernels.k2(x) + 1.0

res = {{}}
t1 = threading.Thread(target=lambda: res.setdefault("k1", two_kernels.k1(1.0)), daemon=True)
t2 = threading.Thread(target=lambda: res.setdefault("f", f(1.0)), daemon=True)
t1.start(); time.sleep(0.5)  # t1 waits for k1's lock, held by the other process
t2.start()  # t2 compiles f, which needs k2 compiled
t1.join(30); t2.join(30)
holder.wait()
print("done", res.get("k1"), res.get("f"), flush=True)
os._exit(0)
"""


def test_two_threads_compiling_while_another_process_holds_a_kernel_lock_finish(tmp_path):
    """One thread waits for a kernel another process compiles (holds its lock) while a second
    thread compiles a plain jit function that calls another kernel: both finish (the kernel
    lock is taken inside numba's compiler lock, so no two threads take them in opposite
    orders; the other way round this deadlocked)."""
    _write_kernels(tmp_path, "two_kernels", k1=1.0, k2=2.0)
    out = subprocess.run(
        [sys.executable, "-c", DEADLOCK_SCRIPT.format(path=str(tmp_path))],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[-3:] == ["done", "2.0", "4.0"], out.stdout


def test_a_forked_child_opens_its_own_lock_file(tmp_path):
    """flock does not exclude two holders of one open file, which a fork shares: the child
    (a web job process) must open its own, so that the parent's lock excludes it."""
    import fcntl
    import os

    parent_fd = _jitcache._fd(str(tmp_path / _jitcache.LOCK_NAME))
    assert parent_fd is not None
    fcntl.flock(parent_fd, fcntl.LOCK_EX)
    try:
        pid = os.fork()
        if pid == 0:  # the child: exit code 0 when the parent's lock excludes it
            fd = _jitcache._fd(str(tmp_path / _jitcache.LOCK_NAME))
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os._exit(0)
            except BaseException:
                os._exit(2)
            os._exit(1)
        _, status = os.waitpid(pid, 0)
    finally:
        fcntl.flock(parent_fd, fcntl.LOCK_UN)
    assert os.waitstatus_to_exitcode(status) == 0
