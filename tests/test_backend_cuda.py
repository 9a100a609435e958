"""The CUDA backend against the CPU backend.

The kernels run in numba's CUDA simulator (tests/conftest.py sets NUMBA_ENABLE_CUDASIM=1; no GPU
in CI): the same plain laws and per-particle bodies, compiled by the CUDA compiler's call graph,
must give the CPU's numbers. The simulator executes them as Python, so the tiny cases here take
seconds; whether numba-cuda can compile them for a real GPU is checked by compiling every kernel to
PTX (``test_every_kernel_compiles_to_ptx_for_hopper``).
"""

import importlib.util
import math
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

cuda = pytest.importorskip("numba.cuda", reason="numba-cuda is not installed")

from sphidem.backends import BackendUnavailable, require  # noqa: E402
from sphidem.backends.cpu import laws as cpu_laws  # noqa: E402
from sphidem.errors import InputError  # noqa: E402
from sphidem.physics import contact, eos, impermeability, kernel, levelset, mdbc, sph_pairs  # noqa: E402
from sphidem.sph import cases  # noqa: E402
from sphidem.sph.neighbours import CellGrid, build_cell_list  # noqa: E402
from sphidem.sph.system import FluidSystem  # noqa: E402

SIMULATED = bool(cuda.config.ENABLE_CUDASIM) if hasattr(cuda, "config") else True
pytestmark = pytest.mark.skipif(not cuda.is_available(), reason="no CUDA device and no simulator")


def test_laws_compiled_for_cuda_give_the_cpu_numbers():
    from sphidem.backends.cuda.compiler import gpu

    rng = np.random.default_rng(1)
    n = 16
    args = rng.uniform(0.1, 1.0, (n, 20))
    laws = [
        (kernel.wendland_wf_near, 4), (sph_pairs.momentum_pair, 15), (sph_pairs.diffusion_pair, 6),
        (sph_pairs.hydrostatic_density_series, 2), (eos.floored_pressure, 4), (mdbc.solve4, 20),
        (impermeability.two_surface_contact, 3), (contact.node_force, 15),
    ]
    dev = [gpu(f) for f, _ in laws]

    @cuda.jit
    def evaluate(a, out):
        i = cuda.grid(1)
        if i < a.shape[0]:
            w, fk = dev[0](a[i, 0], a[i, 1], a[i, 2], -a[i, 3])
            out[i, 0], out[i, 1] = w, fk
            s, lam = dev[1](a[i, 0], a[i, 1], a[i, 2], a[i, 3], a[i, 4], a[i, 5] - 0.5, a[i, 6], a[i, 7],
                            a[i, 8], a[i, 9], a[i, 10], a[i, 11], a[i, 12], a[i, 13], a[i, 14])
            out[i, 2], out[i, 3] = s, lam
            out[i, 4] = dev[2](a[i, 0], a[i, 1], a[i, 2], a[i, 3], a[i, 4], a[i, 5])
            out[i, 5] = dev[3](a[i, 0] - 0.5, 1000.0)
            out[i, 6] = dev[4](1000.0 * a[i, 0] + 500.0, 1000.0, 1e5, -1e3)
            det, x0, x1, x2, x3 = dev[5](a[i, 0] + 2.0, a[i, 1], a[i, 2], a[i, 3], a[i, 4], a[i, 5] + 2.0,
                                         a[i, 6], a[i, 7], a[i, 8], a[i, 9], a[i, 10] + 2.0, a[i, 11], a[i, 12],
                                         a[i, 13], a[i, 14], a[i, 15] + 2.0, a[i, 16], a[i, 17], a[i, 18],
                                         a[i, 19])
            out[i, 7], out[i, 8], out[i, 9] = det, x0, x3
            ca, cb = dev[6](a[i, 0] - 0.7, a[i, 1] - 0.8, -a[i, 2])
            out[i, 10], out[i, 11] = ca, cb
            r = dev[7](a[i, 0] * 1e-3, 0.0, 0.0, 1.0, a[i, 1], a[i, 2], -a[i, 3], a[i, 4], 0.0, 0.0, 1e4, 5.0,
                       9e3, 0.4, 1e-4)
            out[i, 12], out[i, 13], out[i, 14] = r[0], r[2], r[3]

    out = np.zeros((n, 15))
    evaluate[1, 32](args, out)
    cpu = [getattr(cpu_laws, f.__name__) for f, _ in laws]
    ref = np.zeros_like(out)
    for i, a in enumerate(args):
        ref[i, 0:2] = cpu[0](a[0], a[1], a[2], -a[3])
        ref[i, 2:4] = cpu[1](a[0], a[1], a[2], a[3], a[4], a[5] - 0.5, *a[6:15])
        ref[i, 4] = cpu[2](*a[:6])
        ref[i, 5] = cpu[3](a[0] - 0.5, 1000.0)
        ref[i, 6] = cpu[4](1000.0 * a[0] + 500.0, 1000.0, 1e5, -1e3)
        m = a[:16].copy()
        m[[0, 5, 10, 15]] += 2.0
        det, x0, x1, x2, x3 = cpu[5](*m, *a[16:20])
        ref[i, 7:10] = det, x0, x3
        ref[i, 10:12] = cpu[6](a[0] - 0.7, a[1] - 0.8, -a[2])
        r = cpu[7](a[0] * 1e-3, 0.0, 0.0, 1.0, a[1], a[2], -a[3], a[4], 0.0, 0.0, 1e4, 5.0, 9e3, 0.4, 1e-4)
        ref[i, 12:15] = r[0], r[2], r[3]
    # the same expressions; only contraction into fused multiply-adds may round differently
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-300)
    assert np.all(np.isfinite(ref)) and np.any(ref[:, 10] > 0)


