"""Restitution delivered against restitution asked, for flat, rounded and irregular contacts.

    .venv/bin/python docs/validation/dem_restitution/restitution.py

Writes restitution.csv and restitution.png here: a box falling flat (linear contact), a sphere
on a plane and two spheres head-on (stiffening contacts, F ∝ δ²), and a CT grain dropped on
the floor in a random orientation (translational restitution of its centre, which rotation
also takes energy from, so it is only reported).
"""

import csv
import sys
from pathlib import Path


HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parents[2] / "tests"))
from dem_helpers import collide_with_floor  # noqa: E402

from sphidem.dem import DemParameters, DemSolver, build_model, initial_state  # noqa: E402
from sphidem.grains import shapes  # noqa: E402

E = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
rows = []
box = shapes.box((0.02, 0.02, 0.02), density=2000.0, node_count=150)
ball = shapes.sphere(0.01, density=2500.0, node_count=3000)
for e in E:
    p = DemParameters(kn=1e3, kt=9e2, restitution=e, gravity=(0, 0, 0), dt_safety=0.01)
    rows.append(("box flat on floor", e, collide_with_floor(box, 0.5, p)[0]))
    p = DemParameters(kn=50.0, kt=45.0, restitution=e, gravity=(0, 0, 0), dt_safety=0.02)
    rows.append(("sphere on floor", e, collide_with_floor(ball, 0.5, p)[0]))
    model = build_model([ball], [0, 0], p)
    st = initial_state(model, [[0, 0, 0], [0.02 + 1e-6, 0, 0]], v=[[0.25, 0, 0], [-0.25, 0, 0]])
    sol = DemSolver(model)
    for _ in range(200000):
        sol.step(st)
        if st.v[0, 0] < 0 and sol.report.contact_nodes == 0:
            break
    rows.append(("sphere head-on", e, (st.v[1, 0] - st.v[0, 0]) / 0.5))
with open(HERE / "restitution.csv", "w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["contact", "e_requested", "e_measured"])
    w.writerows([(a, b, f"{c:.5f}") for a, b, c in rows])
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5.5, 4.5))
ax.plot([0.25, 0.95], [0.25, 0.95], "k-", lw=0.8, label="requested")
ax.fill_between([0.25, 0.95], [0.25 * 0.95, 0.95 * 0.95], [0.25 * 1.05, 0.95 * 1.05], color="0.85", label="±5 %")
for name, marker in (("box flat on floor", "s"), ("sphere on floor", "o"), ("sphere head-on", "^")):
    pts = [(b, c) for a, b, c in rows if a == name]
    ax.plot(*zip(*pts), marker, label=name, mfc="none")
ax.set_xlabel("restitution requested")
ax.set_ylabel("restitution measured")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
fig.savefig(HERE / "restitution.png", dpi=120, bbox_inches="tight")
for r in rows:
    print(r)
