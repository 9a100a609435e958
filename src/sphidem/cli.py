"""The ``sphidem`` command line (DESIGN §9).

Bad input raises :class:`sphidem.errors.InputError` anywhere below; :func:`main` prints it as
one line on stderr and exits with status 2, without a traceback.
"""

from __future__ import annotations

import json
import logging
import sys
from pathlib import Path
from typing import Optional

import typer

from .errors import InputError

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True,
                  help="SPH fluid coupled with image-based DEM grains from CT scans.")
grain_app = typer.Typer(no_args_is_help=True, help="Grains from images, meshes and shapes.")
app.add_typer(grain_app, name="grain")
study_app = typer.Typer(no_args_is_help=True, help="Studies made of several runs.")
app.add_typer(study_app, name="study")

log = logging.getLogger("sphidem")


def _setup_logging(quiet: bool = False) -> None:
    logging.basicConfig(level=logging.WARNING if quiet else logging.INFO, stream=sys.stderr,
                        format="sphidem: %(message)s", force=True)


def _parse_shape(text: Optional[str]):
    if text is None:
        return None
    try:
        shape = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise InputError("--shape", f"expected three integers NX,NY,NZ, got '{text}'") from None
    return shape


@grain_app.command("inspect")
def grain_inspect(
    image: str = typer.Argument(..., help="Image file (.npy, .tif/.tiff, .raw, .nrrd) or 'ct-sample'."),
    voxel_size: float = typer.Option(None, "--voxel-size", help="Voxel size, m (default 1e-4 for ct-sample, required otherwise)."),
    density: float = typer.Option(1000.0, "--density", help="Grain density, kg/m³."),
    label: Optional[int] = typer.Option(None, "--label", help="Only this label (default: every grain)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON (a list when several grains)."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Draw the grain surface with its nodes into this PNG."),
    table: Optional[Path] = typer.Option(None, "--table", help="Also write one CSV row per grain here."),
    kind: str = typer.Option("auto", "--kind", help="auto | binary | labels | greyscale."),
    shape: Optional[str] = typer.Option(None, "--shape", help="Raw files: NX,NY,NZ."),
    dtype: Optional[str] = typer.Option(None, "--dtype", help="Raw files: numpy dtype, e.g. uint8."),
    sigma: float = typer.Option(None, "--sigma", help="Gaussian smoothing of the level set, voxels (default 1.0)."),
    node_spacing: Optional[float] = typer.Option(None, "--node-spacing", help="Minimum node spacing, voxels (default 1)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress notes on stderr."),
):
    """Mass properties, principal frame and surface nodes of the grains of an image."""
    from .grains import library
    from .grains.grain_shape import DEFAULT_SIGMA
    from .grains.report import format_record, inspect_record, plot_grain, plot_library, write_table

    _setup_logging(quiet or as_json)
    sigma = DEFAULT_SIGMA if sigma is None else sigma
    if sigma < 0:
        raise InputError("--sigma", f"must be >= 0 voxels, got {sigma}")
    if node_spacing is not None and node_spacing <= 0:
        raise InputError("--node-spacing", f"must be > 0 voxels, got {node_spacing}")
    if image == "ct-sample":
        vs = library.check_voxel_size(library.CT_SAMPLE_VOXEL_SIZE if voxel_size is None else voxel_size,
                                      "ct-sample")
        seg = library.ct_sample_segmentation()
        grains = library.build_grains(seg, "ct-sample", vs, density, label, sigma, node_spacing)
        source_image = library.read_image(library.ct_sample_path())
    else:
        if voxel_size is None:
            raise InputError(image, "the voxel size is not known: give --voxel-size in metres", field="voxel_size")
        seg, grains = library.grains_from_image(image, voxel_size, density, label, kind, _parse_shape(shape),
                                                dtype, sigma, node_spacing)
        source_image = None
    records = [inspect_record(g.shape, g.label) for g in grains]
    if len(records) == 1 and seg.kind == "binary":
        records[0].pop("label", None)
    if as_json:
        print(json.dumps(records[0] if len(records) == 1 else records, indent=2))
    else:
        print("\n".join(format_record(r) for r in records))
    if table is not None:
        write_table(records, table)
    if plot is not None:
        if len(grains) == 1:
            plot_grain(grains[0].shape, plot)
        else:
            mid = seg.labels.shape[2] // 2
            img = source_image[:, :, mid] if source_image is not None else seg.labels[:, :, mid]
            plot_library([g.shape for g in grains], [g.label for g in grains], plot, img,
                         seg.labels[:, :, mid], f"{image}: {len(grains)} grains")
        log.info("picture written to %s", plot)


case_app = typer.Typer(no_args_is_help=True, help="Built-in case files.")
app.add_typer(case_app, name="case")


@app.command("cases")
def cases_list():
    """List the built-in cases, one line each."""
    from .case.loader import builtin_names, describe

    for name in builtin_names():
        print(f"{name:18s} {describe(name)}")


@case_app.command("export")
def case_export(name: str = typer.Argument(..., help="Built-in case name.")):
    """Print a built-in case as TOML, to copy and edit."""
    from .case.loader import builtin_text

    print(builtin_text(name), end="")


def _progress_bar():
    """A rich progress bar on a terminal; None (log lines only) otherwise."""
    if not sys.stderr.isatty():
        return None, None
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("[bold]t = {task.fields[t]:.4g} s"), BarColumn(), TextColumn("{task.percentage:>5.1f} %"),
                   TimeRemainingColumn(), TextColumn("{task.fields[rate]:.3g} grain-steps/s"), transient=False)
    task = bar.add_task("run", total=1.0, t=0.0, rate=0.0)
    last = [0.0]

    def update(t, t_end, rate):
        import time as _t

        now = _t.perf_counter()
        if now - last[0] > 0.2 or t >= t_end:
            bar.update(task, completed=t / t_end, t=t, rate=rate)
            last[0] = now

    return bar, update