def test_phi_grad_compiled_for_cuda_gives_the_cpu_numbers():
    from sphidem.backends.cuda.compiler import gpu

    phi_dev = gpu(levelset.phi_grad_flat)
    g = np.linspace(-1.0, 1.0, 9)
    grid = np.sqrt(g[:, None, None] ** 2 + g[None, :, None] ** 2 + g[None, None, :] ** 2) - 0.6
    flat = np.ascontiguousarray(-grid.ravel())
    pts = np.random.default_rng(2).uniform(-1.3, 1.3, (40, 3))

    @cuda.jit
    def evaluate(flat, pts, out):
        i = cuda.grid(1)
        if i < pts.shape[0]:
            v, gx, gy, gz = phi_dev(flat, 0, 9, 9, 9, -1.0, -1.0, -1.0, 4.0, pts[i, 0], pts[i, 1], pts[i, 2])
            out[i, 0], out[i, 1], out[i, 2], out[i, 3] = v, gx, gy, gz

    out = np.zeros((40, 4))
    evaluate[1, 64](flat, pts, out)
    ref = np.array([cpu_laws.phi_grad_flat(flat, 0, 9, 9, 9, -1.0, -1.0, -1.0, 4.0, *p) for p in pts])
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-15)


def test_the_device_cell_list_is_the_cpu_counting_sort():
    from sphidem.backends.cuda.cells import build_cell_list as device_cells

    rng = np.random.default_rng(3)
    grid = CellGrid.covering(np.zeros(3), np.array([0.3, 0.2, 0.25]), 0.1)
    x = rng.uniform(-0.05, 0.32, (300, 3))  # some outside the grid: clamped into its border cells
    x[:20] = x[20]  # particles sharing a position keep their index order
    start, order = build_cell_list(x, grid)
    d_start, d_order = device_cells(cuda.to_device(x), grid, cuda.to_device(grid.origin),
                                    cuda.to_device(grid.dims4))
    np.testing.assert_array_equal(d_start.copy_to_host(), start)
    np.testing.assert_array_equal(d_order.copy_to_host(), order)


