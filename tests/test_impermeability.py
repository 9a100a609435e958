"""Impermeable walls and grains (sphidem.sph.impermeability): the correction against positions
and velocities whose answer is known, momentum conservation with a grain, and a small dam break
into a grain on the floor that must not put water inside it or behind a wall."""

import csv

import numpy as np
import pytest

from sphidem.run import simulation
from sphidem.run.leaks import inside_grains
from sphidem.sph import impermeability as imp

from test_coupling import box, prepared, sphere


def test_tank_planes_put_particles_back_and_stop_their_approach():
    size = np.array([0.5, 0.1, 0.2])
    x = np.array([[0.1, 0.05, -0.003],    # below the floor, falling and sliding
                  [0.2, 0.05, 0.05],      # inside: untouched
                  [-0.002, 0.104, 0.1],   # behind two walls (x = 0, y = W), leaving x = 0 already
                  [0.52, 0.05, 0.25]])    # over a side wall's top (open): left through the top
    v = np.array([[0.3, 0.0, -0.5], [1.0, 2.0, 3.0], [0.4, 0.2, 0.0], [1.0, 0.0, -1.0]])
    x1, v1 = x.copy(), v.copy()
    depth, dv = np.empty(4), np.empty((4, 3))
    imp.tank_planes(x1, v1, size, True, 1e-6, depth, dv)
    np.testing.assert_allclose(x1[0], [0.1, 0.05, 1e-6], atol=1e-15)
    np.testing.assert_allclose(v1[0], [0.3, 0.0, 0.0])          # the tangential part kept
    assert np.array_equal(x1[1], x[1]) and np.array_equal(v1[1], v[1])
    np.testing.assert_allclose(x1[2], [1e-6, 0.1 - 1e-6, 0.1], atol=1e-15)
    np.testing.assert_allclose(v1[2], [0.4, 0.0, 0.0])          # moving out of x = 0: kept
    assert np.array_equal(x1[3], x[3]) and np.array_equal(v1[3], v[3])
    np.testing.assert_allclose(depth, [0.003, 0.0, 0.004, 0.0], atol=1e-15)
    np.testing.assert_allclose(dv[0], [0.0, 0.0, 0.5])
    counters = imp.new_counters()
    imp.tally(counters, "wall", depth, dv, 1e-3, np.full(4, 1000.0))
    assert counters["wall_corrections"] == 2
    assert counters["wall_volume"] == pytest.approx(1e-4 * (0.003 + 0.004))  # (m/ρ)^⅔ = (1e-6 m³)^⅔
    assert counters["wall_impulse"] == pytest.approx(1e-3 * (0.5 + 0.2))
    assert counters["max_depth"] == pytest.approx(0.004)


def test_two_surface_contact_is_the_smallest_change_that_approaches_neither():
    # against a brute-force search over the multipliers (a, b) ≥ 0 of Δv = a n1 + b n2, for
    # random normals (wedges with nearly opposite normals included) and velocities
    rng = np.random.default_rng(3)
    grid = np.linspace(0.0, 3.0, 601)
    A, B = np.meshgrid(grid, grid, indexing="ij")
    for _ in range(200):
        n1, n2 = rng.normal(size=(2, 3))
        n1 /= np.linalg.norm(n1)
        n2 /= np.linalg.norm(n2)
        if rng.random() < 0.3:  # a wedge
            n2 = -n1 + 0.2 * rng.normal(size=3)
            n2 /= np.linalg.norm(n2)
        v = rng.normal(size=3)
        u1, u2, c = v @ n1, v @ n2, n1 @ n2
        a, b = imp.two_surface_contact(u1, u2, c)
        w = v + a * n1 + b * n2
        assert a >= 0 and b >= 0
        bound = max(-u1, 0) + max(-u2, 0)
        ok = (u1 + A + B * c >= 0) & (u2 + A * c + B >= 0)
        norm = np.sqrt(A**2 + B**2 + 2 * A * B * c)
        best = np.unravel_index(np.argmin(np.where(ok, norm, np.inf)), A.shape) if ok.any() else None
        if best is not None and max(A[best], B[best]) < bound - 0.01:  # the grid's step is 0.005
            assert w @ n1 >= -1e-9 and w @ n2 >= -1e-9
            assert np.linalg.norm(a * n1 + b * n2) <= norm[ok].min() + 1e-9
        elif best is None or max(A[best], B[best]) > bound + 0.01:  # a squeeze: each surface its own
            assert (a, b) == (max(-u1, 0), max(-u2, 0))


