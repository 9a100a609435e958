"""Reading 3D images of grains: ``.npy``, TIFF stacks, raw binary and NRRD.

Every reader returns a 3D numpy array indexed ``[i, j, k]`` along the image axes x, y, z
(the array's own axis order; voxel ``i`` is centred at ``(i + 0.5)·voxel_size``). Problems are
reported as :class:`sphidem.errors.InputError` naming the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError

SUFFIXES = (".npy", ".tif", ".tiff", ".raw", ".nrrd", ".nhdr")

_ACCEPTED_KINDS = "bool, integer or float"


def read_image(
    path: str | Path,
    raw_shape: tuple[int, int, int] | None = None,
    raw_dtype: str | None = None,
) -> np.ndarray:
    """Read a 3D image from ``path``; raw files need ``raw_shape`` and ``raw_dtype``."""
    path = Path(path)
    if not path.exists():
        raise InputError(path, "file not found")
    if not path.is_file():
        raise InputError(path, "not a file")
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(path, f"unknown image format '{suffix}', expected one of {', '.join(SUFFIXES)}")
    try:
        if suffix == ".npy":
            image = np.load(path, allow_pickle=False)
        elif suffix in (".tif", ".tiff"):
            import tifffile

            image = tifffile.imread(path)
        elif suffix in (".nrrd", ".nhdr"):
            import nrrd

            image, _ = nrrd.read(str(path))
        else:
            image = _read_raw(path, raw_shape, raw_dtype)
    except InputError:
        raise
    except Exception as exc:  # the readers raise many types; all mean "unreadable"
        raise InputError(path, f"unreadable {suffix} file ({type(exc).__name__}: {exc})") from None
    return check_image(image, path)


def _read_raw(path: Path, shape, dtype) -> np.ndarray:
    if shape is None or dtype is None:
        raise InputError(path, "a raw file needs its shape (--shape NX,NY,NZ) and dtype (--dtype uint8, ...)")
    try:
        dt = np.dtype(dtype)
    except TypeError:
        raise InputError(path, f"unknown dtype '{dtype}'", field="dtype") from None
    shape = tuple(int(n) for n in shape)
    if len(shape) != 3 or min(shape) < 1:
        raise InputError(path, f"shape must be three positive integers, got {shape}", field="shape")
    expected = int(np.prod(shape)) * dt.itemsize
    size = path.stat().st_size
    if size != expected:
        raise InputError(
            path, f"file has {size} bytes but shape {shape} of {dt.name} needs {expected}"
        )
    return np.fromfile(path, dtype=dt).reshape(shape)


def check_image(image, source) -> np.ndarray:
    """Check that ``image`` is a non-empty 3D array of a usable dtype and finite values."""
    image = np.asarray(image)
    if image.dtype.kind not in "biuf":
        raise InputError(source, f"image dtype {image.dtype} is not usable, expected {_ACCEPTED_KINDS}")
    if image.ndim != 3:
        raise InputError(source, f"image has {image.ndim} dimensions with shape {image.shape}, expected a 3D volume")
    if min(image.shape) < 2:
        raise InputError(source, f"image shape {image.shape} is too small, expected at least 2 voxels per axis")
    if image.dtype.kind == "f" and not np.all(np.isfinite(image)):
        raise InputError(source, "image holds NaN or infinite values")
    return image
