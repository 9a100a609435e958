"""The run directory (DESIGN §8-9): case.toml, log.txt, grains.csv, VTK series, summary, pictures."""

from __future__ import annotations

import csv
import json
import logging
from pathlib import Path

import numpy as np

from ..dem.rigid_motion import rotation_matrices
from ..sph.vtk_output import write_pvd

GRAIN_COLUMNS = ("t", "id", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz",
                 "fx", "fy", "fz")
ENERGY_COLUMNS = ("t", "step", "kinetic_energy", "potential_energy", "max_overlap", "contact_nodes",
                  "fluid_kinetic_energy")


class RunDirectory:
    """Writers of one run directory; ``resume`` appends to what is there."""

    def __init__(self, path: Path, resume: bool = False):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        (self.path / "vtk").mkdir(exist_ok=True)
        self.log = logging.getLogger(f"sphidem.run.{id(self)}")
        self.log.setLevel(logging.INFO)
        self.log.propagate = False
        handler = logging.FileHandler(self.path / "log.txt", mode="a" if resume else "w")
        handler.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%Y-%m-%d %H:%M:%S"))
        self.log.addHandler(handler)
        self._handler = handler
        if not resume:
            for name, cols in (("grains.csv", GRAIN_COLUMNS), ("energy.csv", ENERGY_COLUMNS)):
                with open(self.path / name, "w", newline="") as fh:
                    csv.writer(fh).writerow(cols)

    def close(self) -> None:
        self.log.removeHandler(self._handler)
        self._handler.close()

    def start_probes(self, pressure_names, gauge_names, region_names=()) -> None:
        with open(self.path / "probes.csv", "w", newline="") as fh:
            csv.writer(fh).writerow(["t"] + [f"p_{n}" for n in pressure_names] + [f"level_{n}" for n in gauge_names]
                                    + [f"volume_{n}" for n in region_names])

    def write_probes(self, t, values) -> None:
        with open(self.path / "probes.csv", "a", newline="") as fh:
            csv.writer(fh).writerow([f"{t:.9g}"] + [f"{v:.9g}" for v in values])

    def truncate_after(self, t: float) -> None:
        """On resume: drop table rows written after the checkpoint time ``t``."""
        for name in ("grains.csv", "energy.csv", "probes.csv"):
            path = self.path / name
            if not path.exists():
                continue
            rows = list(csv.reader(open(path)))
            keep = [rows[0]] + [r for r in rows[1:] if float(r[0]) <= t + 1e-12]
            with open(path, "w", newline="") as fh:
                csv.writer(fh).writerows(keep)

    def write_grains(self, state, force, t=None) -> None:
        g = state.x.shape[0]
        t = state.t if t is None else t
        with open(self.path / "grains.csv", "a", newline="") as fh:
            w = csv.writer(fh)
            for i in range(g):
                w.writerow([f"{t:.9g}", i, *(f"{c:.9g}" for c in state.x[i]), *(f"{c:.9g}" for c in state.q[i]),
                            *(f"{c:.9g}" for c in state.v[i]), *(f"{c:.9g}" for c in state.omega[i]),
                            *(f"{c:.9g}" for c in force[i])])

    def write_energy(self, t, step, ke, pe, max_overlap, contact_nodes, fluid_ke=0.0) -> None:
        with open(self.path / "energy.csv", "a", newline="") as fh:
            csv.writer(fh).writerow([f"{t:.9g}", step, f"{ke:.9g}", f"{pe:.9g}", f"{max_overlap:.6g}", contact_nodes,
                                     f"{fluid_ke:.9g}"])

    def write_fluid_vtk(self, index: int, fluid) -> str:
        """Fluid particles with velocity, pressure, density (.vtp)."""
        from ..sph.vtk_output import write_vtp

        name = f"fluid_{index:05d}.vtp"
        v = fluid.fluid_v
        write_vtp(self.path / "vtk" / name, fluid.fluid_x, {
            "velocity": v, "pressure": fluid.fluid_pressure(), "density": fluid.fluid_rho,
            "kinetic_energy": 0.5 * fluid.fluid_mass * np.einsum("ij,ij->i", v, v), "id": fluid.fluid_id})
        return f"vtk/{name}"

    def write_vtk(self, index: int, model, state) -> str:
        """Grain surfaces moved by their poses, one .vtu per snapshot (cell data: grain id)."""
        import meshio

        rot = rotation_matrices(state.q)
        pts, tris, ids, vel = [], [], [], []
        offset = 0
        for g in range(model.n_grains):
            verts, faces = model.shapes[model.grain_shape[g]].surface_mesh
            world = state.x[g] + verts @ rot[g].T
            pts.append(world)
            tris.append(faces + offset)
            ids.append(np.full(len(faces), g))
            vel.append(state.v[g] + np.cross(state.omega[g], world - state.x[g]))
            offset += len(verts)
        name = f"grains_{index:05d}.vtu"
        mesh = meshio.Mesh(np.concatenate(pts), [("triangle", np.concatenate(tris))],
                           point_data={"velocity": np.concatenate(vel)},
                           cell_data={"grain_id": [np.concatenate(ids).astype(np.int32)]})
        mesh.write(self.path / "vtk" / name)
        return f"vtk/{name}"

    def write_pvd(self, entries) -> None:
        """grains.pvd and fluid.pvd from entries (t, 'file|file')."""
        for prefix in ("grains", "fluid"):
            sel = [(t, f) for t, files in entries for f in files.split("|") if f.startswith(f"vtk/{prefix}_")]
            if sel:
                write_pvd(self.path / f"{prefix}.pvd", sel)

    def write_summary(self, summary: dict) -> None:
        tmp = self.path / "summary.json.tmp"
        tmp.write_text(json.dumps(summary, indent=2))
        tmp.replace(self.path / "summary.json")


