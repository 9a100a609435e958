"""Two-way SPH–iDEM coupling (issue 5), at coarse resolution.

Reference numbers: Archimedes (buoyancy ρ_f g V), Newton (momentum balance of fluid + grains
against gravity and the wall forces), and the ordering of sinking speeds by density.
"""

import numpy as np
import pytest

from sphidem.run import simulation

TANK = """
[case]
name = "{name}"
t_end = {t_end}
[output]
every = 0.01
vtk = false
[domain]
size = [{L}, {L}, {H}]
[fluid]
density = 1000.0
dp = {dp}
blocks = [{{ min = [0.0, 0.0, 0.0], max = [{L}, {L}, {depth}] }}]
[sph]
boundary = "{boundary}"
h_swl = {depth}
wall_loads = {wall_loads}
[dem]
kn = 1.0e4
kt = 9.0e3
restitution = 0.3
"""


def prepared(tmp_path, grains, name="t", t_end=0.1, L=0.12, H=0.14, depth=0.1, dp=0.01, boundary="dbc",
             wall_loads=False, integrator="symplectic"):
    text = TANK.format(name=name, t_end=t_end, L=L, H=H, depth=depth, dp=dp, boundary=boundary,
                       wall_loads=str(wall_loads).lower()) + grains
    text = text.replace("[dem]", f'integrator = "{integrator}"\n[dem]', 1)  # the last key of [sph]
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return simulation.prepare(str(path), out=str(tmp_path / f"run-{name}"))


def coupled(tmp_path, grains, **kw):
    return simulation.Run(*prepared(tmp_path, grains, **kw))


def sphere(density, z, radius=0.02, fixed=False):
    return f"""
[[grains]]
shape = "sphere"
radius = {radius}
density = {density}
node_count = 300
position = [0.06, 0.06, {z}]
fixed = {str(fixed).lower()}
"""


def box(size, density, position):
    return f"""
[[grains]]
shape = "box"
size = [{size[0]}, {size[1]}, {size[2]}]
density = {density}
node_count = 150
position = [{position[0]}, {position[1]}, {position[2]}]
"""


def test_momentum_of_fluid_and_grains_changes_only_by_gravity_and_walls(tmp_path):
    run = coupled(tmp_path, sphere(2000.0, 0.07) + sphere(1500.0, 0.03).replace("0.06, 0.06", "0.04, 0.08"),
                  wall_loads=True)  # the walls' reaction on the fluid enters the balance
    f, dem, st = run.fluid, run.solver, run.state
    g = np.asarray(f.model.gravity)
    walls = f.state.bound.body < 0

    def momentum():
        return f.model.fluid_mass * f.state.fluid_v.sum(axis=0) + (run.model.grain_mass[:, None] * st.v).sum(axis=0)

    m_total = f.model.fluid_mass * f.n_fluid + run.model.grain_mass.sum()
    p0 = momentum()
    impulse = np.zeros(3)
    for _ in range(60):
        dt = run.coupled.step()
        # corrector forces act over the whole step, on the fluid and (as loads) on the grains
        wall_on_fluid = -f.model.bound_mass * f.state.bound_acc[walls].sum(axis=0)
        wall_on_grains = dem.wall_force.sum(axis=0)  # last DEM sub-step; zero while not touching
        impulse += dt * (m_total * g + wall_on_fluid + wall_on_grains)
    dp_total = momentum() - p0
    scale = m_total * np.linalg.norm(g) * f.state.t
    np.testing.assert_allclose(dp_total, impulse, atol=1e-9 * scale)


@pytest.mark.slow
def test_denser_sphere_sinks_faster(tmp_path):
    depths = {}
    for rho in (2000.0, 3000.0):
        run = coupled(tmp_path, sphere(rho, 0.07), name=f"s{int(rho)}", t_end=0.12)
        z0 = run.state.x[0, 2]
        run.run()
        depths[rho] = z0 - run.state.x[0, 2]
    assert depths[3000.0] > depths[2000.0] > 0.0


DBC_GAP = pytest.mark.xfail(strict=True, reason=(
    "DBC keeps fluid 1.5 dp from boundary particles instead of 1 dp, so at coarse dp a grain "
    "displaces ~0.5 dp more on every side and feels too much buoyancy (docs/coupling.md)"))


BOUNDARIES = [pytest.param("dbc", marks=DBC_GAP), "mdbc"]


