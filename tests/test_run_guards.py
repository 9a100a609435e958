"""Stability guards of fluid runs, each provoked on purpose: the run stops with a message
naming step, time, quantity and particles, keeps what it wrote, and saves its state at the
failure (unstable.npz) beside the last good checkpoint, which stays the one to resume from."""

import numpy as np

from sphidem.run import simulation

CASE = ["case.t_end=0.05", "output.every=0.01"]


def start_with(tmp_path, name, corrupt, at=5, sets=()):
    case, source, scene, run_dir = simulation.prepare("hydrostatic", CASE + list(sets), out=str(tmp_path / name))
    calls = []

    def progress(t, t_end, rate):
        calls.append(t)
        if len(calls) == at:
            corrupt(scene.fluid)

    summary = simulation.start(case, source, scene, run_dir, progress=progress)
    saved = simulation.UNSTABLE_STATE if summary["status"] == "unstable" else "checkpoint.npz"
    assert (run_dir / saved).exists() and (run_dir / "energy.csv").exists()
    assert (run_dir / "final.png").exists()
    return summary


def test_nan_in_fluid(tmp_path):
    def corrupt(f):
        f.state.fluid_v[7] = np.nan

    s = start_with(tmp_path, "nan", corrupt)
    assert s["status"] == "unstable" and "non-finite" in s["message"] and "step" in s["message"]
    assert "unstable.npz" in s["message"] and not (tmp_path / "nan" / "checkpoint.npz").exists()


def test_unstable_run_keeps_the_last_good_checkpoint(tmp_path):
    """Checkpointing at every chance (run.checkpoint_minutes ~ 0), the checkpoint left is from
    before the corruption, and resuming from it completes (the corruption is not in it)."""
    from sphidem.run import checkpoint

    def corrupt(f):
        f.state.fluid_v[7] = np.nan

    s = start_with(tmp_path, "kept", corrupt, at=20, sets=["run.checkpoint_minutes=1e-9"])
    assert s["status"] == "unstable" and "checkpoint.npz is the last before it" in s["message"]
    t_good = checkpoint.saved_time(tmp_path / "kept")
    assert 0.0 < t_good < s["final_time"]
    assert simulation.resume(tmp_path / "kept")["status"] == "completed"


def test_fluid_leaving_domain(tmp_path):
    def corrupt(f):
        f.state.fluid_x[:20, 2] = 5.0

    s = start_with(tmp_path, "out", corrupt)
    # lifted above the walls' top: they count as leaving through the open top
    assert s["status"] == "unstable" and "left through the open top" in s["message"] and "ids" in s["message"]


def test_fluid_through_wall_excluded(tmp_path):
    """With the walls not impermeable, a particle pushed past the first layer of floor particles
    has leaked through the wall: it is excluded (it would otherwise set the time step through its
    speed), the run goes on. Impermeable walls (the default) put it back onto the floor."""
    def corrupt(f):
        i = int(np.argmin(f.state.fluid_x[:, 2]))
        f.state.fluid_x[i, 2] = -0.8 * f.params.dp
        f.state.fluid_v[i] = [0.0, 0.0, -3.0]

    s = start_with(tmp_path, "wall", corrupt, sets=["sph.impermeable=false"])
    assert s["status"] == "completed" and s["fluid_excluded"] == 1
    assert "passed through a wall" in (tmp_path / "wall" / "log.txt").read_text()
    s = start_with(tmp_path, "kept", corrupt)
    assert s["status"] == "completed" and s["fluid_excluded"] == 0
    c = s["impermeability"]
    assert c["wall_corrections"] >= 1 and c["max_depth"] >= 0.8 * 0.01 * 0.999


def test_through_walls_mask():
    """Only points more than dp/2 behind a wall surface count; the open top does not."""
    from sphidem.run.guards import through_walls

    x = np.array([[0.5, 0.5, -0.004], [0.5, 0.5, -0.006], [1.006, 0.5, 0.5], [0.5, -0.006, 0.5],
                  [0.5, 0.5, 3.0], [0.5, 0.5, 0.5]])
    assert through_walls(x, (1.0, 1.0, 1.0), True, 0.01).tolist() == [False, True, True, True, False, False]
    assert through_walls(x, (1.0, 1.0, 1.0), False, 0.01)[4]


def test_density_out_of_range(tmp_path):
    """A few particles out of the density range are excluded, as DualSPHysics does; many stop the run."""
    def corrupt_one(f):
        f.state.fluid_rho[3] = 0.65 * f.params.rho0  # (a high density would blast its neighbours away first)

    s = start_with(tmp_path, "rho1", corrupt_one)
    assert s["status"] == "completed" and s["fluid_excluded"] == 1
    assert "density out of [0.7, 1.3]" in (tmp_path / "rho1" / "log.txt").read_text()

    def corrupt_many(f):
        f.state.fluid_rho[: f.n_fluid // 20] = 0.5 * f.params.rho0

    s = start_with(tmp_path, "rho2", corrupt_many)
    assert s["status"] == "unstable" and "density out of" in s["message"] and "ids" in s["message"]


def test_time_step_collapse(tmp_path):
    def corrupt(f):
        f.state.fluid_v[11] = [0.0, 0.0, 1e7]  # a particle at 10^7 m/s forces dt → 0

    s = start_with(tmp_path, "dt", corrupt)
    assert s["status"] == "unstable"
    assert any(w in s["message"] for w in ("time step collapsed", "left the domain", "open top", "density"))
