"""The run loop of a DEM case: snapshots, progress, checkpoints, stability guards, signals.

``start(case, ...)`` checks everything that can be checked before a file is written (the case,
the scene, initial overlaps), then creates the run directory; ``resume(run_dir)`` continues
from its checkpoint so that the result is bitwise that of an uninterrupted run.
"""

from __future__ import annotations

import math
import signal
import time
from pathlib import Path

import numpy as np

from ..case import loader
from ..case.fluid_scene import build_fluid
from ..case.scene import build_scene
from ..dem.solver import DemSolver
from ..errors import InputError
from . import checkpoint, settling
from ..sph.system import FluidInstabilityError
from .leaks import leak_row
from .guards import UnstableRun, check_fluid, check_state
from .case_plots import case_plots
from .output import RunDirectory, picture
from ..threads import ThreadTuner, use_threads


class Interrupted(Exception):
    pass


UNSTABLE_STATE = "unstable.npz"
"""the run's state when a guard stopped it, beside the last good checkpoint.npz"""


def _potential_energy(model, state) -> float:
    g = np.asarray(model.params.gravity)
    return float(-np.sum(model.grain_mass * (state.x @ g)))


def check_initial_overlaps(solver, state, case):
    """Overlaps at start larger than ``run.max_initial_overlap``·R_eq: InputError with the ids."""
    model = solver.model
    pairs, pover, wover = solver.overlaps(state)
    req = np.array([model.shapes[s].equivalent_radius for s in model.grain_shape])
    limit = case.run.max_initial_overlap
    bad_pairs = [(int(i), int(j), float(d)) for (i, j), d in zip(pairs, pover)
                 if d > limit * min(req[i], req[j])]
    bad_walls = [(int(g), float(d)) for g, d in enumerate(wover) if d > limit * req[g]]
    return bad_pairs, bad_walls


def relax(solver, state, case, max_steps=20000):
    """Separate overlapping grains: DEM without gravity, with viscous damping, velocities reset."""
    p = solver.model.params
    saved = (p.gravity, p.damping, p.damping_coefficient)
    v0, L0 = state.v.copy(), state.L.copy()
    p.gravity, p.damping, p.damping_coefficient = (0.0, 0.0, 0.0), "viscous", 0.5 / solver.dt / 100
    solver.gravity = np.zeros(3)
    try:
        for k in range(max_steps):
            # checking costs a force evaluation: every 20 steps is enough
            if k % 20 == 0:
                bad_pairs, bad_walls = check_initial_overlaps(solver, state, case)
                if not bad_pairs and not bad_walls:
                    break
            solver.step(state)
    finally:
        p.gravity, p.damping, p.damping_coefficient = saved
        solver.gravity = np.asarray(p.gravity, float)
    state.v[:], state.L[:] = v0, L0
    solver.refresh_omega(state)
    state.t, state.step = 0.0, 0
    state.pairs = state.pairs[:0]
    state.hist_start = state.hist_start[:1]
    state.hist_ft = state.hist_ft[:0]
    state.wall_ft[:] = 0.0


