"""The floating box's draft taken apart: free-surface level, load by face, pressure under it.

    .venv/bin/python docs/validation/coupling/floating_box_diagnostic.py [dp] [out_dir]

The set-up of ``tests/test_coupling.py::test_floating_box_draft`` with mDBC (a 60 mm box of
500 kg/m³ released near its draft), mean over 0.3-0.6 s. About 3 min at dp = 10 mm.
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))
import test_coupling as tc
tmp = Path(sys.argv[2] if len(sys.argv) > 2 else "runs/floating-box-diagnostic"); tmp.mkdir(parents=True, exist_ok=True)
dp = float(sys.argv[1]) if len(sys.argv) > 1 else 0.01
run = tc.coupled(tmp, tc.box(0.06, 500.0, (0.08, 0.08, 0.082)), name="float-mdbc", t_end=0.6, L=0.16, H=0.16,
                 depth=0.08, dp=dp, boundary="mdbc")
f = run.fluid
print("fluid", f.n_fluid, "expected lattice", int(round(0.16/dp))**2 * int(round(0.08/dp)), "box particles", run.coupled.n_grain_particles)
rows = []
while f.t < 0.6:
    run.coupled.step()
    if f.t > 0.3:
        x = f.fluid_x
        far = (np.abs(x[:, 0] - 0.08) > 0.05) | (np.abs(x[:, 1] - 0.08) > 0.05)
        # free surface level away from the box: top particle layer + dp/2, averaged over columns
        top = np.quantile(x[far, 2], 0.999) + dp / 2
        F, T = run.coupled.fluid_loads()
        rows.append((f.t, run.state.x[0, 2], top, F[0, 2]))
r = np.array(rows)
zc, lvl, Fz = r[:, 1].mean(), r[:, 2].mean(), r[:, 3].mean()
W = 500 * 0.06**3 * 9.81
print(f"centre {zc:.5f}  level (far, top layer + dp/2) {lvl:.5f}  draft vs 0.08: {0.08-(zc-0.03):.5f}  draft vs level: {lvl-(zc-0.03):.5f}  Fz {Fz:.4f} N  weight {W:.4f} N")
# gap under the bottom face: fluid particles below the box footprint
x = f.fluid_x; bot = run.state.x[0, 2] - 0.03
under = (np.abs(x[:, 0] - 0.08) < 0.02) & (np.abs(x[:, 1] - 0.08) < 0.02) & (x[:, 2] < bot)
print("first fluid layer below bottom face at", bot - x[under, 2].max(), "m (dp/2 =", dp/2, ")")
side = (np.abs(x[:, 1] - 0.08) < 0.02) & (x[:, 2] < bot + 0.02) & (x[:, 2] > bot) & (x[:, 0] < 0.08)
print("first fluid layer beside the -x face at", (run.state.x[0, 0] - 0.03) - x[side, 0].max())
# decompose the vertical load by the boundary particles' outward normals
b = f.bound
sel = b.body == 0
n = b.normal[sel]; a = f.bound_acc[sel]; m = f.bound_mass
Fzp = m * a[:, 2]
groups = {"bottom (n_z<-0.9)": n[:, 2] < -0.9, "sides (|n_z|<0.1)": np.abs(n[:, 2]) < 0.1,
          "lower edges/corners": (n[:, 2] >= -0.9) & (n[:, 2] <= -0.1), "top & upper edges": n[:, 2] > 0.1}
for k, g in groups.items():
    print(f"{k:24s} {g.sum():4d} particles  Fz {Fzp[g].sum():+.4f} N")
print("hydrostatic on the bottom face rho g (level - bot) L^2 =", 1000*9.81*(lvl-bot)*0.0036)
# pressure of the fluid under the box vs hydrostatic
P = f.fluid_pressure()
u = under & (x[:, 2] > bot - 0.025)
print("fluid under box: P / (rho g (level - z)) mean", np.mean(P[u] / (1000 * 9.81 * (lvl - x[u, 2]))))
far2 = (np.abs(x[:, 0] - 0.08) > 0.05) | (np.abs(x[:, 1] - 0.08) > 0.05)
zsl = (x[:, 2] > 0.02) & (x[:, 2] < 0.04) & far2
print("fluid far, 0.02<z<0.04: P/hydro mean", np.mean(P[zsl] / (1000 * 9.81 * (lvl - x[zsl, 2]))))
