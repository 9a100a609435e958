"""The case file schema (DESIGN §9): TOML sections validated by pydantic.

Every field documents its unit. Unknown keys are errors. Closed choices are strings.
"""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class CaseSection(Section):
    name: str = Field("case", description="case name, used for the default output directory")
    t_end: float = Field(..., gt=0, description="simulated time to reach, s")


class OutputSection(Section):
    dir: Optional[str] = Field(None, description="run directory (default runs/<case name>)")
    every: Optional[float] = Field(None, gt=0, description="s between snapshots (VTK, grains.csv); default t_end/50")
    log_every: float = Field(10.0, gt=0, description="wall-clock s between progress lines in log.txt")
    vtk: bool = Field(True, description="write VTK snapshots (.vtu + .pvd)")
    vtk_times: list[float] = Field(default_factory=list, description="write VTK only at these times, s "
                                   "(default: at every snapshot); the tables keep every snapshot")
    leaks: bool = Field(False, description="write leaks.csv at every snapshot: fluid particles inside a grain "
                        "(φ > 0), behind a tank wall, and excluded by reason (sphidem.run.leaks)")

    @field_validator("vtk_times")
    @classmethod
    def _sorted(cls, v):
        if any(t < 0 for t in v) or list(v) != sorted(v):
            raise ValueError("times must be ≥ 0 and ascending")
        return v


class RunSection(Section):
    backend: Literal["cpu", "cuda"] = Field("cpu", description="where the solver runs: \"cpu\" (numba threads) or "
                                           "\"cuda\" (an NVIDIA GPU through numba-cuda, `pip install sphidem[cuda]`: "
                                           "fluid, grains and coupling); `sphidem run --backend` overrides")
    precision: Literal["float64", "mixed"] = Field("float64", description="\"float64\" (the reference) or \"mixed\": "
                                                  "float32 arithmetic in each SPH pair term, float64 positions, integration "
                                                  "and sums (docs/backends.md)")
    checkpoint_minutes: float = Field(10.0, gt=0, description="wall-clock minutes between checkpoints")
    parallel: bool = Field(True, description="threaded kernels (False: one thread; the same results bitwise)")
    threads: int = Field(0, ge=0, description="threads of the parallel kernels (0: SPHIDEM_THREADS if set, else "
                         "numba's count, all cores by default; capped at numba's pool; `sphidem run --threads N` "
                         "overrides)")
    adapt_threads: bool = Field(True, description="every 2 min of wall time, time 2 s of steps on the threads "
                                "and 2 s on one, and keep the faster (beside a busy process one can be faster; "
                                "the results do not depend on the count)")
    max_fluid_out_fraction: float = Field(0.01, ge=0, le=1, description="fraction of the fluid particles that may be "
                                          "excluded (left the domain, passed through a wall or left the density range) before the run stops")
    rho_out: tuple[float, float] = Field((0.7, 1.3), description="fluid particles with a density outside these "
                                         "multiples of ρ0 are excluded (DualSPHysics RhopOutMin/Max: 700/1300 kg/m³)")
    lone_droplets: Literal["rho0", "exclude"] = Field("rho0", description="a fluid particle whose density fell "
                                                     "under rho_out's low limit with no other fluid particle within "
                                                     "2h (a droplet left alone by the water or a solid face): \"rho0\" "
                                                     "returns its density to ρ0 (a droplet in air is at atmospheric "
                                                     "pressure) and counts it; \"exclude\" removes it, as DualSPHysics does")
    relax_overlaps: bool = Field(False, description="separate grains overlapping at start by a short DEM relaxation")
    max_initial_overlap: float = Field(0.05, ge=0, description="largest initial overlap accepted, as a fraction of the grain's equivalent radius")

    @field_validator("rho_out")
    @classmethod
    def _rho_out(cls, v):
        if not (0.0 < v[0] < 1.0 < v[1]):
            raise ValueError("expected [low, high] with 0 < low < 1 < high (multiples of ρ0)")
        return v


class DomainSection(Section):
    size: Vec3 = Field(..., description="tank box from the origin, m")
    open_top: bool = Field(True, description="no wall at the top of the tank")

    @field_validator("size")
    @classmethod
    def _positive(cls, v):
        if min(v) <= 0:
            raise ValueError("every side must be > 0 m")
        return v