def test_a_squeeze_hands_no_solid_more_than_the_particle_brings():
    """Two surfaces closing on a particle at 1 m/s each, their normals opposite to 0.1°: the exact
    projection would need multipliers of ~ 2/(1 − c²) ≈ 6.6e5 m/s, equal and opposite impulses on
    the two solids; each takes the particle's approach to it alone instead."""
    c = -np.cos(np.radians(0.1))
    assert 2.0 / (1.0 - c * c) > 6e5
    assert imp.two_surface_contact(-1.0, -1.0, c) == (1.0, 1.0)
    assert imp.two_surface_contact(-0.3, 0.0, c) == (0.3, 0.0)  # one closing, one still: the first


def test_a_particle_inside_a_grain_goes_out_and_the_grain_takes_its_momentum(tmp_path):
    case, source, scene, run_dir = prepared(tmp_path, sphere(1500.0, 0.05, radius=0.02), boundary="mdbc")
    run = simulation.Run(case, source, scene, run_dir)
    f, st, coupled = run.fluid, run.state, run.coupled
    m, M = f.model.fluid_mass, run.model.grain_mass[0]
    st.v[0] = [0.1, 0.0, -0.2]
    c = st.x[0].copy()
    e = np.array([0.6, 0.0, 0.8])                  # radial direction
    f.state.fluid_x[0] = c + 0.016 * e                   # 4 mm inside the R = 20 mm sphere
    f.state.fluid_v[0] = -1.0 * e + [0.0, 0.3, 0.0]      # moving in at 1 m/s, and along the surface
    p_before = m * f.state.fluid_v.sum(axis=0) + M * st.v[0]
    coupled.impermeable_solids()
    inside, _ = inside_grains(f.state.fluid_x, run.model, st)
    assert not inside.any()
    r = np.linalg.norm(f.state.fluid_x[0] - c)
    assert r == pytest.approx(0.02, abs=1.5e-3)    # on the surface, to the level set's accuracy
    # relative to the surface's own velocity (the grain's, after the impulse) it no longer approaches
    n = (f.state.fluid_x[0] - c) / r
    u = f.state.fluid_v[0] - (st.v[0] + np.cross(st.omega[0], f.state.fluid_x[0] - c))
    assert u @ n >= -1e-9 * np.linalg.norm(u) - 0.02  # the impulse moved the grain a little
    assert f.state.fluid_v[0][1] == pytest.approx(0.3, abs=0.05)  # the tangential motion mostly kept
    np.testing.assert_allclose(m * f.state.fluid_v.sum(axis=0) + M * st.v[0], p_before, atol=1e-12)
    assert f.state.penetration["grain_corrections"] == 1
    assert f.state.penetration["max_depth"] == pytest.approx(0.004, abs=1.5e-3)


def _sphere_sunk_into_the_floor(tmp_path):
    """A sphere R = 20 mm at rest, its centre 19.5 mm above the floor: (run, fluid, grains, coupled)."""
    case, source, scene, run_dir = prepared(tmp_path, sphere(1500.0, 0.0195, radius=0.02), boundary="mdbc")
    run = simulation.Run(case, source, scene, run_dir)
    st = run.state
    st.x[0] = [0.06, 0.06, 0.0195]
    st.v[0] = 0.0
    st.omega[0] = 0.0
    return run, run.fluid, st, run.coupled


