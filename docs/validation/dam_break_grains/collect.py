"""Copy the small results of a `sphidem study dam-break-shapes` directory into this folder.

    .venv/bin/sphidem study dam-break-shapes --out runs/study-12.5mm --dp 0.0125
    .venv/bin/python docs/validation/dam_break_grains/collect.py runs/study-12.5mm

The files go to a subfolder named for the resolution (``dp12.5mm/``, ``dp20mm/``).

(The committed runs were started as two `sphidem run dam-break-grains --set pack.shape=...
--serial` processes side by side, one per core, into runs/study-12.5mm/{cube,irregular}; the
study command then found them completed and only compared them.)
"""

import json
import shutil
import sys
from pathlib import Path

from sphidem.study.dam_break_shapes import compare

study = Path(sys.argv[1])
dp = json.loads((study / "cube" / "summary.json").read_text())["dp"]
here = Path(__file__).parent / f"dp{dp * 1000:g}mm"
here.mkdir(exist_ok=True)
head = compare(study)
for f in sorted(study.glob("*.png")) + [study / "comparison.csv", study / "comparison.json"]:
    shutil.copy(f, here / f.name)
for shape in ("cube", "irregular"):
    run = study / shape
    if not (run / "pack_motion.csv").exists():  # a run that stopped early: its case plots now
        from sphidem.case import loader
        from sphidem.study.pack_motion import plot_run

        plot_run(run, loader.load_case(str(run / "case.toml"))[0])
    shutil.copy(run / "final.png", here / f"final_{shape}.png")
    shutil.copy(run / "pack_motion.csv", here / f"pack_motion_{shape}.csv")
    summary = json.loads((run / "summary.json").read_text())
    keep = {k: summary[k] for k in ("status", "final_time", "steps", "wall_time_s", "particles", "dp", "boundary",
                                    "particle_steps_per_second", "dt") if k in summary}
    keep["log_head"] = (run / "log.txt").read_text().splitlines()[:2]
    (here / f"summary_{shape}.json").write_text(json.dumps(keep, indent=2))
print(json.dumps(head, indent=2))