class DemSection(Section):
    kn: float = Field(3.0e4, gt=0, description="normal stiffness per node, N/m (N/m³ with per_area)")
    kt: float = Field(2.7e4, ge=0, description="tangential stiffness per node, N/m (N/m³ with per_area)")
    friction: float = Field(0.4, ge=0, description="Coulomb friction coefficient, grain–grain")
    wall_friction: Optional[float] = Field(None, ge=0, description="Coulomb coefficient, grain–wall (default: friction)")
    restitution: float = Field(0.6, gt=0, le=1, description="normal restitution coefficient of a contact")
    per_area: bool = Field(False, description="scale node stiffness by the node's area weight")
    damping: Literal["none", "local", "viscous"] = Field("none", description="numerical damping for settling")
    damping_coefficient: float = Field(0.0, ge=0, description="Cundall α (-) or viscous c (1/s)")
    dt: Optional[float] = Field(None, gt=0, description="time step, s (default: 0.1·√(m_min/k_eff))")
    dt_safety: float = Field(0.1, gt=0, le=1, description="factor of the stable time-step estimate")
    gravity: Vec3 = Field((0.0, 0.0, -9.81), description="m/s²")


class GrainSpec(Section):
    shape: Literal["sphere", "box", "ellipsoid", "image", "mesh", "ct-sample"] = Field(..., description="shape source")
    radius: Optional[float] = Field(None, gt=0, description="sphere radius, m")
    size: Optional[Vec3] = Field(None, description="box side lengths, m")
    semi_axes: Optional[Vec3] = Field(None, description="ellipsoid semi-axes, m")
    file: Optional[str] = Field(None, description="image or mesh file (relative to the case file)")
    voxel_size: Optional[float] = Field(None, gt=0, description="image voxel size, m (ct-sample default 1e-4)")
    label: Optional[int] = Field(None, ge=1, description="label in a labelled image / the CT sample")
    mesh_scale: float = Field(1.0, gt=0, description="factor from mesh units to m")
    density: float = Field(2650.0, gt=0, description="kg/m³")
    volume: Optional[float] = Field(None, gt=0, description="scale the shape to this volume, m³")
    equivalent_radius: Optional[float] = Field(None, gt=0, description="scale the shape to this equivalent radius, m")
    node_count: Optional[int] = Field(None, ge=4, description="about this many surface nodes")
    node_spacing: Optional[float] = Field(None, gt=0, description="node spacing, voxels (images) or m (shapes)")
    position: Vec3 = Field(..., description="centre of mass, m")
    orientation: Quat = Field((1.0, 0.0, 0.0, 0.0), description="quaternion w, x, y, z (body → world)")
    velocity: Vec3 = Field((0.0, 0.0, 0.0), description="m/s")
    angular_velocity: Vec3 = Field((0.0, 0.0, 0.0), description="rad/s, world frame")
    fixed: bool = Field(False, description="the grain does not move")

    @model_validator(mode="after")
    def _shape_fields(self):
        need = {"sphere": "radius", "box": "size", "ellipsoid": "semi_axes", "image": "file", "mesh": "file"}
        key = need.get(self.shape)
        if key and getattr(self, key) is None:
            raise ValueError(f"shape '{self.shape}' needs '{key}'")
        if self.shape == "image" and self.voxel_size is None:
            raise ValueError("shape 'image' needs 'voxel_size' (m)")
        if self.volume is not None and self.equivalent_radius is not None:
            raise ValueError("give at most one of 'volume' and 'equivalent_radius'")
        if sum(abs(c) for c in self.orientation) == 0:
            raise ValueError("orientation must be a non-zero quaternion")
        return self


class GrainLattice(Section):
    """Grains from the CT sample (or a shape list) placed on a loose lattice in a region."""

    source: Literal["ct-sample"] = Field("ct-sample", description="where the shapes come from")
    count: int = Field(..., ge=1, description="number of grains (shapes repeat as needed)")
    region_min: Vec3 = Field(..., description="lower corner of the lattice region, m")
    region_max: Vec3 = Field(..., description="upper corner of the lattice region, m")
    voxel_size: float = Field(1.0e-4, gt=0, description="voxel size given to the CT sample, m")
    equivalent_radius: Optional[float] = Field(None, gt=0, description="scale every shape to this equivalent radius, m")
    density: float = Field(2650.0, gt=0, description="kg/m³")
    node_spacing: Optional[float] = Field(None, gt=0, description="node spacing, voxels")
    shapes: int = Field(20, ge=1, description="how many distinct CT grains to draw shapes from")
    seed: int = Field(0, description="seed of the random shape choice and orientations")


