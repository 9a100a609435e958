"""Does still water stay still round a grain? Fixed grains in a tank of still water (0.3 × 0.3 m,
0.1 m deep, dp = 12.5 mm, mDBC): nothing should move, and the fluid's kinetic energy should stay
at the level of the same tank without a grain (the start-up noise of the scheme). A grain whose
boundary particles make the water gain energy pumps it into the flow round a resting pack.

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/leaks/still_water.py OUT_DIR [T_END] [NAME ...]

Runs the variants named (default: all) to T_END (s, default 0.15) in OUT_DIR/<name> (a variant
already run there to T_END is read back, not run again), then writes OUT_DIR/still_water.csv (keeping its rows of other variants
or durations) and prints a markdown table: the fluid kinetic energy at T_END/3, 2T_END/3 and T_END, its rms speed
at T_END, the largest kinetic energy of the grains, and the impermeability corrections made.
Variants (grains fixed unless said): the tank alone; a 60 mm box (the cube pack's, 4.8 dp)
mid-water off the fluid's lattice, and two such boxes touching face to face, with each grain
lattice (``sph.grain_lattice``); a sphere of radius 30 mm off the lattice; a box on the fluid's
lattice (where the body lattice continues the fluid's); three free boxes resting on the floor
(two side by side, one on top), each pressed 20 µm into what it rests on; and, on the body
lattice, the same fixed, without the impermeability correction, without the dry test
(``mdbc_dry = "none"``) and with the ghosts inside another solid at the particle.
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

from sphidem.run import simulation

RHO0, DP = 1000.0, 0.0125

TANK = """
[case]
name = "{name}"
t_end = {t_end}
[output]
every = 0.01
vtk = false
leaks = true
[domain]
size = [0.3, 0.3, 0.2]
[fluid]
density = {rho0}
dp = {dp}
blocks = [{{ min = [0.0, 0.0, 0.0], max = [0.3, 0.3, 0.1] }}]
[sph]
boundary = "mdbc"
h_swl = 0.1
grain_lattice = "{lattice}"
{sph}
[dem]
kn = 1.0e4
kt = 9.0e3
restitution = 0.3
"""

BOX = """
[[grains]]
shape = "box"
size = [0.06, 0.06, 0.06]
density = 1250.0
node_count = 150
fixed = true
position = [{x}, {y}, {z}]
"""

SPHERE = """
[[grains]]
shape = "sphere"
radius = 0.03
density = 1250.0
node_count = 300
fixed = true
position = [0.155, 0.155, 0.055]
"""

OFF = BOX.format(x=0.155, y=0.155, z=0.055)  # its body lattice 0.4 dp off the fluid's
PAIR = BOX.format(x=0.12, y=0.12, z=0.05) + BOX.format(x=0.17998, y=0.12, z=0.05)  # 20 µm overlap
ON = BOX.format(x=0.15, y=0.15, z=0.05)  # its body lattice continues the fluid's: the centre on a plane k·dp
RESTING = (BOX.format(x=0.12, y=0.12, z=0.02998) + BOX.format(x=0.17998, y=0.12, z=0.02998)
           + BOX.format(x=0.12, y=0.12, z=0.08996)).replace("fixed = true", "fixed = false")

VARIANTS = {
    "tank alone": ("body", ""),
    "box, body lattice": ("body", OFF),
    "box, fitted lattice": ("fitted", OFF),
    "box, surface lattice": ("surface", OFF),
    "box, tank lattice": ("tank", OFF),
    "two boxes touching, body lattice": ("body", PAIR),
    "two boxes touching, fitted lattice": ("fitted", PAIR),
    "two boxes touching, tank lattice": ("tank", PAIR),
    "sphere, body lattice": ("body", SPHERE),
    "sphere, fitted lattice": ("fitted", SPHERE),
    "sphere, surface lattice": ("surface", SPHERE),
    "box on the fluid's lattice, body lattice": ("body", ON),
    "three free boxes resting on the floor, body lattice": ("body", RESTING),
    "three free boxes resting on the floor, fitted lattice": ("fitted", RESTING),
    # is it the correction, the contacts, the dry test or the ghosts? (body lattice)
    "three fixed boxes resting on the floor, body lattice": ("body", RESTING.replace("fixed = false", "fixed = true")),
    "three free boxes resting on the floor, body lattice, impermeable = false": ("body", RESTING, "impermeable = false"),
    "two boxes touching, body lattice, mdbc_dry = none": ("body", PAIR, 'mdbc_dry = "none"'),
    "two boxes touching, body lattice, ghost_in_solid = particle": ("body", PAIR, 'ghost_in_solid = "particle"'),
}


def slug(name):
    return name.replace(",", "").replace("'", "").replace(" = ", "-").replace(" ", "-")


def run_variant(out, name, t_end):
    """(energy table, impermeability counters, fluid mass) of one variant run to t_end."""
    lattice, grains, *sph = VARIANTS[name]
    d = out / slug(name)
    summary = d / "run" / "summary.json"
    if not (summary.exists() and json.loads(summary.read_text())["final_time"] >= t_end - 1e-9):
        d.mkdir(parents=True, exist_ok=True)
        path = d / "case.toml"
        path.write_text(TANK.format(name=slug(name), t_end=t_end, lattice=lattice, sph="\n".join(sph), rho0=RHO0, dp=DP) + grains)
        simulation.Run(*simulation.prepare(str(path), out=str(d / "run"))).run()
    s = json.loads(summary.read_text())
    e = np.genfromtxt(d / "run" / "energy.csv", delimiter=",", names=True)
    return e, s["impermeability"], s["particles"]["fluid"] * RHO0 * DP ** 3


def main():
    out = Path(sys.argv[1])
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 0.15
    names = sys.argv[3:] or list(VARIANTS)
    times = [t_end / 3, 2 * t_end / 3, t_end]
    rows = []
    for name in names:
        e, c, mass = run_variant(out, name, t_end)
        ke = [float(np.interp(t, e["t"], e["fluid_kinetic_energy"])) for t in times]
        rows.append([name, t_end] + ke + [float(np.sqrt(2.0 * ke[-1] / mass)), float(e["kinetic_energy"].max()),
                                         int(c["grain_corrections"]), int(c["wall_corrections"])])
    head = ["variant", "to t (s)", "fluid KE at t/3 (J)", "at 2t/3 (J)", "at t (J)", "rms speed at t (m/s)",
            "largest grain KE (J)", "grain corrections", "wall corrections"]
    table = out / "still_water.csv"
    if table.exists():  # the rows of other variants or durations stay
        done = {(r[0], r[1]) for r in rows}
        with open(table, newline="") as fh:
            old = [r for r in list(csv.reader(fh))[1:] if (r[0], float(r[1])) not in done]
        rows = [[r[0]] + [float(v) for v in r[1:7]] + [int(v) for v in r[7:]] for r in old] + rows
    with open(table, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        w.writerows(rows)
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        print("| " + " | ".join([r[0], f"{r[1]:g}"] + [f"{v:.3g}" for v in r[2:7]] + [str(r[7]), str(r[8])]) + " |")


if __name__ == "__main__":
    main()
