"""``flexshape._jit.njit``: an on-disk kernel cache that never runs old code.

A generated package has a kernel that calls a kernel of another module.  Each
run is a fresh interpreter, so the second run loads the cache from disk.  The
callee is then edited with the same size and modification time: the caller
must run the new code, and the cache must be used again once it is rebuilt.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from flexshape._jit import source_stamp

SRC = Path(__file__).resolve().parents[1] / "src"

DEP = "from flexshape._jit import njit\n\nSTEP = {step}\n\n\n@njit(cache=True)\ndef bump(x):\n    return x + STEP\n"
KERNEL = textwrap.dedent(
    """
    from flexshape._jit import njit
    from genpkg.dep import bump


    @njit(cache=True)
    def run(x):
        return bump(x) * {factor}
    """
)
PROBE = "import genpkg.kernel as k; print(k.run(1), len(k.run.stats.cache_hits))"


def _write(path: Path, text: str, keep_stat: os.stat_result | None = None) -> None:
    path.write_text(text)
    if keep_stat is not None:
        os.utime(path, ns=(keep_stat.st_atime_ns, keep_stat.st_mtime_ns))


def _run(root: Path) -> tuple[int, int]:
    env = {**os.environ, "PYTHONPATH": f"{root}{os.pathsep}{SRC}"}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True, timeout=300)
    value, hits = out.stdout.split()
    return int(value), int(hits)


def test_an_edited_callee_is_never_served_from_a_stale_cache(tmp_path):
    pkg = tmp_path / "genpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    _write(pkg / "dep.py", DEP.format(step=1))
    _write(pkg / "kernel.py", KERNEL.format(factor=10))
    assert _run(tmp_path) == (20, 0)  # compiled and saved
    assert _run(tmp_path) == (20, 1)  # loaded from the disk cache
    before = (pkg / "dep.py").stat()
    _write(pkg / "dep.py", DEP.format(step=2), keep_stat=before)  # same size, same mtime
    after = (pkg / "dep.py").stat()
    assert (after.st_size, after.st_mtime_ns) == (before.st_size, before.st_mtime_ns)
    assert _run(tmp_path) == (30, 0)  # the new callee runs, compiled afresh
    assert _run(tmp_path) == (30, 1)  # and the rebuilt cache serves it
    _write(pkg / "kernel.py", KERNEL.format(factor=100))
    assert _run(tmp_path) == (300, 0)


def test_the_stamp_covers_the_import_closure(tmp_path):
    pkg = tmp_path / "stamp_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from stamp_pkg.b import X\n")
    (pkg / "b.py").write_text("from stamp_pkg import c\nX = 1\n")
    (pkg / "c.py").write_text("Y = 1\n")
    (pkg / "d.py").write_text("Z = 1\n")
    first = source_stamp(str(pkg / "a.py"))
    (pkg / "d.py").write_text("Z = 2\n")  # not imported: the stamp stays
    assert source_stamp(str(pkg / "a.py")) == first
    (pkg / "c.py").write_text("Y = 22\n")  # imported through b: the stamp changes
    assert source_stamp(str(pkg / "a.py")) != first