class Run:
    """A case being run in ``run_dir``: DEM only, fluid only, or coupled."""

    def __init__(self, case, source, scene, run_dir: Path, resume_state=None, extra=None, parallel=None,
                 resuming: bool = False, threads: int | None = None):
        self.case = case
        self.threads = use_threads(threads or case.run.threads)
        self.source = source
        self.model = scene.model
        self.state = scene.state if resume_state is None else resume_state
        resuming = resuming or resume_state is not None
        self.solver = None
        if self.model is not None:
            from ..backends import dem_backend

            solver_class, state_of = dem_backend(case.run.backend)
            self.solver = solver_class(scene.model, parallel=parallel if parallel is not None else
                                       (None if case.run.parallel else False))
            self.state = state_of(self.state)
        self.fluid = scene.fluid
        if self.fluid is not None and parallel is not None:  # --serial reaches the fluid kernels too
            self.fluid.backend.parallel = bool(parallel)
        self.coupled = None
        if self.fluid is not None and self.model is not None:
            from ..coupling import CoupledSystem
            from ..sph import wall_layers

            layers = wall_layers(self.fluid.model.h, self.fluid.params.dp)
            self.coupled = CoupledSystem(self.fluid, self.solver, self.state, layers,
                                         ghost_in_solid=case.sph.ghost_in_solid,
                                         tank_size=case.domain.size, open_top=case.domain.open_top,
                                         lattice_pose=((scene.state.x.copy(), scene.state.q.copy())
                                                       if case.sph.grain_lattice == "tank" else None),
                                         lattice=case.sph.grain_lattice)
        if resuming and self.fluid is not None:
            checkpoint.restore_fluid(self.fluid, extra)
            if self.coupled is not None:
                self.coupled.place_particles()
        self.every = case.output.every or case.case.t_end / 50
        extra = extra or {}
        self.snapshot = int(extra.get("snapshot", 0))
        self.vtk_index = int(extra.get("vtk_index", 0))
        self.last_table_t = float(extra.get("last_table_t", -np.inf))
        self.entries = [(float(t), str(f)) for t, f in zip(extra.get("pvd_t", []), extra.get("pvd_file", []))]
        self.wall_before = float(extra.get("wall_time", 0.0))
        self.pe0 = float(extra["pe0"]) if "pe0" in extra else self._potential()
        self.out = RunDirectory(run_dir, resume=resuming)
        pr = case.probes
        self.probe_points = np.array([q.point for q in pr.pressure], float).reshape(-1, 3)
        self.gauge_xy = np.array([q.xy for q in pr.gauges], float).reshape(-1, 2)
        self.region_lo = np.array([r.min for r in pr.regions], float).reshape(-1, 3)
        self.region_hi = np.array([r.max for r in pr.regions], float).reshape(-1, 3)
        self.has_probes = self.fluid is not None and (len(pr.pressure) or len(pr.gauges) or len(pr.regions))
        self.probe_every = pr.every or (self.every / 10)
        self.probe_index = int(extra.get("probe_index", 0))
        if self.has_probes and not resuming:
            self.out.start_probes([q.name for q in pr.pressure], [q.name for q in pr.gauges],
                                  [r.name for r in pr.regions])
        self.interrupt = None

    def _potential(self):
        return _potential_energy(self.model, self.state) if self.model is not None else 0.0

    @property
    def t(self):
        return self.fluid.state.t if self.fluid is not None else self.state.t

    @property
    def steps(self):
        return self.fluid.state.n_steps if self.fluid is not None else self.state.step

    def _advance(self):
        if self.coupled is not None:
            return self.coupled.step()
        if self.fluid is not None:
            return self.fluid.step()
        self.solver.step(self.state)
        return self.solver.dt

    # --- schedule -----------------------------------------------------------------
    def _next_time(self):
        return self.snapshot * self.every

    def _vtk_due(self, t, final) -> bool:
        """VTK at every snapshot, or (with output.vtk_times) at the first snapshot at or after each
        listed time, at t = 0 and at the end."""
        times = self.case.output.vtk_times
        due = not times or final or self.snapshot == 0
        while self.vtk_index < len(times) and t >= times[self.vtk_index] - 1e-9:
            self.vtk_index += 1
            due = True
        return due

    def _write_snapshot(self, final=False, tables=True):
        s, m = self.state, self.model
        t = self.t
        if tables:
            fluid_ke = self.fluid.kinetic_energy() if self.fluid is not None else 0.0
            if m is not None:
                self.out.write_grains(s, self.solver.force, t)
                self.out.write_energy(t, self.steps, self.solver.kinetic_energy(s), _potential_energy(m, s),
                                      self.solver.report.max_overlap, self.solver.report.contact_nodes, fluid_ke)
            else:
                self.out.write_energy(t, self.steps, 0.0, 0.0, 0.0, 0, fluid_ke)
            if self.case.output.leaks and self.fluid is not None:
                self.out.write_leaks(leak_row(t, self.steps, self.fluid, m, s, self.case.domain.size,
                                              self.case.domain.open_top))
            self.last_table_t = t
        if self.case.output.vtk and self._vtk_due(t, final):
            files = []
            if m is not None:
                files.append(self.out.write_vtk(self.snapshot, m, s))
            if self.fluid is not None:
                files.append(self.out.write_fluid_vtk(self.snapshot, self.fluid))
            self.entries.append((t, "|".join(files)))
            self.out.write_pvd(self.entries)
        self.snapshot += 1

    def _write_final(self):
        """The final state is always in the tables and the VTK series."""
        t, eps = self.t, 1e-12 * self.case.case.t_end
        if self.last_table_t < t - eps:
            self._write_snapshot(final=True)
        elif self.case.output.vtk and (not self.entries or self.entries[-1][0] < t - eps):
            self._write_snapshot(final=True, tables=False)

    def _probe(self):
        from ..sph.probes import probe_pressure, water_level, water_volume

        while self.has_probes and self.t >= self.probe_index * self.probe_every - 1e-12:
            values = []
            if len(self.probe_points):
                values += [float(v) for v in probe_pressure(self.fluid, self.probe_points)]
            if len(self.gauge_xy):
                values += [float(v) for v in water_level(self.fluid, self.gauge_xy, float(self.case.domain.size[2]))]
            if len(self.region_lo):
                values += [float(v) for v in water_volume(self.fluid, self.region_lo, self.region_hi)]
            self.out.write_probes(self.t, values)
            self.probe_index = int(self.t / self.probe_every) + 1

    def _checkpoint(self, wall, name=checkpoint.NAME):
        extra = checkpoint.fluid_arrays(self.fluid) if self.fluid is not None else {}
        extra["probe_index"] = self.probe_index
        return checkpoint.save(self.out.path, self.state, {**extra,
            "snapshot": self.snapshot, "vtk_index": self.vtk_index, "last_table_t": self.last_table_t, "pvd_t": [e[0] for e in self.entries],
            "pvd_file": np.array([e[1] for e in self.entries], dtype=str), "wall_time": wall, "pe0": self.pe0}, name)

    # --- loop ---------------------------------------------------------------------
    def run(self, progress=None, max_steps=None) -> dict:
        """Run to ``case.t_end`` (or ``max_steps`` more steps); returns the summary."""
        m, solver = self.model, self.solver
        t_end = self.case.case.t_end
        log = self.out.log
        parts = []
        if m is not None:
            parts.append(f"{m.n_grains} grains, {m.n_nodes} nodes, DEM dt = {solver.dt:.4g} s "
                         f"({'given' if m.params.dt is not None else '0.1·√(m/k_eff) estimate'})")
        if self.fluid is not None:
            parts.append(f"{self.fluid.n_fluid} fluid and {self.fluid.n_bound} boundary particles, "
                         f"dp = {self.fluid.params.dp:g} m, h = {self.fluid.model.h:.4g} m, c0 = {self.fluid.model.c0:.4g} m/s, "
                         f"{self.fluid.params.boundary}")
        log.info("%s: %s; to t = %g s on %d thread%s", self.case.case.name, "; ".join(parts), t_end, self.threads,
                 "" if self.threads == 1 else "s")
        start = time.perf_counter()
        last_ckpt = last_log = start
        log_steps, log_t = 0, self.t  # the logged rate and ETA use the last interval (no JIT start-up)
        status, message = "completed", ""
        handlers = self._install_signals()
        steps_here = 0
        work = self._work_per_step()
        tuner = (ThreadTuner(self.threads, log=lambda line: log.info("%s", line))
                 if self.case.run.adapt_threads and self.case.run.parallel and self.threads > 1 else None)
        try:
            if self.steps == 0 and self.snapshot == 0:
                if solver is not None:
                    solver.overlaps(self.state)
                self._write_snapshot()
                self._probe()
            while self.t < t_end - 1e-9 * t_end:
                if max_steps is not None and steps_here >= max_steps:
                    status = "interrupted"
                    message = f"stopped after {steps_here} steps as asked"
                    break
                self._advance()
                steps_here += 1
                if tuner is not None:
                    tuner.after_step()
                self._guard()
                self._probe()
                if self.t >= self._next_time() - 1e-12 * t_end:
                    self._write_snapshot()
                now = time.perf_counter()
                if now - last_ckpt >= 60.0 * self.case.run.checkpoint_minutes:  # right after the guards passed
                    self._checkpoint(self.wall_before + now - start)
                    last_ckpt = now
                if progress is not None:
                    progress(self.t, t_end, steps_here / max(now - start, 1e-9) * work)
                if now - last_log >= self.case.output.log_every:
                    rate = (steps_here - log_steps) / (now - last_log)
                    eta = (t_end - self.t) / max(self.t - log_t, 1e-30) * (now - last_log)
                    log_steps, log_t = steps_here, self.t
                    log.info("t = %.5g / %g s, step %d, %.3g %s/s, ETA %.0f s", self.t, t_end, self.steps,
                             rate * work, self._unit(), eta)
                    last_log = now
                if self.interrupt is not None:
                    raise Interrupted(self.interrupt)
        except UnstableRun as exc:
            status, message = "unstable", str(exc)
        except FluidInstabilityError as exc:
            status, message = "unstable", str(exc)
        except Interrupted as exc:
            status, message = "interrupted", f"{exc}; resume with: sphidem run --resume {self.out.path}"
        finally:
            self._restore_signals(handlers)
            if tuner is not None:
                use_threads(self.threads)
        if status == "completed":
            self._write_final()
        wall = self.wall_before + time.perf_counter() - start
        if status == "unstable":  # the last good checkpoint stays the one to resume from
            kept = self.out.path / checkpoint.NAME
            message += (f"; the state at the failure is in {self._checkpoint(wall, UNSTABLE_STATE).name}"
                        + (f", {kept.name} is the last before it (t = {checkpoint.saved_time(self.out.path):.6g} s)"
                           if kept.exists() else ""))
        else:
            self._checkpoint(wall)
        summary = self._summary(status, message, wall, steps_here, time.perf_counter() - start)
        if status == "completed":
            try:
                summary["reference"] = case_plots(self.out.path, self.case, self.fluid)
            except Exception as exc:  # a plot must never lose a run
                log.info("reference plot failed: %s", exc)
        self.out.write_summary(summary)
        if status != "interrupted" or message.startswith("received"):
            try:
                picture(self.out.path, m, self.state, self.case.domain.size, self.case.case.name, self.fluid, self.t)
            except Exception as exc:  # a picture must never lose a run
                log.info("final picture failed: %s", exc)
        log.info("%s at t = %.6g s, step %d%s", status, self.t, self.steps, f": {message}" if message else "")
        if self.fluid is not None and self.fluid.params.impermeable:
            c = self.fluid.state.penetration
            log.info("impermeability: %d particle-steps put back out of the tank walls and %d out of grains "
                     "(volume %.3g and %.3g m³, impulse %.3g and %.3g N·s), deepest %.3g m; excluded: %s; "
                     "lone droplets returned to ρ0: %d",
                     c["wall_corrections"], c["grain_corrections"], c["wall_volume"], c["grain_volume"],
                     c["wall_impulse"], c["grain_impulse"], c["max_depth"], self.fluid.state.excluded_by,
                     self.fluid.state.droplets)
        self.out.close()
        return summary

    def _work_per_step(self):
        if self.fluid is not None:
            return self.fluid.n_fluid
        return self.model.n_grains

    def _unit(self):
        return "particle-steps" if self.fluid is not None else "grain-steps"

    def _guard(self):
        if self.model is not None:
            check_state(self.state, self.solver, self.case)
        if self.fluid is not None:
            droplets = self.fluid.state.droplets
            if check_fluid(self.fluid, self.case).size:
                self.out.log.info("%s", self.fluid.last_exclusion)
            if self.fluid.state.droplets > droplets:
                self.out.log.info("%s", self.fluid.last_droplets)

    def _summary(self, status, message, wall, steps_here, wall_here):
        s, m, f = self.state, self.model, self.fluid
        rate = steps_here / wall_here if wall_here > 0 else 0.0
        out = {"status": status, "message": message, "case": self.case.case.name, "final_time": self.t,
               "steps": self.steps, "wall_time_s": wall,
               "particles": {"fluid": f.n_fluid if f else 0, "boundary": f.n_bound if f else 0,
                             "grain_nodes": m.n_nodes if m else 0},
               "grains": m.n_grains if m else 0}
        if m is not None:
            out.update({"dt": self.solver.dt, "nodes": m.n_nodes, "grain_steps_per_second": rate * m.n_grains,
                        "node_steps_per_second": rate * m.n_nodes, "kinetic_energy": self.solver.kinetic_energy(s),
                        "potential_energy_released": self.pe0 - _potential_energy(m, s),
                        "max_overlap": self.solver.report.max_overlap})
        if f is not None:
            out.update({"dp": f.params.dp, "fluid_kinetic_energy": f.kinetic_energy(), "fluid_excluded": f.state.n_excluded,
                        "particle_steps_per_second": rate * f.n_fluid, "boundary": f.params.boundary,
                        "excluded_by": dict(f.state.excluded_by), "droplets_reset": f.state.droplets, "impermeability": dict(f.state.penetration)})
        return out

    def _install_signals(self):
        def handler(signum, frame):
            self.interrupt = f"received {signal.Signals(signum).name} at step {self.steps}"

        old = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                old[sig] = signal.signal(sig, handler)
            except ValueError:  # not the main thread
                pass
        return old

    @staticmethod
    def _restore_signals(old):
        for sig, h in old.items():
            signal.signal(sig, h)