@pytest.mark.slow
@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_grain_of_fluid_density_stays_put(tmp_path, boundary):
    """A neutrally buoyant sphere in still water: its speed must stay a small fraction of the
    free-fall speed g·t it would reach without buoyancy."""
    run = coupled(tmp_path, sphere(1000.0, 0.05), name=f"neutral-{boundary}", t_end=0.2, boundary=boundary)
    run.run()
    v = abs(run.state.v[0, 2])
    assert v < 0.05 * 9.81 * 0.2, v


UNWETTED_CONTACT = pytest.mark.xfail(strict=True, reason=(
    "no fluid fits between the sphere and the floor where their gap is under ~dp: the floor pressure "
    "is missing on the patch where the gap is under 0.82 dp (0.61 dp at R = 2 dp, as here), measured "
    "at dp = 10, 5 and 2.5 mm; fluid load -0.43 N, Archimedes +0.33 N; 5 % needs R/dp ~ 120 in this "
    "tank (docs/validation/pressed_sphere/README.md)"))


@pytest.mark.slow
# DBC's gap is shown once, by the neutral sphere above; here only mDBC's own miss
@pytest.mark.parametrize("boundary", [pytest.param("mdbc", marks=UNWETTED_CONTACT)])
def test_pressed_grain_feels_weight_minus_buoyancy(tmp_path, boundary):
    """A sphere resting on the floor of still water: floor reaction = (m − ρ_f V) g within 5 %."""
    R, rho_s = 0.02, 3000.0
    run = coupled(tmp_path, sphere(rho_s, R + 2e-4), name=f"pressed-{boundary}", t_end=0.3, boundary=boundary)
    reactions = []
    while run.fluid.state.t < 0.3:
        run.coupled.step()
        if run.fluid.state.t > 0.15:
            reactions.append(run.solver.wall_force[0, 2])
    V = 4 / 3 * np.pi * R**3
    expect = (rho_s - 1000.0) * V * 9.81
    assert np.mean(reactions) == pytest.approx(expect, rel=0.05)


def floor_patch_force(gap, R, H, rho_f=1000.0, g=9.81):
    """Hydrostatic force (N) on the cap of a sphere of radius R touching the floor of water H deep,
    out to where the sphere is ``gap`` above the floor: ρ_f g ∫_0^r (H − z(s)) 2πs ds with
    z(s) = R − √(R² − s²), r² = 2R·gap − gap², which is
    ρ_f g π [r² (H − R) + (2/3) (R³ − (R − gap)³)]."""
    r2 = 2.0 * R * gap - gap * gap
    return rho_f * g * np.pi * (r2 * (H - R) + 2.0 / 3.0 * (R**3 - (R - gap) ** 3))


def unwetted_gap(missing, R, H):
    """The rim gap of the floor patch whose hydrostatic force is ``missing`` (N)."""
    from scipy.optimize import brentq

    return brentq(lambda gap: floor_patch_force(gap, R, H) - missing, 0.0, R)


@pytest.mark.slow
def test_grain_on_the_floor_misses_the_pressure_of_one_patch_at_any_depth(tmp_path):
    """What the pressed sphere misses, checked against hydrostatics: no fluid fits where the
    sphere is closer to the floor than about dp, so the sphere held touching the floor misses,
    against the same sphere held in mid-water, the floor pressure ρ_f g (H − z) on a patch
    around the contact. Everywhere else its pressure is hydrostatic, so the patch must be the
    same at every depth: the rim gaps solved from the deficits at H = 100 and 150 mm agree
    within 2 % (measured 0.6 %; 2 % of the gap is 2 % of the deficit, about 4 % of ρ_f g V).
    docs/validation/pressed_sphere/README.md has the study at dp = 10, 5 and 2.5 mm."""
    R = 0.02

    def load(z, depth):
        run = coupled(tmp_path, sphere(3000.0, z, fixed=True), name=f"on-floor-{z}-{depth}", t_end=0.1,
                      H=depth + 0.04, depth=depth, boundary="mdbc")
        loads = []
        while run.fluid.state.t < 0.1:
            run.coupled.step()
            if run.fluid.state.t > 0.05:
                loads.append(run.coupled.load_force[0, 2])
        return np.mean(loads)

    wetted = load(0.05, 0.1)
    gaps = [unwetted_gap(wetted - load(R, depth), R, depth) for depth in (0.1, 0.15)]
    assert 0.0 < gaps[0] < 0.01
    assert gaps[1] == pytest.approx(gaps[0], rel=0.02), gaps


