"""Seeded results do not depend on the number of BLAS threads (beyond 1e-6 relative)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

_SCRIPT = """
import contextlib, io, json
from busctrl.cli import main
docs = []
for argv in (["rms", "--method", "simulation", "--duration", "20", "--seed", "3", "--json"],
             ["simulate", "--duration", "5", "--settle", "5", "--seed", "3", "--absorbers", "paper", "--json"]):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0
    docs.append(json.loads(buf.getvalue()))
print(json.dumps(docs))
"""


def _run(threads: int) -> list:
    env = dict(os.environ)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = str(threads)
    out = subprocess.run([sys.executable, "-c", _SCRIPT], env=env, capture_output=True, text=True, timeout=120,
                         check=True)
    return json.loads(out.stdout)


def _numbers(doc, path=""):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _numbers(v, f"{path}.{k}")
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _numbers(v, f"{path}[{i}]")
    elif isinstance(doc, (int, float)) and not isinstance(doc, bool):
        yield path, float(doc)


def test_rms_simulation_and_simulate_do_not_depend_on_blas_threads():
    one, two = _run(1), _run(2)
    a, b = dict(_numbers(one)), dict(_numbers(two))
    assert a.keys() == b.keys() and len(a) > 40
    for key, value in a.items():
        assert b[key] == pytest.approx(value, rel=1e-6, abs=1e-15), key
