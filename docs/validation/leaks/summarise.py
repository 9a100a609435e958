"""Summarise the leak tables (leaks.csv, written with --set output.leaks=true) of run directories.

    python docs/validation/leaks/summarise.py RUN_DIR|TABLE.csv [...] [--copy DIR]

One markdown row per run: the water (initial particle count), the most particles inside a
grain and behind a wall at any snapshot (and when), the deepest of each, and the exclusions by
reason at the end, and the impermeability corrections made (sphidem.sph.impermeability; runs
made before it have none). ``--copy DIR`` copies each run's leaks.csv to
DIR/<case>[_<pack>]_<walls>_<dp>mm.csv.
"""

import argparse
import csv
import json
import shutil
import tomllib
from pathlib import Path


def meta_of_table(path):
    """Case, pack, walls and dp from a copied table's name, <case>[_<pack>]_<walls>_<dp>mm[_<tag>].csv."""
    parts = Path(path).stem.split("_")
    k = next(i for i, p in enumerate(parts) if p.endswith("mm"))
    case, pack = parts[0], (parts[1] if k == 3 else None)
    tag = " ".join(parts[k + 1:])
    name = case + (f" ({pack})" if pack else "") + (f", {tag}" if tag else "")
    return {"case": case, "name": name, "boundary": parts[k - 1], "dp": float(parts[k][:-2]) / 1e3,
            "file": Path(path).name}


def summary(run_dir):
    run_dir = Path(run_dir)
    if run_dir.suffix == ".csv":  # a copied table (before/, after/)
        rows = list(csv.DictReader(open(run_dir)))
        s = meta_of_table(run_dir)
    else:
        rows = list(csv.DictReader(open(run_dir / "leaks.csv")))
        s = json.load(open(run_dir / "summary.json"))
    first, last = rows[0], rows[-1]
    n0 = int(first["fluid"]) + sum(int(first[k]) for k in ("excluded_top", "excluded_wall", "excluded_density"))

    def peak(key, depth):
        r = max(rows, key=lambda r: int(r[key]))
        return f"{int(r[key])} at {float(r['t']):.3g} s (deepest {1e3 * max(float(q[depth]) for q in rows):.2g} mm)"

    if "name" not in s:
        pack = tomllib.load(open(run_dir / "case.toml", "rb")).get("pack", {}).get("shape")
        s["name"] = s["case"] + (f" ({pack})" if pack else "")
        s["file"] = s["case"] + (f"_{pack}" if pack else "") + f"_{s['boundary']}_{s['dp'] * 1e3:g}mm.csv"
    excl = {k: int(last[k]) for k in ("excluded_top", "excluded_wall", "excluded_density")}
    total = sum(excl.values())
    # kept, not excluded: lone particles under the density limit returned to ρ0 (run.lone_droplets)
    n_drop = int(last.get("droplets_reset", 0) or 0)
    droplets = f"; {n_drop} lone droplet{'s' if n_drop > 1 else ''} returned to ρ0" if n_drop else ""
    if "corrected_wall_corrections" in last:
        c = {k[len("corrected_"):]: float(v) for k, v in last.items() if k.startswith("corrected_")}
        net = [c.get(f"grain_impulse_{a}", 0.0) for a in "xyz"]
        corr = (f"{c['wall_corrections']:.0f} / {c['grain_corrections']:.0f} "
                f"({1e6 * (c['wall_volume'] + c['grain_volume']):.3g} cm³ put back, deepest {1e3 * c['max_depth']:.2g} mm; "
                f"impulse on grains {c['grain_impulse']:.3g} N·s, net ({', '.join(f'{x:.2g}' for x in net)})"
                + (f"; {c['lens_moves']:.0f} along a slab lens, {1e3 * c['lens_distance']:.3g} mm in all, "
                   f"longest {1e3 * c['lens_longest']:.2g} mm" if c.get("lens_moves") else "") + ")")
    else:
        corr = "– (before)"
    return (f"| {s['name']} | {s['dp'] * 1e3:g} | {s['boundary']} | {float(last['t']):.3g} | {n0} | "
            f"{peak('inside_grain', 'max_depth_grain')} | {peak('behind_wall', 'max_depth_wall')} | "
            f"{excl['excluded_top']} / {excl['excluded_wall']} / {excl['excluded_density']} "
            f"({100 * total / n0:.2f} %){droplets} | {corr} |"), s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--copy")
    a = ap.parse_args()
    print("| case | dp (mm) | walls | to t (s) | water (particles) | most inside a grain | most behind a wall "
          "| excluded: top / wall / density | corrected: walls / grains (particle-steps) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in a.runs:
        line, s = summary(r)
        print(line)
        if a.copy and Path(r).is_dir():
            Path(a.copy).mkdir(parents=True, exist_ok=True)
            shutil.copy(Path(r) / "leaks.csv", Path(a.copy) / s["file"])


if __name__ == "__main__":
    main()
