"""The picture of a run's final state, ``final.png`` (DESIGN §8-9).

Left: the tank in 3D at its real proportions (equal aspect in metres), the fluid particles as a
translucent scatter coloured by speed, every grain as a shaded surface in its own colour, and a
horizontal colour bar for the fluid speed under the 3D view. Right: the energy history read from
``run_dir/energy.csv``.
"""

from __future__ import annotations

import colorsys
from pathlib import Path

import numpy as np

from ..dem.rigid_motion import rotation_matrices

MAX_FLUID_POINTS = 40_000
"""fluid particles drawn at most (an even subsample)"""
MAX_GRAIN_FACES = 30_000
"""triangles drawn for all grains together; meshes are coarsened (vertex clustering) to fit"""
MIN_FACES_PER_GRAIN = 60
VIEW = {"elev": 24.0, "azim": -58.0}
"""camera: the length of the tank runs across the picture, the water and the bed are seen from
above, the z axis stands on the left"""
LIGHT = np.array([-0.35, -0.55, 0.76])
"""towards the light (world frame): from above, on the camera's side"""
FLUID_ALPHA = (0.35, 0.16)
"""opacity of the fluid behind / in front of the grains"""
HEIGHT_IN = 5.8
"""figure height (inches); the 3D panel's width follows the tank's projected proportions"""
ENERGY_IN = 4.1
"""energy panel width (inches)"""
LABEL_ROOM_IN = 1.5
"""width (inches) of the 3D axes kept free for the tick and axis labels beside the tank"""
LEFT_IN = 0.35
"""margin (inches) left of the 3D axes, for the z label"""
VIEW_HALF = 0.095
"""half the height of a 3D axes in its 2D view coordinates (matplotlib's fixed view limits)"""
FIT_HALF_HEIGHT = 0.072
"""the projected tank fills this much of VIEW_HALF vertically; the rest is for labels"""