def _tiny_tank(backend, boundary, precision="float64"):
    """12 fluid particles in a 3 × 2 × 4 cm tank with two wall layers (h = dp: the fewest
    boundary particles, so that the simulator takes seconds), moving, one behind the floor.
    ``boundary`` "mdbc, predictor only": mDBC with ``mdbc_corrector = False``; "…, verlet": the
    Verlet step."""
    p = replace(cases._params(0.01, {}), boundary=boundary.split(",")[0], hdp=1.0, precision=precision,
                mdbc_corrector="predictor only" not in boundary,
                integrator="verlet" if "verlet" in boundary else "symplectic")
    size = np.array([0.03, 0.02, 0.04])
    fluid = cases.fill_block((0, 0, 0), (0.02, 0.02, 0.03), 0.01)
    walls = cases.tank_walls(size, 0.01, cases.wall_layers(0.01, 0.01))
    v = np.random.default_rng(4).normal(0.0, 0.3, fluid.shape)
    fluid[0, 2] = -0.0004  # behind the floor: the tank's planes put it back
    v[0, 2] = -0.5
    return FluidSystem.build(p, fluid, walls, np.full(3, -0.03), size + 0.03, fluid_v=v, tank_size=size,
                             backend=backend)


@pytest.mark.parametrize("boundary", ["dbc", "mdbc", "mdbc, predictor only", "dbc, verlet", "mdbc, verlet"])
def test_steps_on_the_device_equal_the_cpu(boundary):
    """Two steps (with Verlet an Euler step and a leapfrog one), the same on both backends."""

    a = _tiny_tank("cpu", boundary)
    b = _tiny_tank("cuda", boundary)
    for _ in range(2):
        da, db = a.step(), b.step()
        assert db == pytest.approx(da, rel=1e-13)
    fa, fb = np.argsort(a.state.fluid_id), np.argsort(b.state.fluid_id)
    ba, bb = np.argsort(a.state.bound_id), np.argsort(b.state.bound_id)
    np.testing.assert_array_equal(a.state.fluid_id[fa], b.state.fluid_id[fb])
    np.testing.assert_allclose(b.state.fluid_x[fb], a.state.fluid_x[fa], rtol=0, atol=1e-16)
    vmax = np.abs(a.state.fluid_v).max()
    np.testing.assert_allclose(b.state.fluid_v[fb], a.state.fluid_v[fa], rtol=0, atol=1e-12 * vmax)
    np.testing.assert_allclose(b.state.fluid_rho[fb], a.state.fluid_rho[fa], rtol=1e-13)
    np.testing.assert_allclose(b.state.bound_rho[bb], a.state.bound_rho[ba], rtol=1e-13)
    np.testing.assert_allclose(b.state.fluid_v_prev[fb], a.state.fluid_v_prev[fa], rtol=0, atol=1e-12 * vmax)
    np.testing.assert_allclose(b.state.fluid_rho_prev[fb], a.state.fluid_rho_prev[fa], rtol=1e-13)
    np.testing.assert_allclose(b.state.bound_rho_prev[bb], a.state.bound_rho_prev[ba], rtol=1e-13)
    assert a.state.penetration["wall_corrections"] >= 1  # the particle behind the floor was put back
    for k, v in a.state.penetration.items():
        assert b.state.penetration[k] == pytest.approx(v, rel=1e-12, abs=1e-18), k
    assert b.state.t == pytest.approx(a.state.t, rel=1e-13)