def prepare(spec: str, sets=(), t_end=None, dp=None, out: str | None = None, parallel=None):
    """Validate, build and check a case; nothing is written. Returns (case, source, scene, run_dir)."""
    case, source, base = loader.load_case(spec, sets, dp=dp, t_end=t_end)
    scene = build_scene(case, source, base)
    if scene.model is None:
        scene.fluid = build_fluid(case, source)
        return case, source, scene, Path(out or case.output.dir or f"runs/{case.case.name}")
    solver = DemSolver(scene.model, parallel=parallel)
    if not (solver.dt > 0 and math.isfinite(solver.dt)):
        raise InputError(source, f"time step {solver.dt} is not usable", field="dem.dt")
    _check_inside(scene, case, source)
    bad_pairs, bad_walls = check_initial_overlaps(solver, scene.state, case)
    if (bad_pairs or bad_walls) and case.run.relax_overlaps:
        relax(solver, scene.state, case)
        bad_pairs, bad_walls = check_initial_overlaps(solver, scene.state, case)
    if bad_pairs or bad_walls:
        parts = [f"grains {i} and {j} overlap by {d:.3g} m" for i, j, d in bad_pairs[:5]]
        parts += [f"grain {g} overlaps a wall by {d:.3g} m" for g, d in bad_walls[:5]]
        n = len(bad_pairs) + len(bad_walls)
        raise InputError(source, "overlaps at start: " + "; ".join(parts) + (f" (and {n - 10} more)" if n > 10 else "")
                         + " — move them apart or set run.relax_overlaps = true", field="grains")
    if case.pack is not None:
        _settle_pack(solver, scene, case, source, base)
    if case.fluid is not None:
        scene.fluid = build_fluid(case, source, scene.model, scene.state)
    run_dir = Path(out or case.output.dir or f"runs/{case.case.name}")
    return case, source, scene, run_dir


