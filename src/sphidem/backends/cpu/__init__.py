"""The CPU backend: numba ``njit``/``prange`` loops around the plain laws (:mod:`.compiler`)."""