def test_a_particle_in_the_lens_of_a_grain_and_the_floor_leaves_both_at_once(tmp_path):
    # A sphere R = 20 mm sunk 0.5 mm into the floor by its contact; a particle 3 mm off the
    # contact's axis, 0.1 mm under the floor, is inside both: 0.17 mm deep in the sphere, whose
    # normal there points nearly down, against the floor's up. One correction must take it out
    # of both (sideways, out of the lens) and stop its approach to the floor. The normals are
    # 9° from opposite: approaching neither would push the sphere and the floor apart with
    # multipliers of 1.25 and 1.74 m/s, more than the particle's approach (0.5 m/s), so each
    # surface takes its own approach (the squeeze rule of two_surface_contact): the particle keeps
    # moving 0.2 m/s along the floor, 0.03 m/s into the sphere, to be corrected at the next step.
    run, f, st, coupled = _sphere_sunk_into_the_floor(tmp_path)
    x0 = np.array([0.063, 0.06, -0.0001])
    f.state.fluid_x[0] = x0
    f.state.fluid_v[0] = [-0.2, 0.0, -0.5]
    inside, _ = inside_grains(f.state.fluid_x[:1], run.model, st)
    assert inside.all()
    coupled.impermeable_solids()
    inside, _ = inside_grains(f.state.fluid_x[:1], run.model, st)
    assert not inside.any()
    assert f.state.fluid_x[0, 2] >= 0.0
    assert f.state.fluid_v[0, 2] >= -1e-12                   # no longer into the floor
    n = (x0 - [0.06, 0.06, 0.0195]) / np.linalg.norm(x0 - [0.06, 0.06, 0.0195])
    assert (f.state.fluid_v[0] - st.v[0]) @ n == pytest.approx(-0.2 * n[0], abs=1e-3)
    assert np.allclose(f.state.fluid_v[0], [-0.2, 0.0, 0.0], atol=1e-12) and not st.v[0].any()


def test_a_particle_pushed_from_a_grain_into_the_floor_ends_outside_both(tmp_path):
    # The sphere of the test above, sunk 0.5 mm into the floor; a particle 4 mm off the contact's
    # axis and 0.02 mm above the floor is 0.1 mm inside the sphere only. Out of the sphere along
    # its normal (nearly down) it lands 0.09 mm under the floor; out of the floor, straight up,
    # back into the sphere: put out of each in turn the passes alternate and end inside one
    # (measured in the irregular pack: 8 of 4 297 particles inside a grain, up to 0.088 mm).
    # Out of the floor, the sphere it has just left must count as the second surface.
    run, f, st, coupled = _sphere_sunk_into_the_floor(tmp_path)
    f.state.fluid_x[0] = [0.064, 0.06, 0.00002]
    f.state.fluid_v[0] = [0.0, 0.0, -0.5]
    inside, depth = inside_grains(f.state.fluid_x[:1], run.model, st)
    assert inside.all() and depth[0] > 5e-5
    coupled.impermeable_solids()
    inside, _ = inside_grains(f.state.fluid_x[:1], run.model, st)
    assert not inside.any()
    assert f.state.fluid_x[0, 2] >= 0.0
    assert f.state.fluid_v[0, 2] >= -1e-12