@app.command("run")
def run(
    case: Optional[str] = typer.Argument(None, help="Built-in case name or TOML file (default: the demo)."),
    out: Optional[str] = typer.Option(None, "--out", help="Run directory (default: output.dir or runs/<name>)."),
    dp: Optional[float] = typer.Option(None, "--dp", help="Fluid particle spacing, m."),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="Simulated time to reach, s (with --resume: extends the run)."),
    sets: list[str] = typer.Option([], "--set", help="Override key.path=value (repeatable)."),
    resume_dir: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory."),
    serial: bool = typer.Option(False, "--serial", help="Serial kernels (identical results)."),
    threads: Optional[int] = typer.Option(None, "--threads", min=1,
                                          help="Threads of the parallel kernels (default: run.threads)."),
    backend: Optional[str] = typer.Option(None, "--backend", help="cpu or cuda (default: run.backend)."),
):
    """Run a case; writes the run directory of DESIGN §9."""
    from .run import simulation

    _setup_logging()
    parallel = False if serial else None
    if threads is not None:
        sets = [*sets, f"run.threads={threads}"]
    if backend is not None:
        if resume_dir is not None:
            raise InputError("--backend", "a run resumes on the backend it was started on (run.backend in its case.toml)")
        sets = [*sets, f'run.backend="{backend}"']
    bar, update = _progress_bar()
    if resume_dir is not None:
        if bar:
            bar.start()
        try:
            summary = simulation.resume(resume_dir, parallel=parallel, progress=update, t_end=t_end, threads=threads)
        finally:
            if bar:
                bar.stop()
        run_dir = resume_dir
    else:
        spec = case or "demo"
        c, source, scene, run_dir = simulation.prepare(spec, sets, t_end=t_end, dp=dp, out=out, parallel=parallel)
        n_grains = scene.model.n_grains if scene.model is not None else 0
        n_fluid = scene.fluid.n_fluid if scene.fluid is not None else 0
        log.info("%s: %d grains, %d fluid particles -> %s", source, n_grains, n_fluid, run_dir)
        if bar:
            bar.start()
        try:
            summary = simulation.start(c, source, scene, run_dir, parallel=parallel, progress=update)
        finally:
            if bar:
                bar.stop()
    log.info("%s: %s at t = %.5g s after %d steps, %.1f s wall; %s", run_dir, summary["status"],
             summary["final_time"], summary["steps"], summary["wall_time_s"], summary.get("message", ""))
    if summary["status"] != "completed":
        raise typer.Exit(1 if summary["status"] == "interrupted" else 3)


