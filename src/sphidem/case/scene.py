"""From a validated case to the DEM Model and its initial State (the scene builder)."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..dem import DemParameters, box_walls, build_model, initial_state
from ..errors import InputError
from ..grains import library, shapes
from .pack import place_pack
from .schema import Case, GrainLattice, GrainSpec

log = logging.getLogger(__name__)


@dataclass
class Scene:
    model: object
    state: object
    grain_names: list
    fluid: object = None
    settle_report: dict = None
    """what the settling of a [pack] did (None: no settling)"""


def _shape_of(spec: GrainSpec, source: str, base: Path | None, index: int):
    where = f"grains.{index}"
    try:
        if spec.shape == "sphere":
            s = shapes.sphere(spec.radius, spec.density, node_spacing=spec.node_spacing, node_count=spec.node_count)
        elif spec.shape == "box":
            s = shapes.box(spec.size, spec.density, node_spacing=spec.node_spacing, node_count=spec.node_count)
        elif spec.shape == "ellipsoid":
            s = shapes.ellipsoid(spec.semi_axes, spec.density, node_spacing=spec.node_spacing, node_count=spec.node_count)
        elif spec.shape == "mesh":
            s = shapes.mesh(_resolve(spec.file, base), spec.density, spec.mesh_scale, node_spacing=spec.node_spacing,
                            node_count=spec.node_count)
        elif spec.shape == "image":
            _, grains = library.grains_from_image(_resolve(spec.file, base), spec.voxel_size, spec.density, spec.label,
                                                  node_spacing=spec.node_spacing, node_count=spec.node_count)
            if len(grains) != 1:
                raise InputError(source, f"the image holds {len(grains)} grains: pick one with 'label'", field=f"{where}.label")
            s = grains[0].shape
        else:
            vs = spec.voxel_size or library.CT_SAMPLE_VOXEL_SIZE
            label = spec.label or 1
            s = library.ct_sample(vs, spec.density, label, node_spacing=spec.node_spacing, node_count=spec.node_count)[0].shape
    except InputError as exc:
        raise InputError(source, f"{exc}", field=where) from None
    if spec.volume is not None:
        s = s.scaled_to(volume=spec.volume)
    elif spec.equivalent_radius is not None:
        s = s.scaled_to(equivalent_radius=spec.equivalent_radius)
    return s


def _resolve(file: str, base: Path | None) -> Path:
    p = Path(file)
    return p if p.is_absolute() or base is None else base / p


def _lattice(spec: GrainLattice, source: str, index: int):
    """Shapes, positions and random orientations of a lattice of CT grains."""
    rng = np.random.default_rng(spec.seed)
    labels = library.ct_sample_segmentation().label_ids()
    picks = sorted(int(k) for k in rng.choice(labels, size=min(spec.shapes, len(labels)), replace=False))
    pool = [library.ct_sample(spec.voxel_size, spec.density, label=k, node_spacing=spec.node_spacing)[0].shape
            for k in picks]
    if spec.equivalent_radius is not None:
        pool = [s.scaled_to(equivalent_radius=spec.equivalent_radius) for s in pool]
    spacing = 2.0 * max(s.bounding_radius for s in pool) * 1.05
    lo = np.asarray(spec.region_min, float)
    hi = np.asarray(spec.region_max, float)
    n_axis = np.floor((hi - lo - spacing) / spacing).astype(int) + 1
    if np.any(n_axis < 1) or np.prod(n_axis) < spec.count:
        raise InputError(source, f"the region holds {int(np.prod(np.maximum(n_axis, 0)))} lattice sites of "
                         f"{spacing:.4g} m for these grains, {spec.count} asked", field=f"grain_lattice.{index}.count")
    sites = np.stack(np.meshgrid(*[lo[a] + spacing / 2 + spacing * np.arange(n_axis[a]) for a in range(3)],
                                 indexing="ij"), axis=-1).reshape(-1, 3)
    sites = sites[np.lexsort((sites[:, 0], sites[:, 1], sites[:, 2]))][: spec.count]  # fill from the bottom
    which = rng.integers(0, len(pool), size=spec.count)
    quats = []
    for _ in range(spec.count):
        q = rng.normal(size=4)
        quats.append(q / np.linalg.norm(q) * np.sign(q[0] or 1.0))
    return pool, which, sites, np.array(quats)


def build_scene(case: Case, source: str, base: Path | None, parallel: bool | None = None) -> Scene:
    """Shapes, model and initial state of a DEM case."""
    shape_list, grain_shape, x, q, v, w, fixed, names = [], [], [], [], [], [], [], []
    for i, spec in enumerate(case.grains):
        shape_list.append(_shape_of(spec, source, base, i))
        grain_shape.append(len(shape_list) - 1)
        x.append(spec.position)
        q.append(spec.orientation)
        v.append(spec.velocity)
        w.append(spec.angular_velocity)
        fixed.append(spec.fixed)
        names.append(shape_list[-1].name)
    def add_group(pool, which, sites, quats, prefix=""):
        offset = len(shape_list)
        shape_list.extend(pool)
        for n in range(len(sites)):
            grain_shape.append(offset + int(which[n]))
            x.append(sites[n])
            q.append(quats[n])
            v.append((0.0, 0.0, 0.0))
            w.append((0.0, 0.0, 0.0))
            fixed.append(False)
            names.append(prefix + pool[int(which[n])].name)

    for k, lat in enumerate(case.grain_lattice):
        add_group(*_lattice(lat, source, k))
    if case.pack is not None:
        add_group(*place_pack(case.pack, case.domain.size, source), prefix=f"{case.pack.shape}:")
    if not shape_list:
        return Scene(None, None, [])
    d = case.dem
    params = DemParameters(kn=d.kn, kt=d.kt, friction=d.friction, wall_friction=d.wall_friction,
                           restitution=d.restitution, per_area=d.per_area, gravity=tuple(d.gravity),
                           damping=d.damping, damping_coefficient=d.damping_coefficient, dt=d.dt,
                           dt_safety=d.dt_safety)
    walls = box_walls(case.domain.size, open_top=case.domain.open_top)
    model = build_model(shape_list, grain_shape, params, walls=walls, fixed=fixed)
    state = initial_state(model, x, q, v, w)
    return Scene(model, state, names)


__all__ = ["Scene", "build_scene"]
