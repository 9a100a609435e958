"""A water block thrown on the floor at 3 m/s must not pass through it (mDBC dry tests).

256 particles (dp = 12.5 mm, a 0.1 × 0.1 × 0.05 m block 2 dp above the floor), c0 sized for
0.3 m of water (34 m/s, as the dam-break-grains case), 0.06 s: the impact and the splash.
The floor's first layer of boundary particles sits dp/2 below the floor surface z = 0; a
fluid particle below −dp/4 is halfway into it. With the ghost-node ("hydrostatic") dry test
alone, the floor particles under the arriving block are dry (the fluid around their ghost nodes
is in tension on average while the block's first layer is compressed to 60-100 kPa) and the
block falls through the floor (more than 10 dp deep); with the pressure override (the default)
and with no dry test (DualSPHysics) no particle gets below z = 0.
"""

import numpy as np
import pytest

from sphidem.sph import boundary as bnd
from sphidem.sph.system import FluidParameters, FluidSystem

DP = 0.0125
SIZE = np.array([0.25, 0.25, 0.3])


def _lattice(lo, hi):
    axes = [np.arange(a + 0.5 * DP, b - 1e-9, DP) for a, b in zip(lo, hi)]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)


def deepest_below_floor(mdbc_dry, speed=3.0, t_end=0.06):
    x = _lattice([0.075, 0.075, 0.025], [0.175, 0.175, 0.075])
    params = FluidParameters(dp=DP, boundary="mdbc", h_swl=0.3, parallel=False, mdbc_dry=mdbc_dry)
    s = FluidSystem.build(params, x, bnd.tank_walls(SIZE, DP, 4), np.full(3, -0.06), np.array([0.31, 0.31, 1.0]),
                          fluid_v=np.tile([0.0, 0.0, -speed], (len(x), 1)), fluid_rho=np.full(len(x), 1000.0))
    deepest = -np.inf
    while s.state.t < t_end:
        s.step()
        deepest = max(deepest, -float(s.state.fluid_x[:, 2].min()))
    return deepest


@pytest.mark.parametrize("mdbc_dry", ["pressure", "none"])
def test_block_thrown_on_the_floor_stays_above_it(mdbc_dry, one_thread):
    assert deepest_below_floor(mdbc_dry) < 0.25 * DP


def test_ghost_dry_test_alone_lets_the_block_through(one_thread):
    """The configuration is demanding enough to show the flaw the pressure override fixes."""
    assert deepest_below_floor("hydrostatic") > 0.5 * DP