def _settle_pack(solver, scene, case, source, base):
    """Settle the [pack] (or load the settled state it names) before the water is released."""
    key = settling.pack_key(case)
    spec = case.pack
    if spec.settled_file:
        path = Path(spec.settled_file)
        path = path if path.is_absolute() or base is None else Path(base) / path
        scene.state = settling.load(path, key, scene.model.n_grains, source)
        scene.settle_report = {"loaded": str(path)}
    elif spec.settle_time > 0:
        scene.settle_report = settling.settle(solver, scene.state, case)


def _describe_settling(report) -> str:
    if not report:
        return "not settled (pack.settle_time = 0)"
    if "loaded" in report:
        return f"settled state loaded from {report['loaded']}"
    word = "settled" if report["settled"] else "NOT at rest after"
    return (f"{word} in {report['steps']} DEM steps ({report['wall_s']:.1f} s wall), final KE / PE released "
            f"{report['kinetic_over_released']:.2g}, largest overlap {report['max_overlap']:.3g} m")


def _check_inside(scene, case, source):
    size = np.asarray(case.domain.size)
    x = scene.state.x
    out = np.nonzero(np.any(x < 0, axis=1) | np.any(x > size, axis=1))[0]
    if out.size:
        raise InputError(source, f"grains {out[:10].tolist()} start outside the tank [0, {size.tolist()}] m",
                         field="grains")