def picture(run_dir: Path, model, state, domain_size, title: str, fluid=None, t=None) -> Path:
    """PNG of the final state: fluid particles (coloured by speed) and every grain's nodes in
    the tank, and the energy history beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = state.t if t is None else t
    fig = plt.figure(figsize=(12, 5.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    if fluid is not None and fluid.n_fluid:
        step = max(1, fluid.n_fluid // 40000)
        x = fluid.fluid_x[::step]
        speed = np.linalg.norm(fluid.fluid_v[::step], axis=1)
        sc = ax.scatter(x[:, 0], x[:, 1], x[:, 2], s=1.0, c=speed, cmap="viridis", alpha=0.5, linewidths=0,
                        vmin=0.0, vmax=max(float(speed.max()), 1e-6))
        fig.colorbar(sc, ax=ax, shrink=0.5, pad=0.12, label="fluid speed (m/s)")
    n_grains = 0
    if model is not None:
        rot = rotation_matrices(state.q)
        cmap = plt.get_cmap("tab20")
        n_grains = model.n_grains
        for g in range(model.n_grains):
            s = model.shapes[model.grain_shape[g]]
            p = state.x[g] + s.nodes @ rot[g].T
            ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=0.8, color=cmap(g % 20), depthshade=True, linewidths=0)
    lx, ly, lz = domain_size
    for xs, ys, zs in _box_edges(lx, ly, lz):
        ax.plot(xs, ys, zs, color="0.4", lw=0.8)
    ax.set_box_aspect((lx, ly, lz))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"{title}: t = {t:.4g} s, {n_grains} grains", fontsize=10)
    energy = np.genfromtxt(Path(run_dir) / "energy.csv", delimiter=",", names=True)
    ax2 = fig.add_subplot(1, 2, 2)
    if energy.size > 1:
        # settling runs span decades: log scale; with fluid, linear
        plot = ax2.plot if fluid is not None else ax2.semilogy
        floor = 0.0 if fluid is not None else 1e-30
        if model is not None:
            plot(energy["t"], np.maximum(energy["kinetic_energy"], floor), label="grain kinetic energy")
            released = energy["potential_energy"][0] - energy["potential_energy"]
            plot(energy["t"], np.maximum(released, floor), label="grain potential energy released")
        if fluid is not None:
            plot(energy["t"], energy["fluid_kinetic_energy"], label="fluid kinetic energy")
        ax2.set_xlabel("t (s)")
        ax2.set_ylabel("J")
        ax2.legend(fontsize=8)
        ax2.grid(alpha=0.3)
        ax2.set_title("energy", fontsize=10)
    out = Path(run_dir) / "final.png"
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return out


def _box_edges(lx, ly, lz):
    c = np.array([[0, 0, 0], [lx, 0, 0], [lx, ly, 0], [0, ly, 0]])
    edges = []
    for k in range(4):
        a, b = c[k], c[(k + 1) % 4]
        edges.append(([a[0], b[0]], [a[1], b[1]], [0, 0]))
        edges.append(([a[0], b[0]], [a[1], b[1]], [lz, lz]))
        edges.append(([a[0], a[0]], [a[1], a[1]], [0, lz]))
    return edges
