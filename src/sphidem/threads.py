"""How many threads the kernels use, and how they wait: chosen before numba starts its pool.

- **Count**: ``SPHIDEM_THREADS`` (environment) sets the size of numba's thread pool when
  sphidem is imported before numba (otherwise ``NUMBA_NUM_THREADS`` or all cores);
  ``run.threads`` in a case file and ``sphidem run --threads N`` pick a count within the pool
  (:func:`use_threads`).
- **Waiting**: numba's OpenMP layer is preferred (then TBB, then its own workqueue) and GNU
  OpenMP is asked to wait passively (``OMP_WAIT_POLICY=PASSIVE``): a thread that finishes its
  share of a parallel loop sleeps instead of spinning. With the default (active, spinning) wait
  and another process on one of two cores, every parallel region waited about one scheduler
  time slice for the descheduled thread: small loops (the pressure, the grain particles, the
  fluid load) took 9-13 ms instead of 0.1-0.5 ms and the demo ran slower on 2 threads than on 1
  (measured, docs/performance.md). Both are defaults: a value already in the environment wins.
"""

from __future__ import annotations

import os
import sys

ENV_THREADS = "SPHIDEM_THREADS"


def configure_environment() -> None:
    """Set numba's and OpenMP's environment before numba is imported (a no-op afterwards,
    except for the wait policy, which GNU OpenMP reads when the pool first starts)."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    if "numba" in sys.modules:
        return
    os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp tbb workqueue")
    n = os.environ.get(ENV_THREADS, "").strip()
    if n.isdigit() and int(n) > 0:
        os.environ["NUMBA_NUM_THREADS"] = n


def use_threads(n: int | None = None) -> int:
    """Run the parallel kernels on ``n`` threads (None or 0: ``SPHIDEM_THREADS`` if set, else
    leave numba's current count, all cores unless the caller chose otherwise); returns the
    count in use. More than the pool holds is capped at the pool's size."""
    import numba

    if not n:
        env = os.environ.get(ENV_THREADS, "").strip()
        if not (env.isdigit() and int(env) > 0):
            return numba.get_num_threads()
        n = int(env)
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n



def threads_for(parallel: bool, fn, *args):
    """``fn(*args)`` on numba's current thread count if ``parallel``, else on one thread (the same
    compiled prange kernels: the same results, see :class:`ThreadTuner`)."""
    if parallel:
        return fn(*args)
    import numba

    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return fn(*args)
    finally:
        numba.set_num_threads(threads)


class ThreadTuner:
    """Step on ``n`` threads or on one, whichever is faster now (``run.adapt_threads``).

    Beside another busy process a parallel region waits for its thread on the shared core, up
    to a scheduler time slice, and a run of short regions can go slower on two threads than on
    one (docs/performance.md). Every ``period`` seconds of wall time the tuner times ``probe``
    seconds of steps on ``n`` threads and as long on one, and keeps the faster until the next
    probe. A run's results do not depend on its thread count (every kernel sums in a fixed
    order; tests/test_threads.py), so the count may change between any two steps. Call
    :meth:`after_step` after each step; ``log`` gets one line per change.
    """

    def __init__(self, n: int, period: float = 120.0, probe: float = 2.0, warmup: int = 20, log=None,
                 clock=None):
        import time

        self.n = int(n)
        self.period, self.probe, self.log = float(period), float(probe), log
        self.clock = clock or time.perf_counter
        self.current = self.n
        self.choice = self.n  # the count held between probes
        self.warmup = int(warmup)  # steps first (compilation, the flow starting)
        self.phase = "warmup" if self.n > 1 else "off"
        self.t0 = None
        self.steps = 0
        self.rate = {}

    def _set(self, k):
        import numba

        numba.set_num_threads(k)
        self.current = k

    def _start(self, phase, now):
        self.phase, self.t0, self.steps = phase, now, 0

    def after_step(self):
        """Count one step; switch the thread count when a probe ends."""
        if self.phase == "off":
            return
        now = self.clock()
        self.steps += 1
        if self.phase == "warmup":
            if self.steps >= self.warmup:
                self._set(self.n)
                self._start("probe_n", now)
            return
        if self.phase == "hold":
            if now - self.t0 >= self.period:
                self._set(self.n)
                self._start("probe_n", now)
            return
        if now - self.t0 < self.probe or self.steps < 3:
            return
        self.rate[self.phase] = self.steps / (now - self.t0)
        if self.phase == "probe_n":
            self._set(1)
            self._start("probe_1", now)
            return
        best = self.n if self.rate["probe_n"] >= self.rate["probe_1"] else 1
        if best != self.choice and self.log is not None:
            self.log(f"threads: {self.choice} -> {best} ({self.rate['probe_n']:.3g} steps/s on {self.n}, "
                     f"{self.rate['probe_1']:.3g} on 1)")
        self.choice = best
        self._set(best)
        self._start("hold", now)