def test_a_restored_checkpoint_and_an_exclusion_on_the_device_equal_the_cpu():
    """The state's host-side operations: a checkpoint of a system after one step restored into a
    freshly built one (the backend's ``load``), a particle excluded, one more step; on each backend
    the same as the system that went on without the checkpoint, and the two backends alike."""
    from sphidem.run import checkpoint

    restored = {}
    for backend in ("cpu", "cuda"):
        s = _tiny_tank(backend, "dbc")
        s.step()
        saved = {k: np.array(v) for k, v in checkpoint.fluid_arrays(s).items()}
        r = _tiny_tank(backend, "dbc")
        checkpoint.restore_fluid(r, saved)
        for sys_ in (s, r):
            assert sys_.exclude_fluid(sys_.state.fluid_id == 4).tolist() == [4]
            sys_.step()
        assert r.state.n_steps == 2 and r.n_fluid == 11 and r.state.n_excluded == 1
        for name in ("fluid_x", "fluid_v", "fluid_rho", "fluid_id", "bound_rho"):
            np.testing.assert_array_equal(getattr(r.state, name), getattr(s.state, name), err_msg=name)
        restored[backend] = r
    a, b = restored["cpu"].state, restored["cuda"].state
    fa, fb = np.argsort(a.fluid_id), np.argsort(b.fluid_id)
    np.testing.assert_array_equal(a.fluid_id[fa], b.fluid_id[fb])
    np.testing.assert_allclose(b.fluid_x[fb], a.fluid_x[fa], rtol=0, atol=1e-16)
    np.testing.assert_allclose(b.fluid_v[fb], a.fluid_v[fa], rtol=0, atol=1e-12 * np.abs(a.fluid_v).max())
    np.testing.assert_allclose(b.fluid_rho[fb], a.fluid_rho[fa], rtol=1e-13)


def test_mixed_precision_steps_on_the_device_equal_the_cpu_to_float32():
    """run.precision = "mixed" on both backends: the same float32 pair terms (to a few u =
    2⁻²⁴ ≈ 6e-8: the simulator runs them as NumPy float32, whose sqrt and division round as the
    CPU's but may be evaluated through float64), against the float64 run that they must differ
    from by more than round-off of float64."""

    a = _tiny_tank("cpu", "dbc", "mixed")
    b = _tiny_tank("cuda", "dbc", "mixed")
    ref = _tiny_tank("cpu", "dbc")
    for _ in range(2):
        a.step(), b.step(), ref.step()
    fa, fb, fr = np.argsort(a.state.fluid_id), np.argsort(b.state.fluid_id), np.argsort(ref.state.fluid_id)
    vmax = np.abs(a.state.fluid_v).max()
    np.testing.assert_allclose(b.state.fluid_v[fb], a.state.fluid_v[fa], rtol=0, atol=1e-6 * vmax)
    # the densities move by ~10 kg/m³ in these two steps: 1e-6 of that
    np.testing.assert_allclose(b.state.fluid_rho[fb], a.state.fluid_rho[fa], rtol=0, atol=1e-5)
    assert np.abs(a.state.fluid_v[fa] - ref.state.fluid_v[fr]).max() > 1e-12 * vmax


def test_the_device_guard_names_a_non_finite_particle():
    from sphidem.sph.system import FluidInstabilityError

    b = _tiny_tank("cuda", "dbc")
    v = b.state.fluid_v.copy()
    v[5, 1] = math.nan
    b.state.fluid_v = v  # a host assignment goes to the device
    with pytest.raises(FluidInstabilityError, match=r"ids \[5\]"):
        b.check_finite()


def test_backend_choices_fail_with_one_line_naming_the_field(monkeypatch):
    import sphidem.backends as backends

    with pytest.raises(InputError, match=r"run: backend: must be one of \('cpu', 'cuda'\), got 'gpu'"):
        require("gpu")
    monkeypatch.setattr(backends, "cuda_missing", lambda: "numba-cuda found no CUDA GPU and driver")
    with pytest.raises(BackendUnavailable) as exc:
        require("cuda")
    assert str(exc.value) == "run: backend: 'cuda' cannot run here: numba-cuda found no CUDA GPU and driver"
    assert "\n" not in str(exc.value)


def test_what_cuda_cannot_do_yet_stops_at_set_up_with_the_field(tmp_path):
    from sphidem.run import simulation

    case_file = tmp_path / "grain.toml"
    case_file.write_text(GRAIN_CASE)
    c, source, scene, run_dir = simulation.prepare(str(case_file), ['run.backend="cuda"',
                                                                    'sph.ghost_in_solid="particle"'],
                                                   out=str(tmp_path / "run"))
    with pytest.raises(InputError, match=r"run: backend: 'cuda' has no sph.ghost_in_solid = \"particle\""):
        simulation.Run(c, source, scene, run_dir)


