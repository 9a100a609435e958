"""The run directory (DESIGN §8-9): case.toml, log.txt, grains.csv, VTK series, summary, pictures."""

from __future__ import annotations

import csv
import json
import logging
from pathlib import Path

import numpy as np

from ..dem.rigid_motion import rotation_matrices
from ..sph.vtk_output import write_pvd
from .final_picture import picture  # noqa: F401  (re-exported: the final picture lives there)
from .leaks import COLUMNS as LEAK_COLUMNS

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
        for name in ("grains.csv", "energy.csv", "probes.csv", "leaks.csv"):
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

    def write_leaks(self, row) -> None:
        """One row of ``leaks.csv`` (:mod:`sphidem.run.leaks`; the header on the first row)."""
        path = self.path / "leaks.csv"
        new = not path.exists()
        with open(path, "a", newline="") as fh:
            w = csv.writer(fh)
            if new:
                w.writerow(LEAK_COLUMNS)
            w.writerow([f"{row[0]:.9g}"] + [f"{v:.6g}" if isinstance(v, float) else v for v in row[1:]])

    def write_energy(self, t, step, ke, pe, max_overlap, contact_nodes, fluid_ke=0.0) -> None:
        with open(self.path / "energy.csv", "a", newline="") as fh:
            csv.writer(fh).writerow([f"{t:.9g}", step, f"{ke:.9g}", f"{pe:.9g}", f"{max_overlap:.6g}", contact_nodes,
                                     f"{fluid_ke:.9g}"])

    def write_fluid_vtk(self, index: int, fluid) -> str:
        """Fluid particles with velocity, pressure, density (.vtp)."""
        from ..sph.vtk_output import write_vtp

        name = f"fluid_{index:05d}.vtp"
        v = fluid.state.fluid_v
        write_vtp(self.path / "vtk" / name, fluid.state.fluid_x, {
            "velocity": v, "pressure": fluid.fluid_pressure(), "density": fluid.state.fluid_rho,
            "kinetic_energy": 0.5 * fluid.model.fluid_mass * np.einsum("ij,ij->i", v, v), "id": fluid.state.fluid_id})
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