def test_a_particle_between_a_cube_face_and_the_floor_leaves_along_the_slab_to_its_nearest_rim(tmp_path, monkeypatch):
    # A 40 mm cube tilted 0.2° about x and sunk 0.5 mm into the floor: under its bottom face the
    # lens is a slab 0.5 mm thick and 40 mm wide, the normals 0.2° from opposite. The sideways step
    # that clears both tangent planes, 2 max(d1, d2)/|n1 + n2|, is 2 · 0.3 mm / 0.0035 ≈ 0.17 m
    # (0.5 m was seen in the cube pack at 12.5 mm; without a bound on it, max_step = ∞, the
    # particle jumps to the tank's wall), and along either normal it only enters the other solid
    # (the test below). The way
    # out is along the slab: the particle, 19 mm from the face's +x edge (20.5 and 21 mm from
    # the others), leaves there, in steps of dp/4, and is then lifted out of the floor.
    from sphidem.backends.cpu import fluid as cpu_fluid

    half = np.radians(0.1)
    grain = box((0.04, 0.04, 0.04), 1500.0, (0.06, 0.06, 0.0195)) + f"orientation = [{np.cos(half)}, {np.sin(half)}, 0.0, 0.0]\n"
    case, source, scene, run_dir = prepared(tmp_path, grain, boundary="mdbc")
    x0 = np.array([0.061, 0.0605, -0.0002])  # 0.3 mm inside the cube, 0.2 mm under the floor

    def correct(max_step=None):
        run = simulation.Run(case, source, scene, run_dir)
        f, st = run.fluid, run.state
        st.v[0] = 0.0
        st.omega[0] = 0.0
        f.state.fluid_x[0] = x0
        f.state.fluid_v[0] = [0.0, 0.0, -0.3]
        assert inside_grains(f.state.fluid_x[:1], run.model, st)[0].all()
        if max_step is not None:  # (..., margin, max_step, depth, who, dv, wall_depth, wall_dv, slide)
            real = cpu_fluid.threads_for

            def unbounded(parallel, kernel, *args):
                if kernel is not imp.solid_surfaces:
                    return real(parallel, kernel, *args)
                args = list(args)
                assert args[-7] == f.params.dp and args[-8] == imp.MARGIN * f.params.dp
                args[-7] = max_step
                return real(parallel, kernel, *args)

            monkeypatch.setattr(cpu_fluid, "threads_for", unbounded)
        run.coupled.impermeable_solids()
        monkeypatch.undo()
        return np.linalg.norm(f.state.fluid_x[0] - x0), f.state.fluid_x[0].copy(), f.params.dp, run

    moved, x, dp, run = correct()
    assert not inside_grains(x[None], run.model, run.state)[0].any() and x[2] >= 0.0
    assert x[0] > 0.08 and 0.019 <= moved <= 0.019 + dp / 4 + 1e-3, (x, moved)  # seen: 20.0 mm
    c = run.fluid.state.penetration
    assert c["lens_moves"] == 1 and c["lens_distance"] == pytest.approx(moved, abs=1e-3)
    assert c["lens_longest"] == c["lens_distance"]
    assert correct(max_step=1e9)[0] > 5 * dp  # seen: 59.5 mm, onto the tank's end wall


@pytest.mark.parametrize("tilt", [0.0, 0.02])
def test_water_in_the_lens_under_a_cube_on_the_floor_leaves_it(tmp_path, tilt):
    # A 60 mm cube (the pack's) resting on the floor, flat or tilted 0.02° about x, pressed 20 µm
    # into it by its contact (the misses of the cube pack at dp = 12.5 mm were µm deep there):
    # fluid particles spread through the lens under its bottom face, inside both. Put out along
    # either normal they only enter the other solid (the kernel before the slab march left 922 of
    # 1 027 inside the flat cube, 103 inside and 130 under the floor of 905 under the tilted one).
    # Each must leave, sideways: far from the face's edges along the slab to the nearest edge
    # (a march step, dp/4, beyond it at most); within a few mm of an edge, where the level set's
    # rounded edge makes the lens a wedge, by the step along n1 + n2 that clears both tangent
    # planes (dp at most).
    a, delta, dp = 0.06, 2e-5, 0.0125
    t = np.radians(tilt)
    zc = a / 2 * (np.cos(t) + np.sin(t)) - delta
    grain = box((a, a, a), 1500.0, (0.08, 0.06, zc)) + f"orientation = [{np.cos(t / 2)}, {np.sin(t / 2)}, 0.0, 0.0]\n"
    case, source, scene, run_dir = prepared(tmp_path, grain, boundary="mdbc", dp=dp, L=0.16, H=0.14)
    run = simulation.Run(case, source, scene, run_dir)
    f, st = run.fluid, run.state
    st.v[0] = 0.0
    st.omega[0] = 0.0
    rng = np.random.default_rng(7)
    p = np.column_stack([0.08 + rng.uniform(-a / 2, a / 2, 2000), 0.06 + rng.uniform(-a / 2, a / 2, 2000),
                         rng.uniform(-delta, 0.0, 2000)])
    p = p[inside_grains(p, run.model, st)[0]][:300]
    assert len(p) >= 200
    f.state.fluid_x[:len(p)] = p
    f.state.fluid_v[:len(p)] = [0.0, 0.0, -0.1]
    run.coupled.impermeable_solids()
    x = f.state.fluid_x[:len(p)]
    assert not inside_grains(x, run.model, st)[0].any()
    assert (x[:, 2] >= 0.0).all()
    moved = np.linalg.norm(x - p, axis=1)
    edge = np.minimum(a / 2 - np.abs(p[:, 0] - 0.08), a / 2 - np.abs(p[:, 1] - 0.06))
    assert np.all(moved <= np.maximum(edge + dp / 4, dp) + 1e-4), (moved - edge).max()
    marched = f.state.penetration["lens_moves"]
    assert 0.8 * len(p) <= marched <= len(p), marched  # seen: 275 and 270 of 300