@pytest.mark.skipif(importlib.util.find_spec("nvidia.cuda_nvrtc") is None
                    or importlib.util.find_spec("nvidia.cuda_nvcc") is None,
                    reason="NVVM/NVRTC wheels (nvidia-cuda-nvcc-cu12, nvidia-cuda-nvrtc-cu12) not installed")
def test_every_kernel_compiles_to_ptx_for_hopper():
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="0")
    r = subprocess.run([sys.executable, "-m", "sphidem.backends.cuda.ptx_check", "--cc", "9.0"], env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    lines = [ln for ln in r.stdout.splitlines() if "characters of PTX" in ln]
    assert len(lines) >= 19 and any(ln.startswith("kernels.fluid_pass") for ln in lines)
    # run.precision = "mixed": the pair passes' arithmetic is float32 on the device; float64 has none
    counts = {ln.split()[0]: (int(ln.split()[-6]), int(ln.split()[-3])) for ln in lines}
    for name in ("fluid_pass", "boundary_pass", "dbc_rates"):
        assert counts[f"kernels.{name}"][0] == 0, (name, counts[f"kernels.{name}"])
        f32, f64 = counts[f"kernels.{name}_mixed"]
        assert f32 > 40 and f64 < counts[f"kernels.{name}"][1], (name, f32, f64)


def test_asking_for_cuda_without_a_gpu_is_one_line_and_exit_2(tmp_path):
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="0")
    probe = subprocess.run([sys.executable, "-c", "from numba import cuda; print(cuda.is_available())"],
                           env=env, capture_output=True, text=True)
    if probe.stdout.strip() == "True":
        pytest.skip("a real GPU is here")
    r = subprocess.run([sys.executable, "-m", "sphidem", "run", "dam-break", "--backend", "cuda", "--out",
                        str(tmp_path / "run")], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 2, r.stderr
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and "backend: 'cuda' cannot run here" in err[0], r.stderr
    assert "Traceback" not in r.stderr


def test_the_device_exclusion_test_flags_what_the_cpu_flags():

    systems = [_tiny_tank(backend, "dbc") for backend in ("cpu", "cuda")]
    masks = []
    for s in systems:
        assert s.outliers(np.array([0.03, 0.02, 0.04]), True, 0.005, 700.0, 1300.0) == (None, None)
        x, rho = s.state.fluid_x.copy(), s.state.fluid_rho.copy()
        x[3, 0] = 0.0371  # 7.1 mm behind the wall x = 0.03
        rho[7] = 650.0
        s.state.fluid_x, s.state.fluid_rho = x, rho
        masks.append(s.outliers(np.array([0.03, 0.02, 0.04]), True, 0.005, 700.0, 1300.0))
    for (out_a, dense_a), (out_b, dense_b) in [masks]:
        np.testing.assert_array_equal(out_a, out_b)
        np.testing.assert_array_equal(dense_a, dense_b)
    assert np.flatnonzero(masks[0][0]).tolist() == [3] and np.flatnonzero(masks[0][1]).tolist() == [7]


TINY_CASE = """
[case]
name = "tiny"
t_end = 0.0006

[output]
every = 0.0003

[domain]
size = [0.03, 0.02, 0.04]

[fluid]
density = 1000.0
dp = 0.01
blocks = [{ min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.03] }]

[sph]
boundary = "mdbc"
hdp = 1.0

[probes]
pressure = [{ name = "bottom", point = [0.01, 0.01, 0.005] }]
"""


def test_a_run_on_the_device_writes_what_a_cpu_run_writes(tmp_path):
    from sphidem.run import simulation

    case_file = tmp_path / "tiny.toml"
    case_file.write_text(TINY_CASE)
    summaries, probes = [], []
    for backend in ("cpu", "cuda"):
        c, source, scene, run_dir = simulation.prepare(str(case_file), [f'run.backend="{backend}"'],
                                                       out=str(tmp_path / backend))
        s = simulation.start(c, source, scene, run_dir)
        assert s["status"] == "completed", s
        summaries.append(s)
        probes.append(np.genfromtxt(run_dir / "probes.csv", delimiter=",", names=True))
        for name in ("final.png", "energy.csv", "checkpoint.npz", "fluid.pvd"):
            assert (run_dir / name).exists(), (backend, name)
    cpu, gpu = summaries
    assert gpu["steps"] == cpu["steps"]
    assert gpu["fluid_kinetic_energy"] == pytest.approx(cpu["fluid_kinetic_energy"], rel=1e-10)
    # probes.csv holds 9 significant digits
    np.testing.assert_allclose(probes[1]["p_bottom"], probes[0]["p_bottom"], rtol=2e-9)
    assert len(probes[0]["p_bottom"]) >= 3


GRAIN_CASE = """
[case]
name = "tiny-grain"
t_end = 0.0004

[output]
every = 0.0002

[domain]
size = [0.06, 0.03, 0.05]

[fluid]
density = 1000.0
dp = 0.01
blocks = [{ min = [0.0, 0.0, 0.0], max = [0.03, 0.03, 0.03] }]

[sph]
boundary = "mdbc"
hdp = 1.0

[dem]
kn = 1.0e4
kt = 9.0e3

[[grains]]
shape = "sphere"
radius = 0.011
density = 1500.0
node_count = 200
position = [0.036, 0.015, 0.0125]
velocity = [-5.0, 0.0, -0.2]
angular_velocity = [0.0, 5.0, 0.0]
"""


SECOND_GRAIN = """
[[grains]]
shape = "sphere"
radius = 0.011
density = 1500.0
node_count = 200
position = [0.036, 0.015, 0.0342]
velocity = [-5.0, 0.0, -0.2]
"""


@pytest.mark.parametrize("grains, integrator", [(1, "symplectic"), (2, "symplectic"), (1, "verlet")])
def test_a_coupled_run_on_the_device_equals_the_cpu(tmp_path, grains, integrator):
    # a sphere thrown at the water column (and a second one on it, pressed 0.3 mm into it), boundary
    # particles placed on the device, the fluid load and the impermeability correction reduced
    # there per grain, the DEM sub-steps on the device (200 nodes a sphere: the simulator runs
    # each grain's and pair's thread as Python)
    from sphidem.run import simulation

    case_file = tmp_path / "grain.toml"
    case_file.write_text(GRAIN_CASE + (SECOND_GRAIN if grains == 2 else ""))
    runs = []
    for backend in ("cpu", "cuda"):
        c, source, scene, run_dir = simulation.prepare(
            str(case_file), [f'run.backend="{backend}"', f'sph.integrator="{integrator}"'], out=str(tmp_path / backend))
        run = simulation.Run(c, source, scene, run_dir)
        s = run.run()
        assert s["status"] == "completed", s
        runs.append(run)
    a, b = runs
    assert b.steps == a.steps
    for name in ("x", "v", "omega", "q"):
        np.testing.assert_allclose(getattr(b.state, name), getattr(a.state, name), rtol=1e-10, atol=1e-14)
    fa, fb = np.argsort(a.fluid.state.fluid_id), np.argsort(b.fluid.state.fluid_id)
    np.testing.assert_allclose(b.fluid.state.fluid_x[fb], a.fluid.state.fluid_x[fa], rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.fluid.state.fluid_v[fb], a.fluid.state.fluid_v[fa], rtol=0,
                               atol=1e-10 * np.abs(a.fluid.state.fluid_v).max())
    ba, bb = np.argsort(a.fluid.state.bound_id), np.argsort(b.fluid.state.bound_id)
    np.testing.assert_allclose(b.fluid.state.bound.x[bb], a.fluid.state.bound.x[ba], rtol=0, atol=1e-15)
    load_a, load_b = a.coupled.fluid_loads(), b.coupled.fluid_loads()
    for u, w in zip(load_a, load_b):
        np.testing.assert_allclose(w, u, rtol=1e-9, atol=1e-12 * np.abs(u).max())
    assert np.all(np.abs(load_a[0]).max(axis=1) > 0)  # the water acts on every grain
    assert a.fluid.state.penetration["grain_corrections"] >= 1  # and a particle was put out of one
    if grains == 2:
        assert a.solver.report.contact_nodes > 0 or a.solver.report.max_overlap > 0  # they touch
    for k, v in a.fluid.state.penetration.items():
        assert b.fluid.state.penetration[k] == pytest.approx(v, rel=1e-9, abs=1e-15), k


@pytest.mark.parametrize("damping", ["none", "local"])
def test_dem_steps_on_the_device_equal_the_cpu(damping):
    """Two grains (a sphere and a box) pressed together and onto the floor, sliding and spinning:
    pair and wall contacts with tangential springs, gravity, an external load and (for settling)
    Cundall damping, 12 steps in two advances. Poses, velocities, loads and every spring agree
    with the CPU's to 1e-10 relative (the kernels sum in the CPU's order; the rotation matrices
    are formed by another expression, ±1 ulp)."""
    from sphidem.backends.cuda.dem import CudaDemSolver, CudaDemState
    from sphidem.dem import DemParameters, DemSolver, build_model, initial_state
    from sphidem.grains import shapes

    ball = shapes.sphere(0.01, density=2500.0, resolution=12, node_count=60)
    brick = shapes.box((0.016, 0.012, 0.01), density=2500.0, resolution=12, node_count=60)
    params = DemParameters(kn=2e3, kt=1.8e3, friction=0.4, restitution=0.5, damping=damping,
                           damping_coefficient=0.3 if damping == "local" else 0.0)
    walls = (np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.0]]))
    model = build_model([ball, brick], [0, 1], params, walls=walls)
    x = [[0.0, 0.0, 0.0099], [0.0175, 0.001, 0.0049]]
    q = [[1, 0, 0, 0], [0.995, 0.0, 0.0, 0.0998]]
    args = dict(x=x, q=q, v=[[0.05, 0.01, -0.02], [-0.03, 0.0, 0.0]], omega=[[0.0, 3.0, 1.0], [0.0, 0.0, -2.0]])
    ext_f = np.array([[0.0, 0.0, -1e-3], [1e-3, 0.0, 0.0]])
    ext_t = np.array([[0.0, 1e-6, 0.0], [0.0, 0.0, 0.0]])
    cpu, a = DemSolver(model), initial_state(model, **args)
    dev, b = CudaDemSolver(model), CudaDemState.of(initial_state(model, **args))
    h = cpu.dt
    for n in (5, 7):
        cpu.advance(a, h, n, ext_f, ext_t)
        dev.advance(b, h, n, ext_f, ext_t)
    assert cpu.report.contact_nodes > 0 and a.pairs.shape[0] == 1  # the pair and the floor touch
    assert dev.report.contact_nodes == cpu.report.contact_nodes
    for name in ("x", "q", "v", "L", "omega"):
        ref, got = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max(), err_msg=name)
    for name in ("force", "torque", "wall_overlap"):
        ref, got = getattr(cpu, name), getattr(dev, name)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max(), err_msg=name)
    np.testing.assert_array_equal(b.pairs, a.pairs)
    for name in ("hist_ft", "wall_ft"):
        ref, got = getattr(a, name), getattr(b, name)
        assert np.abs(ref).max() > 0, name
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max(), err_msg=name)
    before = {k: getattr(b, k).copy() for k in ("x", "L", "hist_ft", "wall_ft")}
    saved = b.copy()  # the coupling's save and restore, on the device
    dev.advance(b, h, 2, ext_f, ext_t)
    assert not np.array_equal(b.wall_ft, before["wall_ft"])
    b.restore(saved)
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(b, k), v, err_msg=k)


