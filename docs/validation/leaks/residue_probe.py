"""Does one impermeability correction take every fluid particle out of the grains? Fluid
particles are placed 0-2 mm inside the surfaces of the settled irregular pack's grains, towards
each grain's centre from a surface node (the
`dam-break-grains` case at dp = 20 mm, up to one particle per surface node, random velocities),
corrected once (`CoupledSystem.impermeable_solids`), and counted again:

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/leaks/residue_probe.py [OUT_DIR]

Prints the counts before and after, and for each particle still inside, the grains within 2 mm
and its φ in each (φ > 0: inside).
"""

import sys

import numpy as np

from sphidem.dem.rigid_motion import rotation_matrices
from sphidem.run import simulation
from sphidem.run.leaks import behind_walls, inside_grains

out = sys.argv[1] if len(sys.argv) > 1 else "runs/residue-probe"
case, source, scene, run_dir = simulation.prepare("dam-break-grains", ['pack.shape="irregular"'], dp=0.02, out=out)
run = simulation.Run(case, source, scene, run_dir)
f, st, model = run.fluid, run.state, run.model
rng = np.random.default_rng(1)
rot = rotation_matrices(st.q)
per_grain = f.n_fluid // model.n_grains
pts = []
for g in range(model.n_grains):
    shape = model.shapes[model.grain_shape[g]]
    nodes = shape.nodes @ rot[g].T + st.x[g]
    k = rng.choice(len(nodes), size=min(len(nodes), per_grain), replace=False)
    normal = nodes[k] - st.x[g]  # out from the centre
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    pts.append(nodes[k] - rng.uniform(0.0, 2e-3, size=(len(k), 1)) * normal)
pts = np.concatenate(pts)[: f.n_fluid]
m = len(pts)
f.state.fluid_x[:m] = pts
f.state.fluid_v[:m] = rng.normal(scale=0.5, size=(m, 3))
before, _ = inside_grains(f.state.fluid_x, model, st)
run.coupled.impermeable_solids()
after, depth = inside_grains(f.state.fluid_x, model, st)
behind, _ = behind_walls(f.state.fluid_x, case.domain.size, case.domain.open_top)
print(f"inside a grain before: {before.sum()} of {m}; after: {after.sum()} (deepest {depth.max() * 1e3:.3f} mm); "
      f"behind a wall after: {behind.sum()}")
for i in np.nonzero(after)[0][:20]:
    near = []
    for g in range(model.n_grains):
        shape = model.shapes[model.grain_shape[g]]
        phi, _ = shape.phi_grad(((f.state.fluid_x[i] - st.x[g]) @ rot[g])[None])
        if phi[0] > -2e-3:
            near.append((g, round(float(phi[0]) * 1e3, 4)))
    print(f"  particle {i} at {np.round(f.state.fluid_x[i], 4)} m: grains within 2 mm (φ in mm) {near}")
