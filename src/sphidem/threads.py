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