def picture(run_dir: Path, model, state, domain_size, title: str, fluid=None, t=None) -> Path:
    """Write ``run_dir/final.png``: fluid particles (coloured by speed) and every grain's surface
    in the tank, and the energy history beside it. ``model`` None: a fluid-only run; ``fluid``
    None: a dry run. Returns the path of the PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import ticker

    if t is None:
        t = state.t if state is not None else (fluid.state.t if fluid is not None else 0.0)
    lx, ly, lz = (float(v) for v in domain_size)
    n_fluid = 0 if fluid is None else int(fluid.n_fluid)
    n_grains = 0 if model is None or state is None else int(model.n_grains)

    # layout in inches, fixed spots: 3D view left, its colour bar under it, energy panel right
    fig = plt.figure(figsize=(13.0, HEIGHT_IN))
    bottom, height = 0.13, 0.80
    ax = fig.add_axes((0.0, bottom, 0.6, height), projection="3d")
    _set_view(ax, lx, ly, lz)
    hx, hy = _projected_half(ax, lx, ly, lz)
    h3 = height * HEIGHT_IN
    zoom = FIT_HALF_HEIGHT / hy
    w3 = float(np.clip(2 * hx * zoom * h3 / (2 * VIEW_HALF) + LABEL_ROOM_IN + LEFT_IN, 4.8, 8.4))
    zoom = min(zoom, (w3 - LEFT_IN - LABEL_ROOM_IN) * 2 * VIEW_HALF / (2 * hx * h3))
    width = w3 + 0.75 + ENERGY_IN + 0.3
    fig.set_size_inches(width, HEIGHT_IN)
    ax.set_position((LEFT_IN / width, bottom, (w3 - LEFT_IN) / width, height))
    ax.set_box_aspect(_aspect(lx, ly, lz), zoom=zoom)
    # the 3D axes clip to a centred square; the tank is fitted to the whole panel instead, so
    # nothing drawn in it is clipped
    ax.computed_zorder = False  # layers by zorder: fluid behind grains, grains, fluid in front

    grains = _grain_surfaces(model, state) if n_grains else None
    if n_fluid:
        sc = _draw_fluid(ax, fluid, grains)
        cw = min(0.62 * w3, 4.2)
        cax = fig.add_axes(((w3 + LEFT_IN - cw) / 2 / width, 0.075, cw / width, 0.022))
        cb = fig.colorbar(sc, cax=cax, orientation="horizontal")
        cb.solids.set_alpha(1.0)
        cb.set_label("fluid speed (m/s)", fontsize=9, labelpad=2)
        cb.ax.tick_params(labelsize=8)
        cb.ax.xaxis.set_major_locator(ticker.MaxNLocator(5))
    if grains is not None:
        _draw_grains(ax, grains)
    for xs, ys, zs in _box_edges(lx, ly, lz):
        ax.plot(xs, ys, zs, color="0.35", lw=0.8, zorder=0, clip_on=False)
    _style_axes(ax, ticker, lx, ly, lz)

    parts = [f"t = {t:.4g} s", f"{n_grains} grain{'' if n_grains == 1 else 's'}"]
    if n_fluid:
        parts.append(f"{n_fluid:,} fluid particles")
    mid = 0.5 * (w3 + LEFT_IN) / width
    fig.text(mid, 0.965, title, ha="center", va="top", fontsize=12, weight="bold")
    fig.text(mid, 0.925, ",  ".join(parts), ha="center", va="top", fontsize=9.5, color="0.25")

    ax2 = fig.add_axes(((w3 + 0.75) / width, 0.15, ENERGY_IN / width, 0.74))
    _energy_panel(ax2, Path(run_dir) / "energy.csv", model, fluid)

    out = Path(run_dir) / "final.png"
    fig.savefig(out, dpi=110, facecolor="white")
    plt.close(fig)
    return out


# --- the 3D view -----------------------------------------------------------------------------

def _set_view(ax, lx, ly, lz) -> None:
    """Equal aspect in metres (the tank's real proportions) and the camera."""
    ax.set_xlim(0.0, lx)
    ax.set_ylim(0.0, ly)
    ax.set_zlim(0.0, lz)
    ax.autoscale(enable=False)  # what is drawn later must not widen the tank
    ax.view_init(**VIEW)
    ax.set_box_aspect(_aspect(lx, ly, lz))


def _aspect(lx, ly, lz):
    return tuple(np.array([lx, ly, lz]) / max(lx, ly, lz))


def _projected_half(ax, lx, ly, lz):
    """Half extents of the projected tank in 2D view coordinates at zoom 1."""
    from mpl_toolkits.mplot3d import proj3d

    c = np.array([[i * lx, j * ly, k * lz] for i in (0, 1) for j in (0, 1) for k in (0, 1)]).T
    px, py, _ = proj3d.proj_transform(c[0], c[1], c[2], ax.get_proj())
    return max(float(np.abs(px).max()), 1e-9), max(float(np.abs(py).max()), 1e-9)


def _style_axes(ax, ticker, lx, ly, lz) -> None:
    """Few well-spaced ticks on the short axes, labels clear of the ticks."""
    ax.set_xlim(0.0, lx)
    ax.set_ylim(0.0, ly)
    ax.set_zlim(0.0, lz)
    longest = max(lx, ly, lz)
    x_ends_at_lx = False
    for axis, length in ((ax.xaxis, lx), (ax.yaxis, ly), (ax.zaxis, lz)):
        frac = length / longest
        nbins = 4 if frac > 0.6 else (3 if frac > 0.3 else 2)
        ticks = ticker.MaxNLocator(nbins, steps=[1, 2, 2.5, 5, 10]).tick_values(0.0, length)
        ticks = ticks[(ticks >= -1e-9 * length) & (ticks <= length * (1 + 1e-9))]
        if axis is ax.xaxis:
            x_ends_at_lx = bool(len(ticks)) and abs(ticks[-1] - lx) <= 1e-9 * lx
        elif axis is ax.yaxis and x_ends_at_lx:  # y = 0 shares its corner with x = lx: one label only
            ticks = ticks[ticks > 1e-9 * length]
        axis.set_major_locator(ticker.FixedLocator(ticks))
        axis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        axis.set_pane_color((0.97, 0.97, 0.97, 1.0))
    ax.zaxis.set_ticks_position("lower")  # the z axis on the left, away from the y ticks
    ax.zaxis.set_label_position("lower")
    ax.tick_params(labelsize=8, pad=1)
    pad = {name: 4 + 10 * min(1.0, length / longest) for name, length in (("x", lx), ("y", ly), ("z", lz))}
    ax.set_xlabel("x (m)", fontsize=9, labelpad=pad["x"])
    ax.set_ylabel("y (m)", fontsize=9, labelpad=pad["y"])
    ax.zaxis.set_rotate_label(False)
    ax.set_zlabel("z (m)", fontsize=9, labelpad=pad["z"] + 2, rotation=90)
    ax.grid(True, lw=0.4)


def _towards_camera() -> np.ndarray:
    e, a = np.radians(VIEW["elev"]), np.radians(VIEW["azim"])
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _draw_fluid(ax, fluid, grains):
    """Fluid particles coloured by speed. With grains, the particles nearer the camera than the
    grain they overlap on screen (within its bounding radius) are drawn over the grains, fainter, so submerged grains look
    submerged and stay visible; the rest are drawn behind them."""
    step = max(1, -(-int(fluid.n_fluid) // MAX_FLUID_POINTS))
    x = np.asarray(fluid.state.fluid_x)[::step]
    speed = np.linalg.norm(np.asarray(fluid.state.fluid_v)[::step], axis=1)
    style = dict(s=float(np.clip(3e4 / len(x), 0.8, 6.0)), cmap="viridis", linewidths=0, depthshade=False,
                 vmin=0.0, vmax=max(float(speed.max()), 1e-2))
    front = np.zeros(len(x), bool)
    if grains is not None and len(grains["centres"]):
        from scipy.spatial import cKDTree

        e = _towards_camera()
        u = np.cross(e, [0.0, 0.0, 1.0])
        u /= np.linalg.norm(u)
        v = np.cross(e, u)
        c = grains["centres"]
        dist, near = cKDTree(np.column_stack([c @ u, c @ v])).query(np.column_stack([x @ u, x @ v]))
        front = (x @ e > c[near] @ e) & (dist < grains["radii"][near])
    layers = []
    for mask, alpha, z in ((~front, FLUID_ALPHA[0], 1), (front, FLUID_ALPHA[1], 3)):
        if mask.any() or not layers:  # the first layer also carries the colour bar
            p = x[mask]
            layers.append(ax.scatter(p[:, 0], p[:, 1], p[:, 2], c=speed[mask], alpha=alpha, zorder=z, **style))
            layers[-1].set_clip_on(False)
    return layers[0]


# --- grains ----------------------------------------------------------------------------------

def _grain_surfaces(model, state):
    """World triangles and shaded face colours of every grain (meshes coarsened to fit
    MAX_GRAIN_FACES), plus node clouds for shapes without a surface mesh."""
    rot = rotation_matrices(state.q)
    n = int(model.n_grains)
    per_grain = max(MIN_FACES_PER_GRAIN, MAX_GRAIN_FACES // max(n, 1))
    light = LIGHT / np.linalg.norm(LIGHT)
    meshes = {}
    tris, colours, dots = [], [], []
    radii = np.zeros(n)
    for g in range(n):
        k = int(model.grain_shape[g])
        if k not in meshes:
            meshes[k] = _coarse_mesh(model.shapes[k], per_grain)
        base = _grain_colour(g)
        radii[g] = np.linalg.norm(np.asarray(model.shapes[k].nodes), axis=1).max(initial=0.0)
        if meshes[k] is None:  # no surface mesh: the surface nodes
            dots.append((state.x[g] + np.asarray(model.shapes[k].nodes) @ rot[g].T, base))
            continue
        verts, faces, normals = meshes[k]
        radii[g] = max(radii[g], float(np.linalg.norm(verts, axis=1).max()))
        tris.append((state.x[g] + verts @ rot[g].T)[faces])
        lam = np.abs((normals @ rot[g].T) @ light)  # two-sided Lambert plus ambient
        rgb = np.clip(base[None, :] * (0.38 + 0.62 * lam)[:, None], 0.0, 1.0)
        colours.append(np.column_stack([rgb, np.ones(len(rgb))]))
    return {"centres": np.asarray(state.x, float)[:n], "radii": radii, "tris": tris, "colours": colours,
            "dots": dots}


def _draw_grains(ax, grains) -> None:
    """All grains in one Poly3DCollection, so their faces are depth-sorted together."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if grains["tris"]:
        coll = Poly3DCollection(np.concatenate(grains["tris"]), facecolors=np.concatenate(grains["colours"]),
                                edgecolors="none", linewidths=0, zorder=2)
        coll.set_clip_on(False)
        ax.add_collection3d(coll)
    for p, base in grains["dots"]:
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=1.5, color=base, linewidths=0, zorder=2).set_clip_on(False)


def _grain_colour(g: int) -> np.ndarray:
    """Earth tones (reds, ochres, browns) that stand apart from the fluid's viridis; the
    golden-ratio walk keeps neighbouring ids apart."""
    phi = 0.618033988749895
    hue = 0.02 + 0.11 * ((g * phi) % 1.0)
    sat = 0.35 + 0.45 * ((g * phi * 2.0 + 0.3) % 1.0)
    val = 0.55 + 0.40 * ((g * phi * 3.0 + 0.6) % 1.0)
    return np.array(colorsys.hsv_to_rgb(hue, sat, val))


def _coarse_mesh(shape, max_faces: int):
    """(verts, faces, face normals) of the shape's surface mesh with at most about ``max_faces``
    triangles (vertex clustering on a grid), body frame; None where the shape has no mesh. The
    normals are smoothed over the vertices, so voxel staircases do not show as stripes."""
    mesh = getattr(shape, "surface_mesh", None)
    if mesh is None:
        return None
    verts, faces = np.asarray(mesh[0], float), np.asarray(mesh[1], np.int64)
    if len(faces) > max_faces:
        area = _face_normals(verts, faces, unit=False)
        h = np.sqrt(2.0 * np.linalg.norm(area, axis=1).sum() / 2.0 / max_faces)
        best = None
        for _ in range(8):
            cv, cf = _cluster(verts, faces, h)
            if len(cf) >= 4:
                best = (cv, cf)
            if len(cf) <= max_faces:
                break
            h *= np.sqrt(len(cf) / max_faces) * 1.05
        # clustering collapsed the grain: every k-th face of the fine mesh instead
        verts, faces = best if best is not None else (verts, faces[:: max(1, len(faces) // max_faces)])
    fn = _face_normals(verts, faces, unit=False)
    vn = np.zeros_like(verts)
    for j in range(3):
        np.add.at(vn, faces[:, j], fn)
    n = vn[faces].sum(axis=1)
    norm = np.linalg.norm(n, axis=1)
    flat = _face_normals(verts, faces, unit=True)
    n = np.where(norm[:, None] > 0, n / np.where(norm > 0, norm, 1.0)[:, None], flat)
    return verts, faces, n


def _face_normals(verts, faces, unit: bool):
    tri = verts[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # twice the area
    if not unit:
        return n
    norm = np.linalg.norm(n, axis=1)
    return n / np.where(norm > 0, norm, 1.0)[:, None]


def _cluster(verts, faces, h):
    """Vertex clustering: vertices in one grid cell of size h merge to their mean; degenerate and
    repeated triangles go."""
    key = np.floor((verts - verts.min(axis=0)) / h).astype(np.int64)
    _, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    m = int(inv.max()) + 1
    counts = np.bincount(inv, minlength=m).astype(float)
    cv = np.column_stack([np.bincount(inv, weights=verts[:, d], minlength=m) for d in range(3)]) / counts[:, None]
    cf = inv[faces]
    cf = cf[(cf[:, 0] != cf[:, 1]) & (cf[:, 1] != cf[:, 2]) & (cf[:, 0] != cf[:, 2])]
    _, first = np.unique(np.sort(cf, axis=1), axis=0, return_index=True)
    return cv, cf[np.sort(first)]


# --- energy ----------------------------------------------------------------------------------

def _energy_panel(ax2, path: Path, model, fluid) -> None:
    energy = np.genfromtxt(path, delimiter=",", names=True) if path.exists() else np.zeros(0)
    ax2.set_title("energy", fontsize=10)
    if energy.size <= 1:
        ax2.text(0.5, 0.5, "no energy history", ha="center", va="center", transform=ax2.transAxes, color="0.4")
        ax2.set_xticks([])
        ax2.set_yticks([])
        return
    # settling runs span decades: log scale; with fluid, linear
    log = fluid is None
    plot = ax2.semilogy if log else ax2.plot

    def shown(v):  # on the log scale a zero (the released energy at t = 0) is left out, not floored
        v = np.asarray(v, float)
        return np.where(v > 0, v, np.nan) if log else np.maximum(v, 0.0)

    if model is not None:
        plot(energy["t"], shown(energy["kinetic_energy"]), label="grain kinetic energy")
        released = energy["potential_energy"][0] - energy["potential_energy"]
        plot(energy["t"], shown(released), label="grain potential energy released")
    if fluid is not None:
        plot(energy["t"], energy["fluid_kinetic_energy"], label="fluid kinetic energy")
    ax2.set_xlabel("t (s)", fontsize=9)
    ax2.set_ylabel("energy (J)", fontsize=9)
    ax2.tick_params(labelsize=8)
    if not log:
        ax2.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
        ax2.yaxis.get_offset_text().set_fontsize(8)
    ax2.legend(fontsize=8, loc="best", framealpha=0.85)
    ax2.grid(alpha=0.3)


def _box_edges(lx, ly, lz):
    c = np.array([[0, 0, 0], [lx, 0, 0], [lx, ly, 0], [0, ly, 0]])
    edges = []
    for k in range(4):
        a, b = c[k], c[(k + 1) % 4]
        edges.append(([a[0], b[0]], [a[1], b[1]], [0, 0]))
        edges.append(([a[0], b[0]], [a[1], b[1]], [lz, lz]))
        edges.append(([a[0], a[0]], [a[1], a[1]], [0, lz]))
    return edges
