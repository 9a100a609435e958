"""Does one impermeability correction take every fluid particle out of the contacts' lenses of a
pack as it is in a run? The grains are put at their poses of one snapshot of RUN_DIR (its
grains.csv; the case and the settled pack from its case.toml and settled.npz, copied, nothing is
written there), and every fluid particle is placed at random where two solids (two grains, or a
grain and a tank wall) come within 50 µm of each other, inside one of them (half of them within
50 µm of the floor), with random velocities; then one correction
(`CoupledSystem.impermeable_solids`), and the count again:

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/leaks/lens_probe.py RUN_DIR TIME [SEED]

Prints the counts before and after, the moves along slab lenses, and for up to 10 particles left
inside a solid where they started and ended and the grains within 0.1 mm of each (φ in µm).
"""

import csv
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from sphidem.case import loader
from sphidem.case.fluid_scene import build_fluid
from sphidem.case.scene import build_scene
from sphidem.dem.rigid_motion import rotation_matrices
from sphidem.run import settling, simulation
from sphidem.run.leaks import behind_walls, inside_grains

NEAR = 5e-5  # m: "within reach of two solids"

src, when = Path(sys.argv[1]), float(sys.argv[2])
rng = np.random.default_rng(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
tmp = Path(tempfile.mkdtemp())
for name in ("case.toml", settling.NAME):
    shutil.copy(src / name, tmp / name)
case, source, base = loader.load_case(str(tmp / "case.toml"))
scene = build_scene(case, source, base)
scene.state = settling.load(tmp / settling.NAME, settling.pack_key(case), scene.model.n_grains, tmp,
                            field=settling.NAME)
scene.fluid = build_fluid(case, source, scene.model, scene.state)
run = simulation.Run(case, source, scene, tmp / "run")
f, st, model = run.fluid, run.state, run.model

rows = list(csv.DictReader(open(src / "grains.csv")))
times = np.array(sorted({float(r["t"]) for r in rows}))
t0 = times[np.argmin(np.abs(times - when))]
for r in rows:
    if float(r["t"]) == t0:
        g = int(r["id"])
        st.x[g] = [float(r[k]) for k in "xyz"]
        st.q[g] = [float(r[k]) for k in ("qw", "qx", "qy", "qz")]
        st.v[g] = [float(r[k]) for k in ("vx", "vy", "vz")]
        st.omega[g] = [float(r[k]) for k in ("wx", "wy", "wz")]
rot = rotation_matrices(st.q)
size = np.asarray(case.domain.size)


def phis(p):
    """φ of every grain at points p (P, G), m (> 0 inside)."""
    out = np.empty((len(p), model.n_grains))
    for g in range(model.n_grains):
        out[:, g] = model.shapes[model.grain_shape[g]].phi_grad((p - st.x[g]) @ rot[g])[0]
    return out


lo = st.x.min(axis=0) - 0.06
hi = st.x.max(axis=0) + 0.06
lo[2] = -1e-4
found = []
for _ in range(100):
    p = rng.uniform(lo, hi, size=(200_000, 3))
    floor = rng.random(len(p)) < 0.5
    p[floor, 2] = rng.uniform(-NEAR, NEAR, floor.sum())
    ph = phis(p)
    wall = np.minimum.reduce([p[:, 0], p[:, 1], p[:, 2], size[0] - p[:, 0], size[1] - p[:, 1]])
    near = (ph > -NEAR).sum(axis=1) + (wall < NEAR)
    inside = (ph > 0).any(axis=1) | (wall < 0)
    found.append(p[inside & (near >= 2)])
    if sum(len(q) for q in found) >= f.n_fluid:
        break
p = np.concatenate(found)[: f.n_fluid]
m = len(p)
x, v = f.state.fluid_x.copy(), f.state.fluid_v.copy()
x[:m], v[:m] = p, rng.normal(scale=0.3, size=(m, 3))
f.state.fluid_x, f.state.fluid_v = x, v
before, _ = inside_grains(f.state.fluid_x[:m], model, st)
run.coupled.impermeable_solids()
xa = f.state.fluid_x[:m]
after, depth = inside_grains(xa, model, st)
behind, _ = behind_walls(xa, size, case.domain.open_top)
c = f.state.penetration
print(f"{src} at t = {t0:.4g} s: {m} particles in lenses, {before.sum()} of them inside a grain; after one "
      f"correction: {after.sum()} inside a grain (deepest {1e3 * depth.max(initial=0.0):.4f} mm), {behind.sum()} "
      f"behind a wall; {c.get('lens_moves', 0):.0f} moved along a slab lens, the longest "
      f"{1e3 * c.get('lens_longest', 0):.1f} mm")
for i in np.nonzero(after | behind)[0][:10]:
    ph0, ph1 = phis(p[i:i + 1])[0], phis(xa[i:i + 1])[0]
    print(f"  {i}: from {np.round(1e3 * p[i], 3)} to {np.round(1e3 * xa[i], 3)} mm; grains near before "
          f"{[(int(g), round(1e6 * ph0[g], 1)) for g in np.nonzero(ph0 > -1e-4)[0]]}, after "
          f"{[(int(g), round(1e6 * ph1[g], 2)) for g in np.nonzero(ph1 > -1e-4)[0]]}")
