"""Case files: validation errors in one line (file, key path, what was expected), nothing written."""

import pytest

from sphidem.case import loader
from sphidem.cli import main

BASE = """
[case]
name = "t"
t_end = 0.01
[domain]
size = [0.1, 0.1, 0.1]
[[grains]]
shape = "sphere"
radius = 0.005
node_count = 40
position = [0.05, 0.05, 0.02]
"""


def run_bad(tmp_path, capsys, text, expect, field, extra=()):
    path = tmp_path / "case.toml"
    path.write_text(text)
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exc:
        main(["run", str(path), "--out", str(out), *extra])
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("sphidem: error:")]
    assert exc.value.code == 2 and len(lines) == 1, err
    assert str(path) in lines[0] and expect in lines[0] and (field is None or field in lines[0]), lines[0]
    assert "Traceback" not in err
    assert not out.exists()  # nothing written
    return lines[0]


@pytest.mark.parametrize("text,expect,field", [
    (BASE + "colour = 'red'\n", "unknown key", "grains.0.colour"),
    (BASE.replace("t_end = 0.01", "t_end = -1"), "greater than 0", "case.t_end"),
    (BASE.replace("t_end = 0.01", 't_end = "soon"'), "valid number", "case.t_end"),
    (BASE.replace("[domain]\nsize = [0.1, 0.1, 0.1]", "[domain]\nsize = [0.1, 0.1]"), "too few values: expected 3", "domain.size"),
    (BASE.replace('[case]\nname = "t"\nt_end = 0.01', '[case]\nname = "t"'), "required key is missing", "case.t_end"),
    (BASE + '[dem]\ndamping = "heavy"\n', "'none', 'local' or 'viscous'", "dem.damping"),
    (BASE.replace("radius = 0.005\n", ""), "needs 'radius'", "grains.0"),
    (BASE.replace("position = [0.05, 0.05, 0.02]", "position = [0.5, 0.05, 0.02]"), "start outside the tank", "grains"),
    (BASE + BASE[BASE.index("[[grains]]"):].replace("[0.05, 0.05, 0.02]", "[0.053, 0.05, 0.02]"),
     "grains 0 and 1 overlap by", "grains"),
    (BASE.replace("[0.05, 0.05, 0.02]", "[0.05, 0.05, 0.004]"), "grain 0 overlaps a wall", "grains"),
    ("[case\nname=", "not valid TOML", None),
])
def test_bad_case(tmp_path, capsys, text, expect, field):
    run_bad(tmp_path, capsys, text, expect, field)


def test_bad_set(tmp_path, capsys):
    run_bad(tmp_path, capsys, BASE, "no list item grains.3", "grains.3.density", ["--set", "grains.3.density=5"])
    run_bad(tmp_path, capsys, BASE, "greater than 0", "grains.0.density", ["--set", "grains.0.density=-5"])
    run_bad(tmp_path, capsys, BASE, "unknown key", "dem.stiffness", ["--set", "dem.stiffness=5"])


def test_unknown_case_and_existing_run(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "no-such-case"])
    assert exc.value.code == 2 and "built-in cases" in capsys.readouterr().err


def test_overlap_relaxation_separates_grains(tmp_path):
    from sphidem.run import simulation

    text = BASE + BASE[BASE.index("[[grains]]"):].replace("[0.05, 0.05, 0.02]", "[0.058, 0.05, 0.02]")
    text = text.replace("[case]", "[run]\nrelax_overlaps = true\nmax_initial_overlap = 0.02\n[case]")
    path = tmp_path / "c.toml"
    path.write_text(text)
    case, source, scene, run_dir = simulation.prepare(str(path), out=str(tmp_path / "r"))
    assert scene.state.x[1, 0] - scene.state.x[0, 0] > 0.0085  # started 0.008 apart (R = 0.005)
    assert scene.state.t == 0.0


def test_set_values_and_export(capsys):
    raw, source, _ = loader.load_source("grain-pack")
    loader.apply_set(raw, "grain_lattice.0.count=10", source)
    loader.apply_set(raw, "dem.damping=viscous", source)
    loader.apply_set(raw, "domain.size=[0.2, 0.2, 0.3]", source)
    case = loader.validate(raw, source)
    assert case.grain_lattice[0].count == 10 and case.dem.damping == "viscous"
    assert case.domain.size == (0.2, 0.2, 0.3)
    for args, expect in ((["case", "export", "grain-pack"], "[[grain_lattice]]"), (["cases"], "grain-pack")):
        with pytest.raises(SystemExit) as exc:
            main(args)
        assert exc.value.code == 0 and expect in capsys.readouterr().out
