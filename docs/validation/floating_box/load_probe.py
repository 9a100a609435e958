"""The fluid's vertical load on the floating box held fixed, on each grain lattice: at its
Archimedes draft (the load should equal its weight) and fully submerged (ρ g V).

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/floating_box/load_probe.py OUT_DIR [T_END]

Box 100 × 100 × 50 mm, 600 kg/m³ (the `floating-box` case), dp = 10 mm, mDBC, tank 0.2 × 0.2 m
with water 80 mm deep; held fixed so that no heave mixes in. grains.csv's fz is the whole force
(weight included); the fluid's load is fz + m g. Prints, per variant, the mean load over the
last third of the run against the reference, and the fluid's mean particle height beneath the
bottom face (first layer's distance from the face).
"""

import csv
import sys
from pathlib import Path

import numpy as np

from sphidem.run import simulation

CASE = """
[case]
name = "{name}"
t_end = {t_end}
[output]
every = 0.005
vtk = false
[domain]
size = [0.2, 0.2, 0.16]
[fluid]
density = 1000.0
viscosity = 1.0e-6
dp = 0.01
blocks = [{{ min = [0.0, 0.0, 0.0], max = [0.2, 0.2, 0.08] }}]
[sph]
boundary = "mdbc"
h_swl = 0.08
grain_lattice = "{lattice}"
[dem]
kn = 1.0e4
kt = 9.0e3
[[grains]]
shape = "box"
size = [0.1, 0.1, 0.05]
density = 600.0
node_count = 300
fixed = {fixed}
position = [0.1, 0.1, {z}]
"""

G, RHO, A, H, M = 9.81, 1000.0, 0.01, 0.05, 600.0 * 0.1 * 0.1 * 0.05


def main(out, t_end):
    out.mkdir(parents=True, exist_ok=True)
    draft = 0.6 * H
    rows = []
    z_eq = 0.08 - draft + H / 2
    for where, z, ref in (("at its draft", z_eq, M * G), ("submerged", 0.08 - H / 2 - 0.005, RHO * G * A * H),
                          ("free, from its draft", z_eq, z_eq)):
        for lattice in ("body", "fitted"):
            name = f"{where.replace(' ', '-').replace(',', '')}-{lattice}"
            rd = out / name
            if not (rd / "summary.json").exists():
                path = out / f"{name}.toml"
                path.write_text(CASE.format(name=name, t_end=t_end, lattice=lattice, z=z,
                                            fixed=str(not where.startswith("free")).lower()))
                case, source, scene, run_dir = simulation.prepare(str(path), out=str(rd))
                run = simulation.Run(case, source, scene, run_dir)
                run.run()
            g = list(csv.DictReader(open(rd / "grains.csv")))
            t = np.array([float(r["t"]) for r in g])
            fz = np.array([float(r["fz"]) for r in g])
            late = t >= t.max() * 2 / 3
            if where.startswith("free"):
                # the box's centre height, mean over the last third, against Archimedes' equilibrium:
                # the error in the draft as a fraction of the box's height (the validation's measure)
                zc = float(np.mean([float(r["z"]) for r, k in zip(g, late) if k]))
                rows.append((where, lattice, zc, ref))
                print(f"| {where} | {lattice} | centre {1e3 * zc:.2f} mm | {1e3 * ref:.2f} mm | "
                      f"draft error {(ref - zc) / H:+.1%} of h |", flush=True)
                continue
            load = float(fz[late].mean()) + M * G
            rows.append((where, lattice, load, ref))
            print(f"| {where} | {lattice} | {load:.4f} | {ref:.4f} | {load / ref - 1:+.2%} |", flush=True)
    return rows


if __name__ == "__main__":
    main(Path(sys.argv[1]), float(sys.argv[2]) if len(sys.argv) > 2 else 0.3)
