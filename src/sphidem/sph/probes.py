"""Probes: pressure at points and water-level gauges (DualSPHysics MeasureTool style).

Pressure at a point r: Shepard-normalised SPH interpolation over fluid neighbours,
P(r) = Σ_j P_j W(r − r_j) V_j / Σ_j W(r − r_j) V_j, V_j = m_j/ρ_j, which stays unbiased next to
a wall where the kernel support is cut; 0 (gauge pressure of air) with no fluid neighbour.
Water level at (x, y): the highest z on a vertical line, sampled every ``dz``, where the kernel
sum Σ_j V_j W ≥ 0.5 (half a filled support), i.e. the free surface; the floor (0) if none.
"""

import csv
import math
import os

import numba
import numpy as np
from numba import prange

from ..precision import JIT, JIT_PARALLEL, REAL
from .neighbours import REACH
from ..backends.cpu.laws import wendland_w
from .neighbours import build_cell_list


@numba.njit(**JIT)
def _kernel_sums(px, py, pz, fx, frho, fp, fmass, origin, inv_cell, dims, f_start, f_order,
                 h, a_d):
    r2max = 4.0 * h * h
    sw = 0.0
    swp = 0.0
    cx = min(max(int((px - origin[0]) * inv_cell), 0), dims[0] - 1)
    cy = min(max(int((py - origin[1]) * inv_cell), 0), dims[1] - 1)
    cz = min(max(int((pz - origin[2]) * inv_cell), 0), dims[2] - 1)
    x0 = max(cx - REACH, 0)
    x1 = min(cx + REACH, dims[0] - 1)
    for zz in range(max(cz - REACH, 0), min(cz + REACH, dims[2] - 1) + 1):
        for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
            base = dims[0] * (yy + dims[1] * zz)
            for k in range(f_start[base + x0], f_start[base + x1 + 1]):
                j = f_order[k]
                dx = px - fx[j, 0]
                dy = py - fx[j, 1]
                dz = pz - fx[j, 2]
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= r2max:
                    continue
                w = wendland_w(math.sqrt(r2), h, a_d) * fmass / frho[j]
                sw += w
                swp += w * fp[j]
    return sw, swp


@numba.njit(**JIT_PARALLEL)
def _pressure_probes(points, fx, frho, fp, fmass, origin, inv_cell, dims, f_start, f_order,
                     h, a_d, out):
    for i in prange(points.shape[0]):
        sw, swp = _kernel_sums(points[i, 0], points[i, 1], points[i, 2], fx, frho, fp, fmass,
                               origin, inv_cell, dims, f_start, f_order, h, a_d)
        out[i] = swp / sw if sw > 0.0 else 0.0


@numba.njit(**JIT_PARALLEL)
def _water_levels(gauges, z_top, dz, fx, frho, fp, fmass, origin, inv_cell, dims, f_start,
                  f_order, h, a_d, out):
    nz = int(z_top / dz) + 1
    for i in prange(gauges.shape[0]):
        level = 0.0
        for k in range(nz - 1, -1, -1):
            z = k * dz
            sw, swp = _kernel_sums(gauges[i, 0], gauges[i, 1], z, fx, frho, fp, fmass,
                                   origin, inv_cell, dims, f_start, f_order, h, a_d)
            if sw >= 0.5:
                level = z
                break
        out[i] = level


def probe_pressure(system, points):
    """Pressure (Pa) at ``points`` (P,3) m, Shepard-interpolated from the fluid particles."""
    pts = np.ascontiguousarray(points, dtype=REAL).reshape(-1, 3)
    g = system.model.grid
    f_start, f_order = build_cell_list(system.state.fluid_x, g)
    fp = system.fluid_pressure()
    out = np.empty(pts.shape[0], REAL)
    _pressure_probes(pts, system.state.fluid_x, system.state.fluid_rho, fp, system.model.fluid_mass, g.origin,
                     g.inv_cell, g.dims4, f_start, f_order, system.model.h, system.model.a_d, out)
    return out


def water_level(system, gauges, z_top, dz=None):
    """Free-surface height (m) at gauges (G,2) (x, y) m, scanning z from ``z_top`` down."""
    gs = np.ascontiguousarray(gauges, dtype=REAL).reshape(-1, 2)
    dz = 0.25 * system.params.dp if dz is None else dz
    g = system.model.grid
    f_start, f_order = build_cell_list(system.state.fluid_x, g)
    out = np.empty(gs.shape[0], REAL)
    _water_levels(gs, float(z_top), float(dz), system.state.fluid_x, system.state.fluid_rho,
                  np.zeros(system.n_fluid, REAL), system.model.fluid_mass, g.origin, g.inv_cell,
                  g.dims4, f_start, f_order, system.model.h, system.model.a_d, out)
    return out


def water_volume(system, lo, hi) -> np.ndarray:
    """m³ of water in boxes [lo_k, hi_k] (K, 3): Σ m_i/ρ0 over the fluid particles inside."""
    x = system.state.fluid_x
    lo = np.asarray(lo, float).reshape(-1, 3)
    hi = np.asarray(hi, float).reshape(-1, 3)
    volume = system.model.fluid_mass / system.params.rho0
    return np.array([volume * np.count_nonzero(np.all((x >= a) & (x < b), axis=1)) for a, b in zip(lo, hi)])


class CsvSeries:
    """A CSV time series: header row, then one row per :meth:`write` (flushed)."""

    def __init__(self, path, columns):
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        self.path = path
        self._f = open(path, "w", newline="")
        self._w = csv.writer(self._f)
        self._w.writerow(columns)

    def write(self, row):
        self._w.writerow([f"{v:.9g}" if isinstance(v, float) else v for v in row])
        self._f.flush()

    def close(self):
        self._f.close()


class ProbeWriter:
    """Pressure probes and water-level gauges to ``probes.csv``: t, p_<name>..., level_<name>..."""

    def __init__(self, path, points=(), point_names=(), gauges=(), gauge_names=(), z_top=1.0):
        self.points = np.asarray(points, REAL).reshape(-1, 3)
        self.gauges = np.asarray(gauges, REAL).reshape(-1, 2)
        self.z_top = z_top
        cols = ["t"] + [f"p_{n}" for n in point_names] + [f"level_{n}" for n in gauge_names]
        self.csv = CsvSeries(path, cols)

    def __call__(self, system):
        row = [float(system.state.t)]
        if self.points.shape[0]:
            row += [float(v) for v in probe_pressure(system, self.points)]
        if self.gauges.shape[0]:
            row += [float(v) for v in water_level(system, self.gauges, self.z_top)]
        self.csv.write(row)


class DiagnosticsWriter:
    """Fluid diagnostics to CSV: t, step, dt-free quantities (kinetic energy, mass, max |v|)."""

    def __init__(self, path):
        self.csv = CsvSeries(path, ["t", "step", "kinetic_energy_J", "total_mass_kg",
                                    "max_velocity_m_s"])

    def __call__(self, system):
        self.csv.write([float(system.state.t), system.state.n_steps, system.kinetic_energy(),
                        system.total_mass(), system.max_velocity()])