def test_held_grain_feels_archimedes_and_its_weight_rests_on_the_contact(tmp_path):
    """A 40 mm cube of 3000 kg/m³ held fixed at mid-depth (lattice-aligned faces, so that its
    particles' volume is exactly its volume): the fluid load is ρ_f g V within 2 % (sampled
    every step over 0.05-0.1 s; the acoustic noise of the load is ±0.5 %); the net force a
    support must carry, m g − load, is then (m − ρ_f V) g."""
    a, rho_s = 0.04, 3000.0
    grain = box((a, a, a), rho_s, (0.06, 0.06, 0.05)) + "fixed = true\n"
    run = coupled(tmp_path, grain, name="held", t_end=0.1, boundary="mdbc")
    loads = []
    while run.fluid.state.t < 0.1:
        run.coupled.step()
        if run.fluid.state.t > 0.05:
            loads.append(run.coupled.load_force[0].copy())
    load = np.mean(loads, axis=0)
    V = a**3
    assert load[2] == pytest.approx(1000.0 * 9.81 * V, rel=0.02)
    assert np.hypot(load[0], load[1]) < 0.01 * load[2]
    assert rho_s * V * 9.81 - load[2] == pytest.approx((rho_s - 1000.0) * V * 9.81, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["symplectic", "verlet"])
@pytest.mark.parametrize("boundary", ["dbc"])  # mDBC: the floating-box case of tests/test_validate.py
def test_floating_box_draft(tmp_path, boundary, integrator):
    """A flat box (100 × 100 × 50 mm, stable upright) of density 600 floats at draft
    d = (ρs/ρf)·h = 30 mm: within 5 % of d. The level it is measured from is the one the water's
    pressure sees: L = z + P/(ρ0 g) averaged over the fluid ≥ 20 mm off the box between 20 and
    60 mm (the SPH free surface is diffuse: its top particle layer stands ~1.4 mm above that).
    Released 1 mm above its equilibrium, where its faces lie on the fluid lattice's half-planes."""
    h = 0.05
    run = coupled(tmp_path, box((0.1, 0.1, h), 600.0, (0.1, 0.1, 0.076)), name=f"float-{boundary}", t_end=0.6,
                  L=0.2, H=0.16, depth=0.08, dp=0.01, boundary=boundary, integrator=integrator)
    zs, levels = [], []
    f = run.fluid
    while f.state.t < 0.6:
        run.coupled.step()
        if f.state.t > 0.3:
            zs.append(run.state.x[0, 2])
            x = f.state.fluid_x
            far = np.any(np.abs(x[:, :2] - 0.1) > 0.07, axis=1) & (x[:, 2] > 0.02) & (x[:, 2] < 0.06)
            levels.append(np.mean(x[far, 2] + f.fluid_pressure()[far] / (1000.0 * 9.81)))
    draft = np.mean(levels) - (np.mean(zs) - h / 2)
    assert draft == pytest.approx(0.6 * h, rel=0.05), f"draft {draft * 1000:.2f} mm, level {np.mean(levels) * 1000:.2f} mm"


@pytest.mark.parametrize("integrator", ["symplectic", "verlet"])
def test_coupled_restart_is_bitwise(tmp_path, integrator):
    """Stopped after 40 steps and resumed, a run ends bitwise where one run straight through does
    (with Verlet: its n − 1 arrays are in the checkpoint, and the Euler steps fall on the same
    step numbers)."""
    from sphidem.run import checkpoint

    d1 = tmp_path / "run-straight"
    kw = dict(t_end=0.02, integrator=integrator)
    simulation.start(*prepared(tmp_path, sphere(2000.0, 0.07), name="straight", **kw))
    out = simulation.start(*prepared(tmp_path, sphere(2000.0, 0.07), name="split", **kw), max_steps=41)
    assert out["status"] == "interrupted"
    d2 = tmp_path / "run-split"
    assert simulation.resume(d2)["status"] == "completed"
    a_state, a = checkpoint.load(d1)
    b_state, b = checkpoint.load(d2)
    assert a["f_n_steps"] > 80  # past an Euler step of the resumed part
    for k in a:
        if k.startswith("f_") or k.startswith("fb_"):
            assert np.array_equal(a[k], b[k]), k
    for k in a_state.ARRAYS:
        assert np.array_equal(getattr(a_state, k), getattr(b_state, k)), k
    assert (d1 / "grains.csv").read_text() == (d2 / "grains.csv").read_text()


