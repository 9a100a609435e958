"""From an image to grain labels: binary masks, labelled volumes, greyscale CT volumes.

A greyscale CT volume is split the standard way of granular image analysis (e.g. spam,
Andò et al.): Otsu threshold → solid mask; Euclidean distance map of the solid; its local
maxima (at least ``min_distance`` voxels apart) seed a watershed of the negated distance map
inside the solid; labels touching the image border are cut grains and are dropped, and so are
fragments of fewer than ``min_voxels`` voxels. The defaults (``min_distance`` 6 voxels) split
the shipped CT sample into ≈360 labels, ≈130 of them whole grains. Each choice is logged.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..errors import InputError

log = logging.getLogger(__name__)

KINDS = ("auto", "binary", "labels", "greyscale")


@dataclass
class Segmentation:
    """Labels of the whole grains of an image and how they were obtained."""

    labels: np.ndarray
    """(nx, ny, nz) int32, 0 = background, 1..n = grains."""
    kind: str
    """How the input was read: 'binary', 'labels' or 'greyscale'."""
    notes: list[str] = field(default_factory=list)
    """The choices made (threshold, seeds, dropped labels), in words."""
    dropped_border: list[int] = field(default_factory=list)
    """Labels dropped because they touch the image border (greyscale input)."""

    def label_ids(self) -> np.ndarray:
        ids = np.unique(self.labels)
        return ids[ids != 0]


def detect_kind(image: np.ndarray) -> str:
    """Guess how to read ``image``: 'binary', 'labels' or 'greyscale'.

    bool or two values with 0 → binary; float with more than two values → greyscale; integer
    with more than two values → labels when most voxels equal all their +x neighbours (labelled
    regions are piecewise constant), greyscale otherwise (CT noise makes neighbours differ).
    """
    if image.dtype == bool:
        return "binary"
    values = np.unique(image[::2, ::2, ::2]) if image.size > 10**6 else np.unique(image)
    if values.size <= 2 and (values.min() == 0 or image.dtype.kind == "f"):
        if np.unique(image).size <= 2:
            return "binary"
    if image.dtype.kind == "f":
        return "greyscale"
    same = np.mean(image[1:] == image[:-1])
    return "labels" if same > 0.7 else "greyscale"


def segment(image: np.ndarray, source, kind: str = "auto", min_distance: int = 6,
            min_voxels: int = 100) -> Segmentation:
    """Turn ``image`` into grain labels according to ``kind`` (see :data:`KINDS`)."""
    if kind not in KINDS:
        raise InputError(source, f"unknown image kind '{kind}', expected one of {', '.join(KINDS)}", field="kind")
    if kind == "auto":
        kind = detect_kind(image)
        log.info("%s: read as a %s image", source, kind)
    if kind == "binary":
        values = np.unique(image)
        if values.size > 2:
            raise InputError(source, f"a binary mask must hold two values, found {values.size}")
        mask = image > values.min() if values.size == 2 else image.astype(bool)
        if image.dtype == bool:
            mask = image
        if not mask.any():
            raise InputError(source, "empty mask: no voxel belongs to a grain")
        return Segmentation(mask.astype(np.int32), "binary", ["binary mask: one grain"])
    if kind == "labels":
        if image.dtype.kind not in "iub":
            raise InputError(source, f"a labelled volume must be of integer dtype, got {image.dtype}")
        if image.min() < 0:
            raise InputError(source, "a labelled volume must hold labels >= 0 (0 = background)")
        labels = image.astype(np.int32)
        if not labels.any():
            raise InputError(source, "empty labelled volume: every voxel is 0 (background)")
        return Segmentation(labels, "labels", [f"labelled volume: {np.unique(labels).size - 1} labels"])
    return _segment_greyscale(image, source, min_distance, min_voxels)


def _segment_greyscale(image: np.ndarray, source, min_distance: int, min_voxels: int) -> Segmentation:
    from skimage.feature import peak_local_max
    from skimage.filters import threshold_otsu
    from skimage.segmentation import watershed

    notes = []
    if np.ptp(image) == 0:
        raise InputError(source, "greyscale volume is constant: nothing to threshold")
    threshold = float(threshold_otsu(image))
    solid = image > threshold
    notes.append(f"Otsu threshold {threshold:g}: {solid.mean():.1%} of voxels solid")
    if not solid.any():
        raise InputError(source, "empty mask after thresholding")
    distance = ndimage.distance_transform_edt(solid)
    seeds = peak_local_max(distance, min_distance=min_distance, labels=ndimage.label(solid)[0], exclude_border=False)
    markers = np.zeros(image.shape, dtype=np.int32)
    markers[tuple(seeds.T)] = np.arange(1, len(seeds) + 1)
    labels = watershed(-distance, markers, mask=solid).astype(np.int32)
    notes.append(f"watershed from {len(seeds)} distance-map maxima at least {min_distance} voxels apart")
    border = np.unique(
        np.concatenate(
            [labels[0].ravel(), labels[-1].ravel(), labels[:, 0].ravel(), labels[:, -1].ravel(),
             labels[:, :, 0].ravel(), labels[:, :, -1].ravel()]
        )
    )
    border = [int(b) for b in border if b != 0]
    labels[np.isin(labels, border)] = 0
    counts = np.bincount(labels.ravel())
    small = [int(x) for x in np.nonzero((counts < min_voxels) & (counts > 0))[0] if x != 0]
    labels[np.isin(labels, small)] = 0
    # renumber the kept grains 1..n in order of their first label
    kept = np.unique(labels)
    kept = kept[kept != 0]
    lut = np.zeros(labels.max() + 1, dtype=np.int32)
    lut[kept] = np.arange(1, kept.size + 1)
    labels = lut[labels]
    notes.append(f"dropped {len(border)} grains cut by the image border and {len(small)} fragments of "
                 f"fewer than {min_voxels} voxels; {kept.size} whole grains kept")
    for note in notes:
        log.info("%s: %s", source, note)
    if kept.size == 0:
        raise InputError(source, "no whole grain: every grain found touches the image border")
    return Segmentation(labels, "greyscale", notes, border)