def test_dem_on_the_device_redoes_an_advance_whose_candidates_missed_a_contact():
    """Two spheres at rest 2 mm apart (more than the resting skin, 5 % of R = 0.5 mm), driven
    together by external loads within one advance: the pair was no candidate at its start, so
    the advance is redone with a wider skin, and the contact is the CPU's (which finds the
    pairs at every step)."""
    from sphidem.backends.cuda.dem import CudaDemSolver, CudaDemState
    from sphidem.dem import DemParameters, DemSolver, build_model, initial_state

    from sphidem.grains import shapes

    ball = shapes.sphere(0.01, density=2500.0, resolution=12, node_count=60)
    model = build_model([ball], [0, 0], DemParameters(kn=2e3, kt=1.8e3, gravity=(0.0, 0.0, 0.0)))
    x = [[0.0, 0.0, 0.05], [0.022, 0.0, 0.05]]
    push = 3.0 * model.grain_mass[0]  # 3 m/s² each: 2 mm closed in ~26 ms
    ext = np.array([[push, 0.0, 0.0], [-push, 0.0, 0.0]])
    cpu, a = DemSolver(model), initial_state(model, x)
    dev, b = CudaDemSolver(model), CudaDemState.of(initial_state(model, x))
    n = int(np.ceil(0.03 / cpu.dt))
    cpu.advance(a, cpu.dt, n, ext)
    dev.advance(b, cpu.dt, n, ext)
    assert dev.retries >= 1 and cpu.report.contact_nodes > 0
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-10 * np.abs(a.x).max())
    np.testing.assert_allclose(b.v, a.v, rtol=0, atol=1e-10 * np.abs(a.v).max())
    assert not b.hist_ft.flags.writeable  # a host copy: assign to change the device's


