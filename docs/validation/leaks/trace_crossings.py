"""Where and how water crosses a solid's surface: every fluid particle at the step it first gets
behind a tank wall's surface or inside a grain (φ > 0), with its state and surroundings.

    python docs/validation/leaks/trace_crossings.py CASE OUT_DIR T_END [--set key=value ...]

Steps the case on one thread to T_END (s) and writes OUT_DIR/crossings.csv (one row per
crossing: t, id, kind wall|grain, the face or grain, position, speed, normal speed into the
solid, density, the distance to the nearest grain surface, the fraction of the boundary
particles within 2h that are wet, the number of them) and prints a summary by kind: when, which
faces, how fast, how compressed, how near a grain. Run it with --set sph.impermeable=false to see
the crossings that the impermeability correction would otherwise take back.
"""

import argparse
import csv
from pathlib import Path

import numpy as np

from sphidem.dem.rigid_motion import rotation_matrices
from sphidem.run import simulation
from sphidem.run.guards import check_fluid, check_state
from sphidem.run.leaks import behind_walls, inside_grains

FIELDS = ("t", "id", "kind", "where", "x", "y", "z", "speed", "normal_speed", "rho", "grain_phi",
          "wet_fraction", "boundary_neighbours")


def nearest_grain(x, model, state, reach):
    """(largest φ over the grains (m; > 0 inside, −∞ far from all), which grain) at points x."""
    best = np.full(len(x), -np.inf)
    who = np.full(len(x), -1)
    if model is None:
        return best, who
    rot = rotation_matrices(state.q)
    for g in range(model.n_grains):
        shape = model.shapes[model.grain_shape[g]]
        near = np.nonzero(np.linalg.norm(x - state.x[g], axis=1) < shape.bounding_radius + reach)[0]
        if near.size:
            phi, _ = shape.phi_grad((x[near] - state.x[g]) @ rot[g])
            better = phi > best[near]
            best[near[better]] = phi[better]
            who[near[better]] = g
    return best, who


def face(p, size):
    over = np.array([-p[0], p[0] - size[0], -p[1], p[1] - size[1], -p[2]])
    return ("x = 0", "x = L", "y = 0", "y = W", "floor")[int(np.argmax(over))]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("out")
    ap.add_argument("t_end", type=float)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    case, source, scene, _ = simulation.prepare(a.case, sets=a.set + ["output.vtk=false"], t_end=a.t_end, out=a.out)
    run = simulation.Run(case, source, scene, Path(a.out), threads=1)
    f, model, state = run.fluid, run.model, run.state
    size = np.asarray(case.domain.size, float)
    n_ids = f.n_fluid
    was_wall, was_grain = np.zeros(n_ids, bool), np.zeros(n_ids, bool)
    rows = []
    while f.state.t < a.t_end - 1e-9:
        run._advance()
        if model is not None:
            check_state(state, run.solver, case)
        x, ids = f.state.fluid_x, f.state.fluid_id
        beh, _ = behind_walls(x, size, case.domain.open_top)
        ins, _ = inside_grains(x, model, state)
        new = np.nonzero((beh & ~was_wall[ids]) | (ins & ~was_grain[ids]))[0]
        if new.size:
            phi, who = nearest_grain(x[new], model, state, 2.0 * f.model.h)
            for k, i in enumerate(new):
                near = np.linalg.norm(f.state.bound.x - x[i], axis=1) < 2.0 * f.model.h
                wall = bool(beh[i] and not was_wall[ids[i]])
                if wall:
                    where = face(x[i], size)
                    normal = {"x = 0": [1, 0, 0], "x = L": [-1, 0, 0], "y = 0": [0, 1, 0],
                              "y = W": [0, -1, 0], "floor": [0, 0, 1]}[where]
                    vn = -float(np.dot(f.state.fluid_v[i], normal))
                else:
                    where, vn = f"grain {who[k]}", float("nan")
                rows.append(dict(t=f.state.t, id=int(ids[i]), kind="wall" if wall else "grain", where=where,
                                 x=x[i, 0], y=x[i, 1], z=x[i, 2], speed=float(np.linalg.norm(f.state.fluid_v[i])),
                                 normal_speed=vn, rho=float(f.state.fluid_rho[i]), grain_phi=float(phi[k]),
                                 wet_fraction=float(f.state.bound_wet[near].mean()) if near.any() else float("nan"),
                                 boundary_neighbours=int(near.sum())))
        was_wall[ids], was_grain[ids] = beh, ins
        check_fluid(f, case)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "crossings.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        w.writerows(rows)
    print(f"{case.case.name}: {len(rows)} crossings to t = {f.state.t:.3g} s; excluded {f.state.excluded_by}; "
          f"corrected {f.state.penetration['wall_corrections']:.0f} (walls) / {f.state.penetration['grain_corrections']:.0f} (grains)")
    for kind in ("wall", "grain"):
        r = [q for q in rows if q["kind"] == kind]
        if not r:
            continue
        col = {k: np.array([q[k] for q in r], float) for k in ("t", "speed", "normal_speed", "rho", "grain_phi",
                                                                "wet_fraction")}
        wheres = {}
        for q in r:
            key = q["where"] if kind == "wall" else "grain"
            wheres[key] = wheres.get(key, 0) + 1
        pct = lambda v: "/".join(f"{p:.3g}" for p in np.nanpercentile(v, [5, 50, 95]))  # noqa: E731
        print(f"  {kind}: {len(r)}, t {col['t'].min():.3g}-{col['t'].max():.3g} s, where {wheres}")
        print(f"    speed {pct(col['speed'])} m/s (5/50/95 %), normal speed {pct(col['normal_speed'])} m/s, "
              f"ρ {pct(col['rho'])} kg/m³, wet fraction {pct(col['wet_fraction'])}")
        if model is not None:
            print(f"    within 2 dp of a grain: {np.mean(col['grain_phi'] > -2 * f.params.dp):.0%}")


if __name__ == "__main__":
    main()
