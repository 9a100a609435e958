"""Grain libraries: the grains of an image file, and the shipped real CT sample.

``grains_from_image`` reads a file, labels it (see :mod:`segmentation`) and builds one
:class:`GrainShape` per label; ``ct_sample`` does the same for ``data/ct/snow.tif`` (a real
X-ray CT volume of a granular sample, GPL-3.0-or-later, see the README beside it).
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..errors import InputError
from .grain_shape import DEFAULT_SIGMA, GrainShape, from_mask
from .image_io import read_image
from .segmentation import Segmentation, segment

log = logging.getLogger(__name__)

CT_SAMPLE_VOXEL_SIZE = 1.0e-4
"""m: nominal voxel size given to the CT sample (not recorded in the file; grains ≈ 15 voxels)."""


@dataclass
class LabelledGrain:
    label: int
    shape: GrainShape
    touches_border: bool


def ct_sample_path() -> Path:
    """Path of the shipped CT volume ``snow.tif``."""
    return Path(str(resources.files("sphidem") / "data" / "ct" / "snow.tif"))


def check_voxel_size(voxel_size: float, source) -> float:
    if voxel_size is None or not np.isfinite(voxel_size) or voxel_size <= 0:
        raise InputError(source, f"voxel size must be a positive length in metres, got {voxel_size}",
                         field="voxel_size")
    return float(voxel_size)


def build_grains(seg: Segmentation, source, voxel_size: float, density: float = 1000.0,
                 label: int | None = None, sigma: float = DEFAULT_SIGMA,
                 node_spacing: float | None = None, node_count: int | None = None) -> list[LabelledGrain]:
    """One grain per label of ``seg`` (or only ``label``)."""
    voxel_size = check_voxel_size(voxel_size, source)
    if density is None or not np.isfinite(density) or density <= 0:
        raise InputError(source, f"density must be positive (kg/m³), got {density}", field="density")
    labels = seg.labels
    present = seg.label_ids()
    if label is not None:
        if label not in set(present.tolist()):
            shown = ", ".join(str(x) for x in present[:10]) + (", ..." if present.size > 10 else "")
            raise InputError(source, f"label {label} does not exist; labels present: {shown}", field="label")
        wanted = [int(label)]
    else:
        wanted = [int(x) for x in present]
    slices = ndimage.find_objects(labels)
    out = []
    for lab in wanted:
        sl = slices[lab - 1]
        mask = labels[sl] == lab
        touches = [s.start == 0 or s.stop == n for s, n in zip(sl, labels.shape)]
        faces = sum(int(sl[a].start == 0) + int(sl[a].stop == labels.shape[a]) for a in range(3))
        if faces == 6:
            raise InputError(source, f"grain {lab} touches every face of the image: it is cut by the "
                             "image border on all sides and has no outside to measure", field="label")
        if any(touches):
            log.warning("%s: grain %d touches the image border: its cut faces are treated as surface",
                        source, lab)
        offset = [s.start for s in sl]
        shape = from_mask(mask, voxel_size, density, name=f"{Path(str(source)).stem}:{lab}", sigma=sigma,
                          offset=offset, node_spacing=node_spacing, node_count=node_count)
        shape.voxel_count = int(mask.sum())
        out.append(LabelledGrain(lab, shape, any(touches)))
    return out


def grains_from_image(path, voxel_size: float, density: float = 1000.0, label: int | None = None,
                      kind: str = "auto", raw_shape=None, raw_dtype=None, sigma: float = DEFAULT_SIGMA,
                      node_spacing: float | None = None, node_count: int | None = None):
    """Read an image file and build its grains: (segmentation, [LabelledGrain, ...])."""
    check_voxel_size(voxel_size, path)
    image = read_image(path, raw_shape, raw_dtype)
    seg = segment(image, path, kind)
    return seg, build_grains(seg, path, voxel_size, density, label, sigma, node_spacing, node_count)


@functools.lru_cache(maxsize=1)
def ct_sample_segmentation() -> Segmentation:
    """The CT sample split into whole grains (threshold + watershed, border grains dropped)."""
    path = ct_sample_path()
    return segment(read_image(path), path, "greyscale")


def ct_sample(voxel_size: float = CT_SAMPLE_VOXEL_SIZE, density: float = 1000.0,
              label: int | None = None, sigma: float = DEFAULT_SIGMA,
              node_spacing: float | None = None, node_count: int | None = None) -> list[LabelledGrain]:
    """The whole grains of the shipped CT sample as a grain library."""
    return build_grains(ct_sample_segmentation(), "ct-sample", voxel_size, density, label, sigma,
                        node_spacing, node_count)
