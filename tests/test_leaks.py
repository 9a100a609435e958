"""The leak diagnostic (output.leaks): fluid inside grains by the level set, behind walls, and
the guard's exclusions by reason, against positions whose answer is known."""

import csv

import numpy as np

from sphidem.run import simulation
from sphidem.run.guards import check_fluid
from sphidem.run.leaks import COLUMNS, behind_walls, inside_grains

from test_coupling import prepared, sphere


def test_inside_a_sphere_by_its_level_set(tmp_path):
    case, source, scene, run_dir = prepared(tmp_path, sphere(1500.0, 0.06, radius=0.02))
    c = scene.state.x[0]
    # on a ray: 5 and 15 mm from the centre inside, 25 and 35 mm outside (R = 20 mm)
    d = np.array([0.005, 0.015, 0.025, 0.035])
    x = c + d[:, None] * np.array([0.6, 0.0, 0.8])
    inside, depth = inside_grains(x, scene.model, scene.state)
    assert inside.tolist() == [True, True, False, False]
    # φ is the signed distance to the surface: R − r inside, to the level set's accuracy
    # (a fraction of its grid spacing, ~1 mm here)
    np.testing.assert_allclose(depth[:2], 0.02 - d[:2], atol=1.5e-3)
    assert np.all(depth[2:] == 0.0)


def test_behind_walls():
    size = (0.5, 0.1, 0.2)
    x = np.array([[0.1, 0.05, 0.1], [-0.003, 0.05, 0.1], [0.1, 0.104, 0.1], [0.1, 0.05, 0.25],
                  [0.1, 0.05, -0.001]])
    m, d = behind_walls(x, size, open_top=True)
    assert m.tolist() == [False, True, True, False, True]
    np.testing.assert_allclose(d, [0.0, 0.003, 0.004, 0.0, 0.001], atol=1e-12)
    m, d = behind_walls(x, size, open_top=False)
    assert m[3] and abs(d[3] - 0.05) < 1e-12
    # splashed over a side wall's top: out through the open top, not behind the wall
    over = np.array([[0.52, 0.05, 0.25]])
    assert not behind_walls(over, size, open_top=True)[0][0] and behind_walls(over, size, open_top=False)[0][0]


def test_guard_counts_exclusions_by_reason(tmp_path):
    case, source, scene, run_dir = prepared(tmp_path, "", name="reasons")
    run = simulation.Run(case, source, scene, run_dir)
    f = run.fluid
    n0 = f.n_fluid
    case.run.max_fluid_out_fraction = 1.0
    f.state.fluid_x[0] = [0.06, 0.06, float(f.model.domain_hi[2]) + 0.01]   # above the domain, over the open top
    f.state.fluid_x[1] = [-0.02, 0.06, 0.05]                          # 20 mm behind the wall x = 0
    f.state.fluid_rho[2] = 1.5 * f.params.rho0                        # out of the density range
    check_fluid(f, case)
    assert f.state.excluded_by == {"top": 1, "wall": 1, "density": 1}
    assert f.n_fluid == n0 - 3 and f.state.n_excluded == 3


def test_run_writes_the_leak_table(tmp_path):
    case, source, scene, run_dir = prepared(tmp_path, sphere(1500.0, 0.06), name="leaky", t_end=0.02)
    case.output.leaks = True
    run = simulation.Run(case, source, scene, run_dir)
    n0 = run.fluid.n_fluid
    run.run()
    rows = list(csv.DictReader(open(run_dir / "leaks.csv")))
    assert tuple(rows[0]) == COLUMNS
    assert [float(r["t"]) for r in rows] == [float(r["t"]) for r in csv.DictReader(open(run_dir / "energy.csv"))]
    for r in rows:
        excluded = int(r["excluded_top"]) + int(r["excluded_wall"]) + int(r["excluded_density"])
        assert int(r["fluid"]) + excluded == n0
    # the initial state holds no water inside the grain (the fill removes those sites)
    assert int(rows[0]["inside_grain"]) == 0 and int(rows[0]["behind_wall"]) == 0


def test_a_lone_droplet_under_the_density_limit_returns_to_rho0_and_one_in_the_water_is_excluded(tmp_path):
    """A particle under 0.7 ρ0 with no fluid within 2h is a droplet in air (p = 0): kept at ρ0 and
    counted; one under the limit with water round it is excluded, as before; with
    run.lone_droplets = "exclude" both go, as in DualSPHysics."""
    for mode in ("rho0", "exclude"):
        (tmp_path / mode).mkdir()
        case, source, scene, run_dir = prepared(tmp_path / mode, "", name="droplets", depth=0.06)
        case.run.lone_droplets = mode
        case.run.max_fluid_out_fraction = 1.0
        run = simulation.Run(case, source, scene, run_dir)
        f = run.fluid
        n0, rho0, h = f.n_fluid, f.params.rho0, f.model.h
        x = f.state.fluid_x
        top = x[:, 2].max()
        # particle 0 lifted 2.5h above the water's top: nothing within 2h of it
        lone_id = int(f.state.fluid_id[0])
        x[0] = [x[0, 0], x[0, 1], top + 2.5 * h]
        wet = int(np.argmin(np.abs(x[:, 2] - 0.5 * top) + np.abs(x[:, 0] - x[:, 0].mean())))
        wet_id = int(f.state.fluid_id[wet])
        f.state.fluid_rho[[0, wet]] = 0.65 * rho0
        check_fluid(f, case)
        ids = f.state.fluid_id.tolist()
        assert wet_id not in ids and f.state.excluded_by["density"] == (1 if mode == "rho0" else 2)
        if mode == "rho0":
            assert lone_id in ids and f.state.droplets == 1 and f.n_fluid == n0 - 1
            assert f.state.fluid_rho[ids.index(lone_id)] == rho0
        else:
            assert lone_id not in ids and f.state.droplets == 0 and f.n_fluid == n0 - 2