class GrainPack(Section):
    """A block of equal-volume grains (cubes or real CT grains) dropped into place and settled.

    The grains sit on an nx × ny × nz lattice centred at ``center`` (x, y) above the floor; the
    DEM settles them with viscous damping for ``settle_time`` before the run (and the water)
    starts. Cubes and CT grains are scaled to the same volume 4/3·π·R_eq³, so with one density
    both packs have equal mass and volume.
    """

    shape: Literal["cube", "irregular"] = Field("irregular", description="cube, or real CT grains")
    count: tuple[int, int, int] = Field((3, 3, 2), description="grains along x, y and z")
    center: tuple[float, float] = Field(..., description="(x, y) of the pack's centre, m")
    equivalent_radius: float = Field(..., gt=0, description="R_eq of every grain, m (cube side = (4π/3)^⅓·R_eq)")
    density: float = Field(2650.0, gt=0, description="kg/m³")
    spacing: float = Field(1.15, gt=0.5, description="lattice spacing in x and y, in units of 2·R_eq")
    voxel_size: float = Field(1.0e-4, gt=0, description="voxel size given to the CT sample before scaling, m")
    node_spacing: Optional[float] = Field(None, gt=0, description="CT node spacing, voxels")
    node_count: Optional[int] = Field(None, ge=8, description="cube: about this many surface nodes "
                                      "(default: the mean node count of the CT grains)")
    shapes: int = Field(18, ge=1, description="how many distinct CT grains to draw shapes from")
    ct_file: Optional[str] = Field(None, description="the CT image to draw the irregular grains from (tif, nrrd, "
                                   "npy or raw; greyscale, binary or labelled), relative to the case file; "
                                   "default: the shipped sample")
    ct_kind: Literal["auto", "greyscale", "binary", "labels"] = Field("auto", description="how to read ct_file")
    ct_raw_shape: Optional[tuple[int, int, int]] = Field(None, description="shape of a raw ct_file, in the array's axis order")
    ct_raw_dtype: Optional[str] = Field(None, description="numpy dtype of a raw ct_file, e.g. uint8")
    seed: int = Field(0, description="seed of the CT shape choice and orientations")
    settle_time: float = Field(2.0, ge=0, description="longest DEM settling before the run, s")
    settle_tolerance: float = Field(1.0e-6, gt=0, description="settled when KE < this × potential energy released")
    settle_damping: float = Field(20.0, ge=0, description="viscous damping while settling, 1/s")
    mould: bool = Field(True, description="settle inside side walls around the footprint, then lift them")
    settle_free: bool = Field(True, description="with the mould lifted, settle again until at rest (false: the "
                              "run starts from the in-mould state and the mould is gone when the water is released)")
    settled_file: Optional[str] = Field(None, description="a settled.npz of an earlier run of the same pack to reuse")

    @field_validator("count")
    @classmethod
    def _count(cls, v):
        if min(v) < 1:
            raise ValueError("every count must be ≥ 1")
        return v


class FluidBlock(Section):
    min: Vec3 = Field(..., description="lower corner of a region filled with water, m")
    max: Vec3 = Field(..., description="upper corner, m")


class FluidSection(Section):
    density: float = Field(1000.0, gt=0, description="reference density ρ0, kg/m³")
    viscosity: float = Field(0.0, ge=0, description="laminar kinematic viscosity ν, m²/s (0: artificial only)")
    dp: float = Field(..., gt=0, description="particle spacing, m")
    blocks: list[FluidBlock] = Field(..., min_length=1, description="regions filled with water")