def test_water_where_two_cubes_meet_on_the_floor_leaves_every_lens(tmp_path):
    # Two 60 mm cubes side by side on the floor, each pressed 20 µm into it and into the other:
    # three lenses meet at their bottom edges. Fluid particles within 50 µm of two of the solids,
    # inside one. Between the cube's rounded bottom edge and the floor the normals are nearly
    # opposite, and the step along n1 + n2 (the difference of two normals, mm long) landed as
    # often in the neighbour's lens; with six passes, particles ended inside (the kernel before
    # this test: 79 of 600 inside a cube or behind the floor, 450 before the slab march; in the
    # cube pack at 12.5 mm, lens_probe.py at t = 0.78 s, 59 inside and 28 behind of 18 432).
    # The step is taken only where it lands in no solid, else the march along the lens.
    a, delta, dp = 0.06, 2e-5, 0.0125
    grains = box((a, a, a), 1500.0, (0.05, 0.08, a / 2 - delta)) + box((a, a, a), 1500.0, (0.11 - delta, 0.08, a / 2 - delta))
    case, source, scene, run_dir = prepared(tmp_path, grains, boundary="mdbc", dp=dp, L=0.16, H=0.14)
    run = simulation.Run(case, source, scene, run_dir)
    f, st, model = run.fluid, run.state, run.model
    st.v[:] = 0.0
    st.omega[:] = 0.0
    rng = np.random.default_rng(5)
    p = np.column_stack([rng.uniform(0.07, 0.09, 40000), rng.uniform(0.045, 0.115, 40000),
                         rng.uniform(-5e-5, 5e-5, 40000)])
    phi = np.column_stack([model.shapes[model.grain_shape[g]].phi_grad(p - st.x[g])[0] for g in range(2)])
    near = (phi > -5e-5).sum(axis=1) + (p[:, 2] < 5e-5)
    inside = (phi > 0).any(axis=1) | (p[:, 2] < 0)
    p = p[inside & (near >= 2)][:600]
    assert len(p) == 600
    x, v = f.state.fluid_x.copy(), f.state.fluid_v.copy()
    x[:600], v[:600] = p, rng.normal(scale=0.3, size=(600, 3))
    f.state.fluid_x, f.state.fluid_v = x, v
    run.coupled.impermeable_solids()
    x = f.state.fluid_x[:600]
    assert not inside_grains(x, model, st)[0].any()
    assert (x[:, 2] >= 0.0).all()
    assert np.linalg.norm(x - p, axis=1).max() <= a / 2 + dp / 4  # along a face to its edge at most