def test_covered_ghosts_of_a_box_on_the_floor(tmp_path):
    """sph.ghost_in_solid = "particle": the floor particles under a box resting on the floor
    mirror into the box and the box's bottom particles mirror into the floor; exactly those
    (and no particle far from the contact) interpolate at their own position."""
    box_grain = box((0.04, 0.04, 0.04), 2000.0, (0.06, 0.06, 0.0202))
    case, source, scene, run_dir = prepared(tmp_path, box_grain, name="covered", boundary="mdbc")
    case.sph.ghost_in_solid = "particle"
    run = simulation.Run(case, source, scene, run_dir)
    b, cov = run.fluid.state.bound, run.coupled.covered
    dp = 0.01
    wall = b.body < 0
    floor1 = wall & (np.abs(b.x[:, 2] + dp / 2) < 1e-9)  # first floor layer, ghost at z = +dp/2
    under = np.all(np.abs(b.x[:, :2] - 0.06) < 0.02 - 1e-9, axis=1)  # inside the box's footprint
    assert cov[floor1 & under].all() and (floor1 & under).sum() == 16
    assert not cov[floor1 & ~np.all(np.abs(b.x[:, :2] - 0.06) < 0.02 + dp, axis=1)].any()
    grain = b.body == 0
    bottom = grain & (b.x[:, 2] < 0.0202 - 0.02 + dp)
    inner = np.all(np.abs(b.x[:, :2] - 0.06) < 0.01, axis=1)
    assert cov[bottom & inner].all() and (bottom & inner).sum() == 4  # ghosts below the floor
    assert not cov[grain & ~bottom].any()  # the rest mirror into the water (edges: sideways)
    assert np.array_equal(b.ghost[cov], b.x[cov])
    assert not np.array_equal(b.ghost[~cov & grain], b.x[~cov & grain])
    # the default keeps every ghost where English et al. put it
    case2, source2, scene2, run_dir2 = prepared(tmp_path, box_grain, name="mirror", boundary="mdbc")
    run2 = simulation.Run(case2, source2, scene2, run_dir2)
    assert not run2.coupled.covered.any()
    for _ in range(5):
        run.coupled.step()
    assert np.isfinite(run.fluid.state.fluid_x).all() and run.coupled.covered.sum() >= 16


def test_fluid_and_grain_particles_continue_one_lattice(tmp_path):
    """mDBC default (clearance 0): every lattice site outside a sphere stays fluid, so that fluid
    and grain particles together fill the lattice without a hole; clearance 0.5 (the DBC
    default) empties the sites within dp/2 outside. With ``grain_lattice = "tank"`` a grain
    rotated and placed off the lattice still has its particles on the fluid's sites."""
    dp = 0.01
    lattice = {tuple(k) for k in np.round(np.stack(np.meshgrid(*[np.arange(12)] * 2, np.arange(10), indexing="ij"),
                                                  -1).reshape(-1, 3))}

    def sites(run):
        b = run.fluid.state.bound
        pts = np.concatenate([run.fluid.state.fluid_x, b.x[b.body == 0]])
        return pts, {tuple(k) for k in np.round(pts / dp - 0.5).astype(int)}

    run = coupled(tmp_path, sphere(3000.0, 0.05), name="lat0", boundary="mdbc")
    pts, occupied = sites(run)
    assert len(occupied) == len(pts)  # no site twice
    inside_tank = {s for s in lattice if s[2] < 10}
    assert inside_tank <= occupied  # no hole
    run = coupled(tmp_path, sphere(3000.0, 0.05), name="lat05", boundary="dbc")
    assert len(sites(run)[1]) < len(inside_tank)  # DBC: the sites within dp/2 outside stay empty

    tilted = box((0.04, 0.03, 0.02), 2000.0, (0.0613, 0.0577, 0.0521)) + "orientation = [0.9239, 0.0, 0.3827, 0.0]\n"
    text = TANK.format(name="tilt", t_end=0.1, L=0.12, H=0.14, depth=0.1, dp=dp, boundary="mdbc", wall_loads="false")
    text = text.replace('boundary = "mdbc"', 'boundary = "mdbc"\ngrain_lattice = "tank"') + tilted
    path = tmp_path / "tilt.toml"
    path.write_text(text)
    run = simulation.Run(*simulation.prepare(str(path), out=str(tmp_path / "run-tilt")))
    b = run.fluid.state.bound
    g = b.x[b.body == 0]
    assert len(g) > 0
    np.testing.assert_allclose(g / dp - 0.5, np.round(g / dp - 0.5), atol=1e-9)