class SphSection(Section):
    hdp: float = Field(2.0, gt=0, description="smoothing length h / dp")
    coefsound: float = Field(20.0, ge=10, description="c0 / √(g H_swl)")
    alpha: float = Field(0.01, ge=0, description="artificial viscosity α")
    delta: float = Field(0.1, ge=0, description="Fourtakas density diffusion δ")
    boundary: Literal["dbc", "mdbc"] = Field("dbc", description="wall treatment")
    cfl: float = Field(0.2, gt=0, le=1, description="CFL number")
    h_swl: Optional[float] = Field(None, gt=0, description="still-water height for c0, m (default: the fluid's height)")
    resort_every: int = Field(10, ge=1, description="steps between re-sorting particles by cell")
    headroom: float = Field(0.0, ge=0, description="height above the tank kept in the fluid grid, m")
    mdbc_dry: Literal["pressure", "hydrostatic", "none"] = Field(
        "pressure", description="mDBC: when a wall particle is left out of the pressure term (dry): "
        "\"hydrostatic\": its ghost node is above the free surface; \"pressure\" (default): that, unless "
        "the fluid particle's pressure exceeds ρ0·g·2h (impacts); \"none\": never (DualSPHysics); "
        "see sphidem.sph.boundary")
    mdbc_corrector: bool = Field(
        True, description="mDBC: interpolate the wall particles' densities again for the corrector's forces (at "
        "n + ½); false: the corrector uses the predictor's, at n, as DualSPHysics does by default "
        "(MdbcCorrector = 0), which halves mDBC's cost")
    integrator: Literal["symplectic", "verlet"] = Field(
        "symplectic", description="time integration (DualSPHysics' StepAlgorithm): \"symplectic\", a predictor "
        "and a corrector, two interactions a step; \"verlet\", one interaction a step with an Euler step every "
        "verlet_steps (about half the cost a step at the same CFL time step); see sphidem.sph.integrator")
    verlet_steps: int = Field(40, ge=1, description="Verlet: an Euler step every this many steps (VerletSteps)")
    ghost_in_solid: Literal["mirror", "particle"] = Field(
        "mirror", description="mDBC with grains: where a boundary particle whose ghost node lies inside another "
        "solid (a grain, or the tank walls for a grain's particle) interpolates its density: at the ghost "
        "(English et al.) or at its own position (see sphidem.coupling.covered_ghosts)")
    grain_lattice: Literal["tank", "body", "surface", "fitted"] = Field(
        "body", description="where grains' boundary particles are sampled: on the fluid's lattice at the "
        "initial pose (\"tank\"), on a lattice of the body frame per shape (\"body\", default), or on that "
        "lattice with each layer moved along the normal onto the level (k + ½)dp under the surface "
        "(\"surface\"), or on the body-frame lattice fitted to the shape's extents, a box's first layer a "
        "spacing s/2 under each face, s within dp/(2n) of dp (\"fitted\"); see "
        "sphidem.coupling.grain_particles")
    min_pressure: Optional[float] = Field(
        None, le=0, description="floor of the Tait pressure, Pa: P = max(P, min_pressure); 0 keeps the water from "
        "pulling on walls, grains and itself below the ambient pressure, as where air can get in (a cavity "
        "open to the atmosphere); default none, tension allowed (DualSPHysics); see sphidem.physics.eos")
    impermeable: bool = Field(True, description="after each step, a fluid particle found behind a tank wall's "
                              "surface or inside a grain (φ > 0) goes back onto the surface and loses its inward "
                              "velocity, the grain taking the momentum; counted in leaks.csv and summary.json "
                              "(see sphidem.sph.impermeability)")
    wall_loads: bool = Field(False, description="also compute the fluid's acceleration of the fixed wall particles "
                             "(the load on the tank, FluidState.bound_acc); off, the boundary pass skips that work")
    grain_clearance: Optional[float] = Field(
        None, ge=0, le=1, description="fluid lattice sites closer than this many dp outside a grain's surface "
        "are removed at the start; default 0 with mDBC (only those inside: the lattice continues into the "
        "grain), 0.5 with DBC (see sphidem.case.fluid_scene)")


class ProbePoint(Section):
    name: str
    point: Vec3 = Field(..., description="m")


class Gauge(Section):
    name: str
    xy: tuple[float, float] = Field(..., description="m")


class Region(Section):
    name: str
    min: Vec3 = Field(..., description="lower corner, m")
    max: Vec3 = Field(..., description="upper corner, m")


class ProbeSection(Section):
    every: Optional[float] = Field(None, gt=0, description="s between probe samples (default output.every/10)")
    pressure: list[ProbePoint] = Field(default_factory=list, description="pressure probes")
    gauges: list[Gauge] = Field(default_factory=list, description="water-level gauges")
    regions: list[Region] = Field(default_factory=list, description="boxes whose water volume (m³) is recorded")


class Case(Section):
    case: CaseSection
    output: OutputSection = OutputSection()
    run: RunSection = RunSection()
    domain: DomainSection
    dem: DemSection = DemSection()
    grains: list[GrainSpec] = Field(default_factory=list)
    grain_lattice: list[GrainLattice] = Field(default_factory=list)
    pack: Optional[GrainPack] = None
    fluid: Optional[FluidSection] = None
    sph: SphSection = SphSection()
    probes: ProbeSection = ProbeSection()

    @model_validator(mode="after")
    def _something(self):
        if not self.grains and not self.grain_lattice and self.pack is None and self.fluid is None:
            raise ValueError("a case needs [fluid], [[grains]], [[grain_lattice]] or [pack]")
        return self