DAM_BREAK_ON_A_GRAIN = """
[case]
name = "{name}"
t_end = 0.35
[output]
every = 0.01
vtk = false
leaks = true
[domain]
size = [0.3, 0.06, 0.16]
[fluid]
density = 1000.0
dp = 0.01
blocks = [{{ min = [0.0, 0.0, 0.0], max = [0.1, 0.06, 0.12] }}]
[sph]
boundary = "mdbc"
impermeable = {impermeable}
[dem]
kn = 1.0e4
kt = 9.0e3
restitution = 0.3
[[grains]]
shape = "box"
size = [0.04, 0.04, 0.04]
density = 1250.0
node_count = 150
position = [0.2, 0.03, 0.0201]
"""


def _dam_break_on_a_grain(tmp_path, impermeable):
    name = f"grain-{impermeable}"
    path = tmp_path / f"{name}.toml"
    path.write_text(DAM_BREAK_ON_A_GRAIN.format(name=name, impermeable=str(impermeable).lower()))
    summary = simulation.start(*simulation.prepare(str(path), out=str(tmp_path / name)))
    assert summary["status"] == "completed", summary["message"]
    return list(csv.DictReader(open(tmp_path / name / "leaks.csv"))), summary


@pytest.mark.slow
def test_a_dam_break_puts_no_water_into_a_grain_on_the_floor(tmp_path):
    # mDBC, dp = 10 mm, a 40 mm box of 1250 kg/m³ on the floor struck by a 0.12 m column. Without
    # the correction water enters the box and goes behind the walls (the run below with it off
    # shows that this case can fail); with it, none at any output time, and nothing is excluded.
    rows, summary = _dam_break_on_a_grain(tmp_path, True)
    assert max(int(r["inside_grain"]) for r in rows) == 0
    assert max(int(r["behind_wall"]) for r in rows) == 0
    assert summary["fluid_excluded"] == 0
    assert summary["impermeability"]["grain_corrections"] > 0   # the grain was reached
    off, _ = _dam_break_on_a_grain(tmp_path, False)
    assert max(int(r["inside_grain"]) + int(r["behind_wall"]) for r in off) > 0


def test_conforming_shell_puts_the_first_layer_dp_half_under_the_surface():
    # sph.grain_lattice = "surface": on a sphere of R = 4.3 dp the lattice's first layer lies
    # from 0.21 to 0.73 dp under the surface; moved onto φ = dp/2 it lies there to the level
    # set's accuracy, and the particles per unit area stay those of the lattice (same count).
    from sphidem.coupling.grain_particles import sample_shell
    from sphidem.grains.shapes import sphere as sphere_shape

    dp = 0.01
    shape = sphere_shape(0.043, 1500.0)
    plain = sample_shell(shape, dp, 2)
    conf = sample_shell(shape, dp, 2, conform=True)
    assert len(conf.x) == len(plain.x)
    r = np.linalg.norm(conf.x, axis=1)
    first = r > 0.043 - dp
    phi_plain = 0.043 - np.linalg.norm(plain.x, axis=1)
    assert np.ptp(phi_plain[phi_plain < dp]) > 0.4 * dp  # 0.21-0.73 dp on this lattice
    np.testing.assert_allclose(0.043 - r[first], 0.5 * dp, atol=0.03 * dp)
    np.testing.assert_allclose(0.043 - r[~first], 1.5 * dp, atol=0.03 * dp)
    # the ghost is the mirror image across the surface: at φ = −dp/2
    np.testing.assert_allclose(np.linalg.norm(conf.ghost[first], axis=1) - 0.043, 0.5 * dp, atol=0.03 * dp)