@app.command("validate")
def validate_cmd(
    names: list[str] = typer.Argument(None, help="Validation cases (default: all; with --quick, the quick set)."),
    dp: Optional[float] = typer.Option(None, "--dp", help="Fluid particle spacing, m (default: each case's)."),
    out: Path = typer.Option(Path("runs/validate"), "--out", help="Directory of the plots and tables, a folder "
                             "per case as in docs/validation/ (give docs/validation to regenerate them there)."),
    runs: Optional[Path] = typer.Option(None, "--runs", help="Directory of the simulations (default: --out)."),
    quick: bool = typer.Option(False, "--quick", help="CI-size resolutions (see --list)."),
    threads: Optional[int] = typer.Option(None, "--threads", help="Threads of the parallel kernels."),
    list_: bool = typer.Option(False, "--list", help="Name every case with its dp and run time here; run nothing."),
):
    """Run the validation cases (resuming what was interrupted); write their plots and one table
    against the references. Exits 1 when a quantity misses its tolerance."""
    from .validation import listing, validate

    if list_:
        print(listing())
        return
    _setup_logging()
    rows = validate(names, dp, out, quick=quick, threads=threads, runs=runs)
    print((out / "validation.md").read_text())
    if any(r.passed is False for r in rows):
        raise typer.Exit(1)


def _dp_list(values: list[str]) -> list[float]:
    """--dp values, each repeatable or comma-separated ("0.02,0.0125"), as floats."""
    out = []
    for v in values:
        for part in str(v).replace(",", " ").split():
            try:
                out.append(float(part))
            except ValueError:
                raise InputError("--dp", f"expected a particle spacing in m, e.g. --dp 0.0125, got {v!r}") from None
    return out


@study_app.command("dam-break-shapes")
def study_dam_break_shapes(
    out: Path = typer.Option(Path("runs/dam-break-shapes"), "--out", help="Directory of the runs and the comparison."),
    dp: list[str] = typer.Option([], "--dp", help="Fluid particle spacing, m (default: the case's, 12.5 mm). "
                                 "Several (--dp 0.02 --dp 0.0125, or --dp 0.02,0.0125): a resolution series."),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="Simulated time, s (default 1.3)."),
    sets: list[str] = typer.Option([], "--set", help="Override key.path=value of every run (repeatable)."),
    serial: bool = typer.Option(False, "--serial", help="Serial kernels (identical results)."),
    side_by_side: bool = typer.Option(False, "--side-by-side", help="Two runs at once, one process and "
                                      "one core each (serial kernels; progress in each run's log.txt)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Run each simulation as a task of the Dask "
                                            "cluster at this address (tcp://host:8786), or of a LocalCluster on "
                                            "this machine with 'local'. Needs sphidem[cluster]."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Workers of the local cluster "
                                          "(default: one per run, at most one per core)."),
):
    """The paper's §4: dam break into a cube pack and an irregular pack of equal mass and volume.

    Runs both (keeps completed runs, resumes interrupted ones) and writes the Figs 17-20 plots
    and comparison.csv into OUT. With several --dp, into OUT/dp<mm>mm per resolution, then
    series.csv/.md/.png in OUT: each headline quantity against dp, converged or not.
    """
    from .study.dam_break_shapes import StudyIncomplete, series, study

    dps = _dp_list(dp)
    _setup_logging()
    kw = dict(t_end=t_end, sets=sets, parallel=False if serial else None, side_by_side=side_by_side,
              scheduler=scheduler, workers=workers)
    try:
        if len(dps) > 1:
            rows = series(out, dps, **kw)
            print((out / "series.md").read_text())
            log.info("series in %s (%d quantities)", out, len(rows))
            return
        head = study(out, dp=dps[0] if dps else None, **kw)
    except StudyIncomplete as exc:
        print(f"sphidem: {exc}", file=sys.stderr)
        raise typer.Exit(1 if "interrupted" in str(exc) else 3)
    print(json.dumps(head, indent=2))
    log.info("comparison in %s", out)


def main(argv=None) -> None:
    """Entry point: run the app, turning bad input into one line and exit status 2."""
    try:
        app(args=argv, standalone_mode=True)
    except InputError as exc:
        print(f"sphidem: error: {exc}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
