"""VTK XML PolyData (.vtp) particle snapshots and a ParaView .pvd time index.

Binary inline data: each array is base64 of [UInt64 byte count][raw little-endian bytes]
(``header_type="UInt64"``), one vertex cell per particle.
"""

import base64
import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

_VTK_TYPES = {np.dtype("float64"): "Float64", np.dtype("float32"): "Float32",
              np.dtype("int64"): "Int64", np.dtype("int32"): "Int32"}


def _encode(a):
    a = np.ascontiguousarray(a)
    a = a.astype(a.dtype.newbyteorder("<"), copy=False)
    raw = a.tobytes()
    return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")


def _array(name, a):
    a = np.asarray(a)
    ncomp = 1 if a.ndim == 1 else a.shape[1]
    return (f'<DataArray type="{_VTK_TYPES[a.dtype]}" Name={quoteattr(name)} '
            f'NumberOfComponents="{ncomp}" format="binary">{_encode(a)}</DataArray>\n')


def write_vtp(path, points, point_data):
    """Write particles ``points`` (N,3) with ``point_data`` {name: (N,) or (N,3) array}."""
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    n = pts.shape[0]
    conn = np.arange(n, dtype=np.int64)
    offs = np.arange(1, n + 1, dtype=np.int64)
    parts = ['<?xml version="1.0"?>\n',
             '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
             'header_type="UInt64">\n<PolyData>\n',
             f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
             'NumberOfStrips="0" NumberOfPolys="0">\n<PointData>\n']
    for name, a in point_data.items():
        a = np.asarray(a)
        if a.dtype not in _VTK_TYPES:
            a = a.astype(np.float64)
        parts.append(_array(name, a))
    parts += ["</PointData>\n<Points>\n", _array("Points", pts), "</Points>\n<Verts>\n",
              _array("connectivity", conn), _array("offsets", offs),
              "</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n"]
    with open(path, "w") as f:
        f.write("".join(parts))


def write_pvd(path, entries):
    """Write a .pvd collection: ``entries`` = [(time s, file name relative to the .pvd)]."""
    lines = ['<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n']
    for t, fname in entries:
        lines.append(f'<DataSet timestep="{t:.9g}" part="0" file={quoteattr(fname)}/>\n')
    lines.append("</Collection>\n</VTKFile>\n")
    with open(path, "w") as f:
        f.write("".join(lines))


def read_pvd(path):
    """The entries of a .pvd collection: [(time s, Path of the file)]; [] if there is no such file."""
    import xml.etree.ElementTree as ET
    path = Path(path)
    if not path.exists():
        return []
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]


def read_vtp(path):
    """Read back a file written by :func:`write_vtp`: (points (N,3), {name: array})."""
    import xml.etree.ElementTree as ET
    root = ET.parse(path).getroot()
    rev = {v: k for k, v in _VTK_TYPES.items()}

    def decode(el):
        raw = base64.b64decode(el.text.strip())
        nbytes = int(np.frombuffer(raw[:8], "<u8")[0])
        a = np.frombuffer(raw[8:8 + nbytes], dtype=rev[el.get("type")].newbyteorder("<"))
        nc = int(el.get("NumberOfComponents", "1"))
        return a.reshape(-1, nc) if nc > 1 else a

    piece = root.find("PolyData/Piece")
    pts = decode(piece.find("Points/DataArray"))
    data = {el.get("Name"): decode(el) for el in piece.find("PointData")}
    return pts, data


class VtkWriter:
    """Fluid snapshots ``fluid_NNNNN.vtp`` (velocity, pressure, density, id) and ``fluid.pvd``."""

    def __init__(self, out_dir, prefix="fluid"):
        self.out_dir = out_dir
        self.prefix = prefix
        self.entries = []
        os.makedirs(out_dir, exist_ok=True)

    def __call__(self, system):
        name = f"{self.prefix}_{len(self.entries):05d}.vtp"
        write_vtp(os.path.join(self.out_dir, name), system.state.fluid_x,
                  {"velocity": system.state.fluid_v, "pressure": system.fluid_pressure(),
                   "density": system.state.fluid_rho, "id": system.state.fluid_id})
        self.entries.append((system.state.t, name))
        write_pvd(os.path.join(self.out_dir, f"{self.prefix}.pvd"), self.entries)
