"""Image formats, image kinds, and bad input through the CLI (one line, exit 2, no traceback)."""

import json

import numpy as np
import pytest

from cli_helpers import run_cli
from sphidem.grains import library
from sphidem.grains.segmentation import detect_kind, segment
from shape_helpers import voxelise


def ball(radius=8):
    return voxelise(lambda p: np.linalg.norm(p, axis=-1) < radius, radius)[0]


def inspect_ok(args, capsys):
    code, out, err = run_cli(args, capsys)
    assert code == 0, err
    return out


@pytest.mark.parametrize("fmt", ["npy", "tif", "raw", "nrrd"])
def test_formats_give_the_same_grain(tmp_path, fmt, capsys):
    mask = ball().astype(np.uint8)
    path = tmp_path / f"ball.{fmt}"
    extra = []
    if fmt == "npy":
        np.save(path, mask)
    elif fmt == "tif":
        import tifffile

        tifffile.imwrite(path, mask)
    elif fmt == "raw":
        mask.tofile(path)
        extra = ["--shape", ",".join(map(str, mask.shape)), "--dtype", "uint8"]
    else:
        import nrrd

        nrrd.write(str(path), mask)
    rec = json.loads(inspect_ok(["grain", "inspect", str(path), "--voxel-size", "1e-3", "--json", *extra], capsys))
    assert rec["voxel_count"] == int(mask.sum())
    assert rec["volume"] == pytest.approx(4 / 3 * np.pi * 8**3 * 1e-9, rel=0.02)
    assert rec["mass"] == pytest.approx(1000 * rec["volume"])
    assert len(rec["principal_axes"]) == 3 and rec["node_count"] > 100


def test_labelled_volume_and_label_option(tmp_path, capsys):
    a, b = ball(6), ball(9)
    vol = np.zeros((46, 26, 26), np.int32)
    vol[1:1 + a.shape[0], 1:1 + a.shape[1], 1:1 + a.shape[2]][a] = 3
    vol[18:18 + b.shape[0], 0:b.shape[1], 0:b.shape[2]][b] = 7
    path = tmp_path / "labels.npy"
    np.save(path, vol)
    recs = json.loads(inspect_ok(["grain", "inspect", str(path), "--voxel-size", "1e-3", "--json"], capsys))
    assert [r["label"] for r in recs] == [3, 7]
    one = json.loads(inspect_ok(["grain", "inspect", str(path), "--voxel-size", "1e-3", "--json", "--label", "7"], capsys))
    assert one["voxel_count"] == int(b.sum())
    code, _, err = run_cli(["grain", "inspect", str(path), "--voxel-size", "1e-3", "--label", "5"], capsys)
    assert code == 2 and "label 5 does not exist" in err and str(path) in err
    assert "Traceback" not in err


def test_greyscale_volume_is_thresholded_and_split():
    rng = np.random.default_rng(3)
    img = np.full((60, 40, 40), 1000.0)
    c = np.arange(60) + 0.5
    X, Y, Z = np.meshgrid(c, np.arange(40) + 0.5, np.arange(40) + 0.5, indexing="ij")
    for cx in (14.0, 31.0, 48.0):  # three touching balls in a row, the middle one overlapping
        img[(X - cx) ** 2 + (Y - 20) ** 2 + (Z - 20) ** 2 < 8.5**2] = 3000.0
    img[(X - 3) ** 2 + (Y - 3) ** 2 + (Z - 3) ** 2 < 5**2] = 3000.0  # cut by the border
    img += rng.normal(0, 150, img.shape)
    assert detect_kind(img) == "greyscale"
    seg = segment(img, "synthetic", "auto")
    assert seg.kind == "greyscale"
    assert seg.label_ids().size == 3
    assert len(seg.dropped_border) == 1
    assert any("Otsu" in n for n in seg.notes)


def test_kind_detection():
    m = ball()
    assert detect_kind(m) == "binary"
    assert detect_kind(m.astype(np.uint8) * 5) == "binary"
    assert detect_kind(m.astype(np.int32) * 4) in ("binary",)
    lab = np.zeros((20, 20, 20), np.int32)
    lab[2:8] = 1
    lab[10:18] = 2
    assert detect_kind(lab) == "labels"


@pytest.mark.parametrize("case", ["missing", "empty", "unreadable", "dtype", "full", "negative", "rawsize", "nodims"])
def test_bad_input_one_line_error(tmp_path, case, capsys):
    path = tmp_path / "img.npy"
    args = ["grain", "inspect", str(path), "--voxel-size", "1e-3"]
    expect = {
        "missing": "file not found",
        "empty": "empty mask",
        "unreadable": "unreadable",
        "dtype": "dtype",
        "full": "touches every face",
        "negative": "voxel size must be a positive",
        "rawsize": "bytes but shape",
        "nodims": "expected a 3D volume",
    }[case]
    if case == "empty":
        np.save(path, np.zeros((10, 10, 10), bool))
    elif case == "unreadable":
        path.write_bytes(b"this is not a numpy file")
    elif case == "dtype":
        np.save(path, np.zeros((10, 10, 10), complex))
    elif case == "full":
        np.save(path, np.ones((10, 10, 10), bool))
    elif case == "negative":
        np.save(path, ball())
        args = ["grain", "inspect", str(path), "--voxel-size", "-0.001"]
    elif case == "rawsize":
        path = tmp_path / "img.raw"
        path.write_bytes(b"\0" * 999)
        args = ["grain", "inspect", str(path), "--voxel-size", "1e-3", "--shape", "10,10,10", "--dtype", "uint8"]
    elif case == "nodims":
        np.save(path, np.zeros((10, 10), bool))
    code, out, err = run_cli(args, capsys)
    assert code == 2
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("sphidem: error:")]
    assert len(lines) == 1 and expect in lines[0] and str(path) in lines[0], err
    assert "Traceback" not in err


def test_plot_option(tmp_path, capsys):
    path = tmp_path / "ball.npy"
    np.save(path, ball())
    png = tmp_path / "ball.png"
    inspect_ok(["grain", "inspect", str(path), "--voxel-size", "1e-3", "--plot", str(png)], capsys)
    assert png.stat().st_size > 10_000


def test_ct_sample_cli_json(capsys):
    recs = json.loads(inspect_ok(["grain", "inspect", "ct-sample", "--json"], capsys))
    assert len(recs) == len(library.ct_sample_segmentation().label_ids())
    r = recs[0]
    for key in ("volume", "mass", "center_of_mass", "inertia", "principal_moments", "principal_axes",
                "voxel_count", "node_count", "bounding_radius"):
        assert key in r
    assert r["principal_moments"] == sorted(r["principal_moments"])