def start(case, source, scene, run_dir: Path, parallel=None, progress=None, max_steps=None) -> dict:
    if (run_dir / "summary.json").exists() or (run_dir / checkpoint.NAME).exists():
        raise InputError(run_dir, "holds a run already: choose another --out, or --resume it")
    run = Run(case, source, scene, run_dir, parallel=parallel)
    (run_dir / "case.toml").write_text(f"# resolved from {source}\n" + loader.to_toml(case))
    if case.pack is not None:
        settling.save(run_dir / settling.NAME, scene.state, settling.pack_key(case))
        run.out.log.info("pack of %d %s grains: %s; settled state in %s", scene.model.n_grains, case.pack.shape,
                         _describe_settling(scene.settle_report), settling.NAME)
    return run.run(progress, max_steps)


def resume(run_dir: Path, parallel=None, progress=None, max_steps=None, t_end=None, threads=None) -> dict:
    """Continue the run in ``run_dir`` from its checkpoint; ``t_end`` (s) moves the end time,
    so that a completed run can be extended (case.toml is rewritten with it); ``threads``
    overrides the case's run.threads."""
    run_dir = Path(run_dir)
    if not (run_dir / checkpoint.NAME).exists():
        raise InputError(run_dir, "no checkpoint.npz here to resume from")
    case, source, base = loader.load_case(str(run_dir / "case.toml"), t_end=t_end)
    if t_end is not None:
        reached = checkpoint.saved_time(run_dir)
        if t_end <= reached:
            raise InputError(run_dir, f"--t-end {t_end:g} s is not after the checkpoint's t = {reached:.6g} s",
                             field="case.t_end")
        header = (run_dir / "case.toml").read_text().splitlines()[0]
        (run_dir / "case.toml").write_text(header + "\n" + loader.to_toml(case))
    scene = build_scene(case, source, base)
    if case.pack is not None:  # the fluid was cut around the settled grains
        scene.state = settling.load(run_dir / settling.NAME, settling.pack_key(case), scene.model.n_grains,
                                    run_dir, field=settling.NAME)
    if case.fluid is not None:
        scene.fluid = build_fluid(case, source, scene.model, scene.state)
    state, extra = checkpoint.load(run_dir)
    if scene.model is None:
        state = None
    run = Run(case, source, scene, run_dir, resume_state=state, extra=extra, parallel=parallel, resuming=True,
              threads=threads)
    run.out.truncate_after(run.t)
    if run.solver is not None:
        run.solver.overlaps(run.state)  # forces of the checkpointed state for the next snapshot row
    return run.run(progress, max_steps)


__all__ = ["Run", "prepare", "resume", "start"]
