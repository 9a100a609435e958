"""The floating box's draft taken apart: free-surface level, load by face, pressure under it.

    .venv/bin/python docs/validation/floating_box/floating_box_diagnostic.py [dp] [out_dir] [--rho=600] [--dz=0.001] [--cube]

``SPH_EXTRA='mdbc_dry = "none"'`` (any [sph] lines) changes the scheme for a comparison.

The set-up of ``tests/test_coupling.py::test_floating_box_draft`` with mDBC: a flat box
100 × 100 × 50 mm of 600 kg/m³ (stable upright) in a 0.2 × 0.2 m tank, water 80 mm deep,
released ``dz`` above its equilibrium, mean over 0.3-0.6 s. ``--cube``: the earlier 60 mm cube
of 500 kg/m³ in a 0.16 m tank (hydrostatically unstable upright). About 4 min at dp = 10 mm.
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))
import test_coupling as tc
import os
if os.environ.get("SPH_EXTRA"): tc.TANK = tc.TANK.replace("h_swl = {depth}", "h_swl = {depth}\n" + os.environ["SPH_EXTRA"])

args = [a for a in sys.argv[1:] if not a.startswith("--")]
opts = dict(a[2:].split("=") for a in sys.argv[1:] if a.startswith("--") and "=" in a)
cube = "--cube" in sys.argv
rho_s = 500.0 if cube else float(opts.get("rho", 600.0))
dz = float(opts.get("dz", 0.001))
dp = float(args[0]) if args else 0.01
tmp = Path(args[1] if len(args) > 1 else "runs/floating-box-diagnostic")
tmp.mkdir(parents=True, exist_ok=True)
if cube:
    L, a, h, depth = 0.16, 0.06, 0.06, 0.08
else:
    L, a, h, depth = 0.2, 0.1, 0.05, 0.08
c = L / 2
z0 = 0.082 if cube else depth - rho_s / 1000.0 * h + h / 2 + dz
run = tc.coupled(tmp, tc.box((a, a, h), rho_s, (c, c, z0)), name="float-mdbc", t_end=0.6, L=L,
                 H=0.16, depth=depth, dp=dp, boundary="mdbc")
f = run.fluid
print("dp", dp, "fluid", f.n_fluid, "box particles", run.coupled.n_grain_particles)


def far_from_box(x):
    return (np.abs(x[:, 0] - c) > a / 2 + 0.02) | (np.abs(x[:, 1] - c) > a / 2 + 0.02)


rows = []
while f.state.t < 0.6:
    run.coupled.step()
    if f.state.t > 0.3:
        x = f.state.fluid_x
        top = np.quantile(x[far_from_box(x), 2], 0.999) + dp / 2  # free surface: top layer + dp/2
        mid = far_from_box(x) & (x[:, 2] > 0.25 * depth) & (x[:, 2] < 0.75 * depth)
        lp = np.mean(x[mid, 2] + f.fluid_pressure()[mid] / (1000.0 * 9.81))  # the level the pressure sees
        F, T = run.coupled.fluid_loads()
        rows.append((f.state.t, run.state.x[0, 2], top, F[0, 2], *run.state.x[0, :2], lp))
r = np.array(rows)
zc, lvl, Fz = r[:, 1].mean(), r[:, 2].mean(), r[:, 3].mean()
d_ref = rho_s / 1000.0 * h
W = rho_s * a * a * h * 9.81
lp = r[:, 6].mean()
draft_nom, draft_lvl, draft_p = depth - (zc - h / 2), lvl - (zc - h / 2), lp - (zc - h / 2)
print(f"centre {zc:.5f} m (x, y drift {r[:, 4].mean() - c:+.4f}, {r[:, 5].mean() - c:+.4f}); free surface far from the box "
      f"{lvl:.5f} m (nominal {depth})")
print(f"draft vs nominal level {draft_nom * 1000:.2f} mm ({(draft_nom - d_ref) / d_ref:+.1%} of d, {(draft_nom - d_ref) / h:+.1%} of h); "
      f"vs free surface {draft_lvl * 1000:.2f} mm ({(draft_lvl - d_ref) / d_ref:+.1%} of d, {(draft_lvl - d_ref) / h:+.1%} of h); "
      f"Archimedes {d_ref * 1000:.1f} mm")
print(f"level the pressure sees (z + P/ρ0g, far from the box, mid-depth) {lp:.5f} m; draft against it {draft_p * 1000:.2f} mm "
      f"({(draft_p - d_ref) / d_ref:+.1%} of d, {(draft_p - d_ref) / h:+.1%} of h)")
print(f"fluid load {Fz:.4f} N, weight {W:.4f} N")
q = run.state.q[0]
print("orientation quaternion", np.round(q, 4))
x = f.state.fluid_x
bot = run.state.x[0, 2] - h / 2
foot = (np.abs(x[:, 0] - c) < a / 2 - dp) & (np.abs(x[:, 1] - c) < a / 2 - dp)
under = foot & (x[:, 2] < bot)
print("first fluid layer below the bottom face at", bot - x[under, 2].max(), "m (dp/2 =", dp / 2, ")")
b = f.state.bound
sel = b.body == 0
n = b.normal[sel]
Fzp = f.model.bound_mass * f.state.bound_acc[sel][:, 2]
groups = {"bottom (n_z<-0.9)": n[:, 2] < -0.9, "sides (|n_z|<0.1)": np.abs(n[:, 2]) < 0.1,
          "lower edges/corners": (n[:, 2] >= -0.9) & (n[:, 2] <= -0.1), "top & upper edges": n[:, 2] > 0.1}
for k, g in groups.items():
    print(f"{k:24s} {g.sum():4d} particles  Fz {Fzp[g].sum():+.4f} N")
print("hydrostatic force on the bottom face rho g (level - bottom) a^2 =", 1000 * 9.81 * (lvl - bot) * a * a)
P = f.fluid_pressure()
u = under & (x[:, 2] > bot - 2 * dp)
print("fluid under the box (two layers): P / (rho g (level - z)) mean", np.mean(P[u] / (1000 * 9.81 * (lvl - x[u, 2]))))
zsl = (x[:, 2] > 0.02) & (x[:, 2] < 0.04) & far_from_box(x)
print("fluid far from the box, 0.02 < z < 0.04: P / hydrostatic mean", np.mean(P[zsl] / (1000 * 9.81 * (lvl - x[zsl, 2]))))
