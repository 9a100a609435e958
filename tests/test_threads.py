"""Thread count and wait policy: SPHIDEM_THREADS, run.threads, --threads (sphidem.threads)."""

import os
import subprocess
import sys

import numba
import pytest

from sphidem.threads import use_threads

PROBE = ("import sphidem, numba, os; print(numba.config.NUMBA_NUM_THREADS, os.environ['OMP_WAIT_POLICY'], "
         "os.environ['NUMBA_THREADING_LAYER_PRIORITY'], sep='|')")


def _probe(**env):
    base = {k: v for k, v in os.environ.items()
            if k not in ("SPHIDEM_THREADS", "NUMBA_NUM_THREADS", "OMP_WAIT_POLICY", "NUMBA_THREADING_LAYER_PRIORITY")}
    out = subprocess.run([sys.executable, "-c", PROBE], env={**base, **env}, capture_output=True, text=True, check=True)
    return out.stdout.strip().split("|")


def test_environment_sets_the_pool_and_a_passive_wait():
    n, policy, layers = _probe(SPHIDEM_THREADS="1")
    assert n == "1" and policy == "PASSIVE" and layers.split()[0] == "omp"
    # a value the user set wins
    assert _probe(SPHIDEM_THREADS="1", OMP_WAIT_POLICY="ACTIVE")[1] == "ACTIVE"


def test_use_threads_picks_and_caps_the_count(monkeypatch):
    before = numba.get_num_threads()
    try:
        assert use_threads(1) == 1 and numba.get_num_threads() == 1
        pool = numba.config.NUMBA_NUM_THREADS
        assert use_threads(pool + 5) == pool
        monkeypatch.setenv("SPHIDEM_THREADS", "1")
        assert use_threads(None) == 1 and use_threads(0) == 1
        monkeypatch.delenv("SPHIDEM_THREADS")
        numba.set_num_threads(pool)
        assert use_threads(None) == pool  # nothing asked: numba's count is left as it is
        numba.set_num_threads(1)
        assert use_threads(0) == 1 and numba.get_num_threads() == 1
    finally:
        numba.set_num_threads(before)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs a pool of two threads")
def test_run_threads_reaches_the_run(tmp_path, capsys):
    from cli_helpers import run_cli

    before = numba.get_num_threads()
    try:
        out = tmp_path / "r"
        code, _, err = run_cli(["run", "grain-pack", "--out", str(out), "--t-end", "0.002", "--threads", "1",
                                "--set", "grain_lattice.0.count=4", "--set", "output.vtk=false"], capsys)
        assert code in (0, None), err
        assert "on 1 thread" in (out / "log.txt").read_text()
        assert "threads = 1" in (out / "case.toml").read_text()
    finally:
        numba.set_num_threads(before)
