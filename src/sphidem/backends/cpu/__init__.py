"""The CPU backend: numba ``njit``/``prange`` loops around the plain laws (:mod:`.compiler`), and the
fluid backend whose arrays are NumPy arrays (:mod:`.fluid`)."""
