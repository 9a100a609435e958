import numba
import pytest


@pytest.fixture
def one_thread():
    """Run a physics test on one numba thread: the sandbox's cores are shared, and an
    oversubscribed prange loop is several times slower than a serial one."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)
