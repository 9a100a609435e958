"""Thread count and wait policy: SPHIDEM_THREADS, run.threads, --threads (sphidem.threads)."""

import os
import subprocess
import sys

import numba
import numpy as np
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


class _Clock:
    """A fake wall clock advanced by each step: 2 units per step on 2 threads, 1 on one (a busy
    core beside the run), or the reverse."""

    def __init__(self, slow_on_two):
        self.t, self.slow_on_two = 0.0, slow_on_two

    def step(self):
        two = numba.get_num_threads() > 1
        self.t += (2.0 if two == self.slow_on_two else 1.0)

    def __call__(self):
        return self.t


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs a pool of two threads")
@pytest.mark.parametrize("slow_on_two", [True, False])
def test_tuner_keeps_the_faster_count(slow_on_two):
    from sphidem.threads import ThreadTuner

    n = numba.config.NUMBA_NUM_THREADS
    before = numba.get_num_threads()
    clock, lines = _Clock(slow_on_two), []
    tuner = ThreadTuner(n, period=100.0, probe=10.0, warmup=5, log=lines.append, clock=clock)
    try:
        seen = []
        for _ in range(200):
            clock.step()
            tuner.after_step()
            seen.append(numba.get_num_threads())
        best = 1 if slow_on_two else n
        # after the warm-up and one probe of each count, the faster one is held
        assert tuner.choice == best
        assert seen[-1] == best or tuner.phase.startswith("probe")
        assert 1 in seen and n in seen  # both were timed
        assert bool(lines) == slow_on_two  # a change is logged, keeping the count is not
        if lines:
            assert lines[0].startswith(f"threads: {n} -> 1")
    finally:
        numba.set_num_threads(before)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs a pool of two threads")
def test_a_coupled_run_is_the_same_bits_when_the_thread_count_changes_every_few_steps(tmp_path):
    """What lets the tuner switch mid-run: grains in water stepped with the count changing every
    three steps end in the same state, bit for bit, as on a fixed count."""
    from test_coupling import prepared, sphere
    from sphidem.run import simulation
    from sphidem.threads import ThreadTuner

    states = []
    for switching in (False, True):
        case, source, scene, run_dir = prepared(tmp_path, sphere(1500.0, 0.05), name=f"sw{int(switching)}", t_end=1.0)
        case.run.adapt_threads = False
        run = simulation.Run(case, source, scene, run_dir)
        tuner = ThreadTuner(numba.config.NUMBA_NUM_THREADS, period=0.0, probe=0.0, warmup=1)
        try:
            counts = set()
            for _ in range(45):
                run.run(max_steps=1)
                if switching:
                    tuner.after_step()
                counts.add(numba.get_num_threads())
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        assert len(counts) == (2 if switching else 1)
        f = run.fluid
        o = f.state.fluid_id.argsort()
        states.append((f.state.fluid_x[o], f.state.fluid_v[o], f.state.fluid_rho[o], f.state.bound_rho[f.state.bound_id.argsort()],
                       run.state.x, run.state.v, run.state.q, run.state.L))
    for a, b in zip(*states):
        np.testing.assert_array_equal(a, b)