def test_running_a_case_imports_no_gpu_code_and_no_file_readers():
    # a CPU install stays as it is: the CUDA backend, meshes, NRRD and the image readers load
    # only when a command needs them
    code = ("import sys; from sphidem.run import simulation; import sphidem.cli; "
            "print([m for m in ('sphidem.backends.cuda', 'numba_cuda.numba.cuda.cudadrv', 'trimesh', 'nrrd', "
            "'meshio', 'skimage', 'tifffile', 'dask') if m in sys.modules])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_water_in_the_lens_under_a_cube_leaves_it_on_the_device_as_on_the_cpu(tmp_path):
    # the impermeability correction's march along a slab lens (a 60 mm cube pressed 20 µm into
    # the floor, a dozen particles in the lens under it; tests/test_impermeability.py has the
    # physics): positions, velocities and the counters as on the CPU
    from test_coupling import TANK, box

    from sphidem.run import simulation

    a, delta, dp = 0.06, 2e-5, 0.0125
    case_file = tmp_path / "lens.toml"
    case_file.write_text(TANK.format(name="lens", t_end=0.1, L=0.1, H=0.08, depth=0.025, dp=dp, boundary="mdbc",
                                     wall_loads="false") + box((a, a, a), 1500.0, (0.05, 0.05, a / 2 - delta)))
    rng = np.random.default_rng(3)
    p = np.column_stack([0.05 + rng.uniform(-0.028, 0.028, 12), 0.05 + rng.uniform(-0.028, 0.028, 12),
                         rng.uniform(-delta, -1e-6, 12)])
    out = {}
    for backend in ("cpu", "cuda"):
        c, source, scene, run_dir = simulation.prepare(str(case_file), [f'run.backend="{backend}"'],
                                                       out=str(tmp_path / backend))
        run = simulation.Run(c, source, scene, run_dir)
        f, st = run.fluid, run.state
        st.v[0] = 0.0
        st.omega[0] = 0.0
        x, v = f.state.fluid_x.copy(), f.state.fluid_v.copy()
        x[:12], v[:12] = p, [0.0, 0.0, -0.1]
        f.state.fluid_x, f.state.fluid_v = x, v
        run.coupled.impermeable_solids()
        out[backend] = (f.state.fluid_x.copy(), f.state.fluid_v.copy(), dict(f.state.penetration))
    (xa, va, ca), (xb, vb, cb) = out["cpu"], out["cuda"]
    assert ca["lens_moves"] >= 6 and (xa[:12, 2] >= 0).all()
    np.testing.assert_allclose(xb, xa, rtol=0, atol=1e-15)
    np.testing.assert_allclose(vb, va, rtol=0, atol=1e-14)
    for k, v in ca.items():
        assert cb[k] == pytest.approx(v, rel=1e-12, abs=1e-18), k