def test_conforming_shell_stays_inside_a_grain_a_few_dp_wide():
    # a cube 4.8 dp wide (the dam-break-grains cubes at dp = 12.5 mm) is a 4 × 4 × 4 block of
    # lattice points; moved onto the levels along ∇φ, the inner 2 × 2 × 2 (on the diagonals,
    # where ∇φ is not defined) went 1.1 dp outside the cube. Every point stays inside, the
    # first layer on φ = dp/2, the count that of the lattice.
    from sphidem.coupling.grain_particles import sample_shell
    from sphidem.grains.shapes import box

    dp = 0.0125
    cube = box((0.06045, 0.06045, 0.06045), 1500.0, node_count=600)
    plain = sample_shell(cube, dp, 4)
    conf = sample_shell(cube, dp, 4, conform=True)
    assert len(conf.x) == len(plain.x) == 64
    phi, _ = cube.phi_grad(conf.x)
    assert phi.min() > 0.0, phi.min() / dp
    first = phi < dp
    assert first.sum() == 56  # the 4 × 4 × 4 block's outer points
    np.testing.assert_allclose(phi[first], 0.5 * dp, atol=0.05 * dp)



def test_fitted_lattice_puts_a_boxs_first_layer_half_a_spacing_under_each_face():
    # sph.grain_lattice = "fitted": the cube pack's cube, 4.84 dp wide at 12.5 mm, gets
    # round(4.84) = 5 sites a side at spacing s = 12.09 mm, the outer ones s/2 under its faces
    # (the body lattice: 4 a side, 0.92 dp under them, and 64 particles for a volume of 113 dp³).
    # Two such cubes face to face have a spacing s across their contact, as the tank's wall layers.
    from sphidem.coupling.grain_particles import sample_shell
    from sphidem.grains.shapes import box

    dp, a = 0.0125, 0.0605
    cube = box((a, a, a), 1250.0, node_count=600)
    fit = sample_shell(cube, dp, 4, fitted=True)
    assert len(fit.x) == 125
    s = a / 5
    for axis in range(3):
        np.testing.assert_allclose(np.unique(np.round(fit.x[:, axis] / s, 6)), [-2, -1, 0, 1, 2], atol=1e-3)
    depth = a / 2 - np.abs(fit.x).max(axis=1)
    np.testing.assert_allclose(depth[depth < s], 0.5 * s, atol=1e-3 * dp)
    assert len(sample_shell(cube, dp, 4).x) == 64

STILL_WATER = """
[case]
name = "still"
t_end = 0.1
[output]
every = 0.01
vtk = false
[domain]
size = [0.3, 0.3, 0.16]
[fluid]
density = 1000.0
dp = 0.0125
blocks = [{{ min = [0.0, 0.0, 0.0], max = [0.3, 0.3, 0.1] }}]
[sph]
boundary = "mdbc"
h_swl = 0.1
grain_lattice = "{lattice}"
[[grains]]
shape = "box"
size = [0.06, 0.06, 0.06]
density = 1250.0
node_count = 150
fixed = true
position = [0.155, 0.155, 0.055]
"""


@pytest.mark.slow
def test_still_water_round_a_box_off_the_fluids_lattice_stays_still(tmp_path):
    # A fixed 60 mm box (the cube pack's, 4.8 dp at 12.5 mm) mid-water, placed so that its body
    # lattice lies 0.4 dp off the fluid's. Still water must stay still: by 0.1 s the tank alone reaches 3.8 mm/s rms
    # from its start-up, with the box on the fitted lattice 6.1 mm/s (the first fluid layer meets
    # the box's lattice off its own). On the body lattice the first layer lies 0.92 dp under
    # every face and the water gains energy without end: 24 mm/s at 0.1 s; round the resting cube
    # pack that flow grew until it lifted cubes (docs/validation/leaks, still_water.py).
    path = tmp_path / "still.toml"
    path.write_text(STILL_WATER.format(lattice="fitted"))
    run = simulation.Run(*simulation.prepare(str(path), out=str(tmp_path / "run")))
    run.run()
    f = run.fluid
    rms = float(np.sqrt(np.mean(np.sum(f.state.fluid_v ** 2, axis=1))))
    assert rms < 0.010, rms
