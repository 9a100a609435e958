"""Outputs (VTK, .pvd, CSV, summary.json), the NaN guard and input validation."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from sphidem.errors import InputError
from sphidem.sph import FluidInstabilityError, FluidParameters, build_case, run_fluid_case
from sphidem.sph.vtk_output import read_vtp, write_vtp


def test_vtp_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    x = rng.normal(size=(17, 3))
    v = rng.normal(size=(17, 3))
    p = rng.normal(size=17)
    path = tmp_path / "a.vtp"
    write_vtp(path, x, {"velocity": v, "pressure": p})
    root = ET.parse(path).getroot()
    assert root.get("type") == "PolyData"
    pts, data = read_vtp(path)
    np.testing.assert_array_equal(pts, x)
    np.testing.assert_array_equal(data["velocity"], v)
    np.testing.assert_array_equal(data["pressure"], p)


def test_run_writes_outputs(tmp_path, one_thread):
    case = run_fluid_case("dam-break", 0.05, 0.004, str(tmp_path), vtk_dt=0.002, probe_dt=0.001)
    s = case.system
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["n_fluid"] == s.n_fluid == 12 * 3 * 6
    assert summary["steps"] == s.state.n_steps > 0
    assert summary["particle_steps_per_s"] > 0
    pvd = ET.parse(tmp_path / "fluid.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    assert len(files) >= 2 and all((tmp_path / f).exists() for f in files)
    pts, data = read_vtp(tmp_path / files[0])
    assert pts.shape == (s.n_fluid, 3) and {"velocity", "pressure", "density"} <= set(data)
    rows = (tmp_path / "probes.csv").read_text().splitlines()
    assert rows[0].split(",") == ["t", "p_sensor1", "p_sensor2", "p_sensor3", "p_sensor4",
                                  "level_H1", "level_H2", "level_H3", "level_H4"]
    first = [float(v) for v in rows[1].split(",")]
    # at t = 0 the gauge at x = 0.3 m sees the 0.3 m column, the others a dry floor
    assert first[5] == pytest.approx(0.3, abs=0.05) and first[6] == 0.0
    assert (tmp_path / "diagnostics.csv").exists()


def test_nan_guard_names_step_time_and_particles(one_thread):
    case = build_case("hydrostatic", 0.02)
    s = case.system
    s.step()
    s.state.fluid_v[5, 0] = np.nan
    bad_id = int(s.state.fluid_id[5])
    with pytest.raises(FluidInstabilityError) as e:
        s.step()
    assert e.value.step == 2 and bad_id in e.value.particle_ids
    assert "step 2" in str(e.value) and str(bad_id) in str(e.value)


def test_bad_input_raises_input_error():
    with pytest.raises(InputError, match="boundary"):
        FluidParameters(dp=0.01, boundary="ghost").validate()
    with pytest.raises(InputError, match="dp"):
        FluidParameters(dp=-1.0).validate()
    with pytest.raises(InputError, match="unknown case"):
        build_case("tsunami", 0.01)
    with pytest.raises(InputError, match="unknown parameter"):
        build_case("hydrostatic", 0.02, viscosity=3)


def test_serial_flag_reaches_the_fluid_kernels(tmp_path):
    """`sphidem run --serial` (Run(parallel=False)) runs the fluid's kernels on one thread."""
    import numba

    from sphidem.run import simulation

    case, source, scene, run_dir = simulation.prepare("hydrostatic", dp=0.02, out=str(tmp_path / "h"))
    assert case.run.parallel and scene.fluid.backend.parallel
    run = simulation.Run(case, source, scene, run_dir, parallel=False)
    assert not run.fluid.backend.parallel
    seen = []
    kernel = run.fluid.backend._fluid_pass
    run.fluid.backend._fluid_pass = lambda *a: (seen.append(numba.get_num_threads()), kernel(*a))
    run.fluid.step()
    assert seen == [1, 1]
