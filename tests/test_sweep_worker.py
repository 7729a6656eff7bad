"""A sweep worker keeps its freed memory for the next chunk (study/sweep/_worker.py)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from flexshape.study.sweep import _worker

CHURN = """
import json, resource, sys
import numpy as np
from flexshape.study.sweep._worker import keep_freed_memory
took = keep_freed_memory() if sys.argv[1] == "keep" else None
def chunk():  # a chunk's references: 32 moves of three 24,001 x 2 arrays, freed together
    refs = [[np.empty((24001, 2)) for _ in range(3)] for _ in range(32)]
    for r in refs:
        for a in r:
            a.fill(1.0)
chunk()
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(5):
    chunk()
print(json.dumps({"took": took, "faults": resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before}))
"""


def _faults(mode: str) -> dict:
    out = subprocess.run([sys.executable, "-c", CHURN, mode], capture_output=True, text=True, check=True, timeout=120)
    return json.loads(out.stdout)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_a_worker_reuses_its_freed_chunks_instead_of_faulting_fresh_pages():
    plain, kept = _faults("plain"), _faults("keep")
    assert kept["took"] is True
    # 5 chunks of 18 MB each: with the defaults every chunk faults ~4,600 pages in again, kept it faults almost none
    assert plain["faults"] > 10_000
    assert kept["faults"] < plain["faults"] / 10


def test_the_settings_are_glibc_sized_and_hold_a_chunk():
    assert _worker.MMAP_BYTES <= 32 << 20  # glibc refuses a larger M_MMAP_THRESHOLD on 64-bit
    chunk_references = 32 * 3 * 24_001 * 2 * 8  # a default chunk of 2-s moves with the 10-s hold
    assert _worker.TRIM_BYTES > 2 * chunk_references
