//! The case-file schema. Every key has a unit and a default; `docs/case-reference.md`
//! documents them and the built-in cases in `cases/` show them in use.

use super::body_spec::BodySpec;
use super::probe_spec::{Gauges, Sensors};
use crate::boundary::Slip;
use crate::density::DensityReinit;
use crate::integrate::Integrator;
use crate::kernel::KernelKind;
use crate::physics::artificial_viscosity::ArtificialViscosity;
use crate::physics::params::Dissipation;
use crate::physics::shifting::Shifting;
use crate::rheology::Rheology;
use serde::{Deserialize, Serialize};

/// A complete case: geometry, fluid, numerics, output.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Short name, used for the default output folder `out/<name>`.
    pub name: String,
    /// One line saying what the case is.
    #[serde(default)]
    pub description: String,
    /// Number of space dimensions, 2 or 3 (method.md §1). In 2D coordinates are `[x, z]`
    /// and masses, forces and energies are per metre of span; in 3D they are `[x, y, z]`,
    /// z vertical in both.
    #[serde(default = "default_dimension")]
    pub dimension: usize,
    /// The rectangular tank.
    pub tank: Tank,
    /// Fluid properties and the fluid blocks.
    pub fluid: FluidSpec,
    /// Discretisation.
    pub numerics: Numerics,
    /// Artificial viscosity (method.md §2).
    #[serde(default)]
    pub viscosity: ArtificialViscosity,
    /// Particle shifting (method.md (2.11)–(2.12)); off by default (the paper's method).
    #[serde(default)]
    pub shifting: Shifting,
    /// Physical viscosity: the rheological law and the stress discretisation (method.md §7).
    #[serde(default)]
    pub rheology: Rheology,
    /// Repulsive boundary particles (method.md §4).
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// Time span and output intervals.
    pub time: TimeSpec,
    /// Runtime guards.
    #[serde(default)]
    pub guards: Guards,
    /// Dam-break front analysis (method.md §9); absent for other cases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dambreak: Option<DamBreak>,
    /// Channel-flow profile analysis; absent for other cases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<Channel>,
    /// A rigid body in the fluid (method.md §6, §10.2); absent for fluid-only cases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<BodySpec>,
    /// Pressure sensors at fixed points (method.md §9); absent without.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Sensors>,
    /// Water-level gauges along vertical lines (method.md (9.6)); absent without.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauges: Option<Gauges>,
}

/// How the tank walls are modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallModel {
    /// method.md §4 image particles mirrored across the walls.
    Mirror,
    /// method.md §4 repulsive boundary particles along the walls.
    Repulsive,
}

/// A rectangular tank with its lower-left inner corner at the origin.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Inner length along x (m).
    pub length: f64,
    /// Inner height along z (m); the domain ends there (open top unless `closed_top`).
    pub height: f64,
    /// Wall model.
    #[serde(default = "default_walls")]
    pub walls: WallModel,
    /// Velocity condition for mirror walls.
    #[serde(default)]
    pub slip: Slip,
    /// Close the tank with a lid at z = height.
    #[serde(default)]
    pub closed_top: bool,
    /// Pressure given to mirror images: `"hydrostatic"` adds the hydrostatic difference
    /// ρ_i g·(x_image − x_i) to the source's pressure (as method.md §6 corrects sensor
    /// pressures); `"same"` copies it unchanged (the paper's, method.md §4). With `"same"` the
    /// wall layer lacks the weight of the fluid mirrored below it, and a tank at rest does
    /// not stay at rest when the Balsara switch is on (measured: max speed 0.05 m/s after
    /// 0.25 s instead of 5e-4 m/s).
    #[serde(default)]
    pub image_pressure: ImagePressure,
    /// Mirror walls: let a particle–image pair attract when its pressure sum
    /// p_i/ρ_i² + p_j/ρ_j² is negative (fluid under tension pulled towards the wall). The
    /// default `false` bounds that sum at zero for image pairs: a wall pushes, never pulls.
    /// With `true` the thin front of a dam break is drawn into the bed.
    #[serde(default)]
    pub wall_tension: bool,
    /// Mirror walls: reflect a particle that a step carried across a wall back into the
    /// fluid (counted in `series.csv` as `wall_reflections`); otherwise the run stops.
    #[serde(default = "yes")]
    pub reflect_crossings: bool,
    /// Periodic along x: no side walls; a particle leaving at x = length comes back at
    /// x = 0 and particles within the kernel support of one end see those of the other.
    /// `tank.length` is then the period and must be a whole number of `numerics.dx`.
    #[serde(default)]
    pub periodic_x: bool,
    /// 3D only: inner width along y (m); the tank spans 0 ≤ y ≤ width.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// 3D only: periodic along y (no walls at y = 0 and y = width; `tank.width` is then the
    /// period and must be a whole number of `numerics.dx`).
    #[serde(default, skip_serializing_if = "is_false")]
    pub periodic_y: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn default_dimension() -> usize {
    2
}

/// Pressure of mirror images (`tank.image_pressure`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ImagePressure {
    /// The source's pressure plus the hydrostatic difference across the wall.
    #[default]
    Hydrostatic,
    /// The source's pressure unchanged.
    Same,
}

fn default_walls() -> WallModel {
    WallModel::Mirror
}

/// Fluid properties (method.md §2 equation of state) and where the fluid starts.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Reference density ρ0 (kg/m³).
    #[serde(default = "default_rho0")]
    pub rho0: f64,
    /// Reference sound speed c0 (m/s); method.md §2: ten times the largest expected speed.
    pub c0: f64,
    /// Largest expected flow speed U_max (m/s), used only to check c0 ≥ 10 U_max (method.md §2).
    /// Default: 2 sqrt(g H), the front speed of a dam break of the tallest block's height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_max: Option<f64>,
    /// Tait exponent γ (–).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Background pressure P0 (Pa).
    #[serde(default)]
    pub p0: f64,
    /// Tait density offset D1 (–).
    #[serde(default)]
    pub d1: f64,
    /// Pressure floor p_min (Pa): the equation of state gives max(p, p_min). Not part of
    /// the paper's method (method.md §11 D13): absent, the default, means no floor. A floor
    /// at 0 takes away the tension that pulls free-surface particles into clumps (the
    /// tensile instability); docs/dambreaks.md has the measurements.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_min: Option<f64>,
    /// Gravity vector (m/s²): `[x, z]` in 2D, `[x, y, z]` in 3D. Default: 9.81 m/s²
    /// downwards along z (written out in the resolved case).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<Vec<f64>>,
    /// Start from the method.md §5 hydrostatic state (else uniform ρ0, p = P0).
    #[serde(default = "yes")]
    pub hydrostatic: bool,
    /// Rectangular blocks of fluid on a square lattice of spacing dx.
    pub blocks: Vec<Block>,
    /// Each initial particle moved by a random displacement, uniform in
    /// [−jitter_over_dx, jitter_over_dx] · dx per coordinate (–; 0, the default: the exact
    /// lattice). For ensembles that measure how far a result moves with round-off-sized
    /// changes of the start (e.g. 1e-6).
    #[serde(default)]
    pub jitter_over_dx: f64,
    /// Seed of the jitter's random numbers (PCG64): the same seed, the same start.
    #[serde(default = "default_jitter_seed")]
    pub jitter_seed: u64,
}

fn default_jitter_seed() -> u64 {
    1
}

fn default_rho0() -> f64 {
    1000.0
}
fn default_gamma() -> f64 {
    7.0
}
/// The default gravity of a case of `dimension` (m/s²): 9.81 downwards along z, `[0, 0,
/// -9.81]` in 3D and `[0, -9.81]` otherwise (validation refuses dimensions other than 2 and 3).
pub fn default_gravity(dimension: usize) -> Vec<f64> {
    if dimension == 3 {
        vec![0.0, 0.0, -9.81]
    } else {
        vec![0.0, -9.81]
    }
}
fn yes() -> bool {
    true
}

/// A rectangle `x[0] ≤ x ≤ x[1]`, `z[0] ≤ z ≤ z[1]` (in 3D a box, also `y[0] ≤ y ≤ y[1]`)
/// filled with particles at spacing dx, the first row and column dx/2 inside its edges. Its
/// top is the free surface of the method.md §5 hydrostatic start.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// x-range (m).
    pub x: [f64; 2],
    /// 3D only: y-range (m). Default: the tank's whole width, [0, tank.width].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 2]>,
    /// z-range (m).
    pub z: [f64; 2],
}

/// Discretisation parameters.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Numerics {
    /// Initial particle spacing dx (m). Everything given per dx scales with it.
    pub dx: f64,
    /// Smoothing length h over dx (–).
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// Smoothing kernel.
    #[serde(default)]
    pub kernel: KernelKind,
    /// CFL number of the method.md §2 time step, in [0.1, 0.25).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// A fixed time step (s) instead of the method.md §2 criterion; none (the default) uses the
    /// criterion. Meant for comparisons at equal steps; a step above the criterion's
    /// start-up value is warned about and may go unstable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed_dt: Option<f64>,
    /// XSPH ε (–), method.md §2.
    #[serde(default = "default_xsph")]
    pub xsph_eps: f64,
    /// Density re-initialisation method (method.md §3).
    #[serde(default)]
    pub density_reinit: DensityReinit,
    /// Steps between re-initialisations (method.md §3: 35).
    #[serde(default = "default_reinit_every")]
    pub reinit_every: u64,
    /// MLS falls back to Shepard above this 1-norm condition number of the moment matrix.
    #[serde(default = "default_mls_cond")]
    pub mls_max_condition: f64,
    /// Neighbour cells per kernel support radius (performance only: 2 tests fewer
    /// candidate pairs than 1; results differ only in summation order).
    #[serde(default = "default_cells_per_support")]
    pub cells_per_support: usize,
    /// Steps between reorderings of the particles by neighbour cell (memory locality only;
    /// the physics does not depend on it).
    #[serde(default = "default_reorder")]
    pub reorder_every: u64,
    /// δ of the δ-SPH density diffusion with hydrostatic correction (0 = off, the paper's
    /// method; 0.1 is the usual value).
    #[serde(default)]
    pub delta_sph: f64,
    /// Use the artificial viscosity Π_ij (method.md §2; the paper's only viscosity for water).
    /// Default: on when `rheology.model = "none"`, off otherwise (method.md §7: non-Newtonian
    /// fluids run without it). The resolved case states the value used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub artificial_viscosity: Option<bool>,
    /// The pair terms' dissipation (method.md §2): `"artificial"` (the default: Π_ij and
    /// δ-SPH as `artificial_viscosity` and `delta_sph` set them) or `"riemann"` (the
    /// low-dissipation Riemann solver's terms (2.13)–(2.14) in their place).
    #[serde(default)]
    pub dissipation: Dissipation,
    /// The Riemann dissipation's limiter η (–, method.md (2.14); Zhang et al. 2017: 3).
    #[serde(default = "default_riemann_limiter")]
    pub riemann_limiter: f64,
    /// The time integration (method.md §8): `"predictor-corrector"` (the default, the
    /// paper's: two force evaluations a step) or `"verlet"` (8.4)–(8.6) (one).
    #[serde(default)]
    pub integrator: Integrator,
    /// Verlet: the steps between the Euler steps (8.6), which keep the leaps over 2 Δt of
    /// the even and the odd steps together (steps; 1: every step). DualSPHysics's
    /// `VerletSteps` is 40; the free-drop wedge stops at 40, `dambreak-3d` at 5, the
    /// Martin & Moyce dam break and the box at rest at 1; 3 runs all four
    /// (docs/performance.md, "One evaluation a step").
    #[serde(default = "default_verlet_euler_every")]
    pub verlet_euler_every: u64,
}

fn default_verlet_euler_every() -> u64 {
    3
}

fn default_riemann_limiter() -> f64 {
    3.0
}

fn default_h_over_dx() -> f64 {
    1.3
}
fn default_cfl() -> f64 {
    0.2
}
fn default_xsph() -> f64 {
    0.5
}
fn default_reinit_every() -> u64 {
    35
}
fn default_mls_cond() -> f64 {
    1.0e3
}
fn default_cells_per_support() -> usize {
    2
}
fn default_reorder() -> u64 {
    10
}

/// Repulsive boundary particles (method.md §4).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Strength D0 (m²/s²). Default: 5 g H with H the height of the tallest fluid block
    /// (Monaghan 1994's choice; see method.md §11 D3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d0: Option<f64>,
    /// Cut-off r0 over dx (–); the paper's r0 is the initial spacing.
    #[serde(default = "one")]
    pub r0_over_dx: f64,
    /// Spacing of boundary particles over dx (–).
    #[serde(default = "one")]
    pub spacing_over_dx: f64,
    /// Repulsive exponent p1.
    #[serde(default = "default_p1")]
    pub p1: i32,
    /// Attractive exponent p2.
    #[serde(default = "default_p2")]
    pub p2: i32,
    /// Extra lines of repulsive particles (fluid on the left of the direction of travel).
    #[serde(default)]
    pub polylines: Vec<Polyline>,
}

impl Default for BoundarySpec {
    fn default() -> Self {
        Self {
            d0: None,
            r0_over_dx: 1.0,
            spacing_over_dx: 1.0,
            p1: 12,
            p2: 6,
            polylines: Vec::new(),
        }
    }
}

fn one() -> f64 {
    1.0
}
fn default_p1() -> i32 {
    12
}
fn default_p2() -> i32 {
    6
}

/// A polyline of repulsive boundary particles.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Polyline {
    /// Vertices (m).
    pub points: Vec<[f64; 2]>,
    /// Join the last vertex to the first.
    #[serde(default)]
    pub closed: bool,
}

/// Time span and outputs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// End time (s).
    pub t_end: f64,
    /// Interval of `series.csv` rows and front samples (s).
    #[serde(default = "default_output_every")]
    pub output_every: f64,
    /// Interval of VTU snapshots (s); 0 = none.
    #[serde(default)]
    pub vtk_every: f64,
    /// 3D: the plane y = const of the plane pictures (`plane_*.png`, `pressure_final.png`)
    /// (m). Default: the lattice row next to the tank's mid-plane, or next to y = 0 when
    /// the body sits on the symmetry plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plane_y: Option<f64>,
}

fn default_output_every() -> f64 {
    1.0e-3
}

/// Runtime guards: a run stops with a diagnosis when one trips.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Guards {
    /// Smallest allowed ρ/ρ0 (–).
    #[serde(default = "default_rho_min")]
    pub rho_ratio_min: f64,
    /// Largest allowed ρ/ρ0 (–).
    #[serde(default = "default_rho_max")]
    pub rho_ratio_max: f64,
    /// Smallest allowed time step (s).
    #[serde(default = "default_dt_min")]
    pub dt_min: f64,
}

impl Default for Guards {
    fn default() -> Self {
        Self {
            rho_ratio_min: default_rho_min(),
            rho_ratio_max: default_rho_max(),
            dt_min: default_dt_min(),
        }
    }
}

fn default_rho_min() -> f64 {
    0.5
}
fn default_rho_max() -> f64 {
    1.5
}
fn default_front_gap() -> f64 {
    3.0
}
fn default_dt_min() -> f64 {
    1.0e-10
}

/// Dam-break front tracking (method.md §9): X* = (x − L0)/H0, T* = t sqrt(g/H0).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DamBreak {
    /// Initial column length L0 (m), from the back wall at x = 0.
    pub l0: f64,
    /// Initial column height H0 (m).
    pub h0: f64,
    /// The front is the last particle before an empty strip wider than this many dx
    /// (droplets thrown ahead across such a strip are not the front) (–).
    #[serde(default = "default_front_gap")]
    pub front_gap_over_dx: f64,
    /// Window over which `front.csv`'s mean front speed V* = ΔX*/ΔT* is taken (in T* units).
    #[serde(default = "one")]
    pub speed_window: f64,
    /// Reference front data: built-in tables of `reference/` or CSV paths, columns T = t sqrt(g H0)/L0 and
    /// Z = x/L0 (Martin & Moyce notation). The first file is the one errors are computed
    /// against; the others are drawn in the plot.
    #[serde(default)]
    pub reference: Vec<String>,
}

/// Channel flow between no-slip plates at z = 0 and z = `tank.height` (lid closed),
/// periodic along x and driven by `fluid.gravity[0]`: velocity profiles against the exact
/// solutions of `analysis::channel` (validation/README.md §5).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// Times at which `profile.csv` gets a profile (s); the run's last time is always added.
    #[serde(default)]
    pub times: Vec<f64>,
    /// Exact solution to compare with: "transient" (Morris et al. 1997 start-up series,
    /// Newtonian only) or "steady" (slit-flow solution of the case's rheology).
    #[serde(default)]
    pub exact: ChannelExact,
    /// The SPH plug edge is where u falls to (1 − `plug_tolerance`) of the centre speed (–).
    #[serde(default = "default_plug_tolerance")]
    pub plug_tolerance: f64,
}

fn default_plug_tolerance() -> f64 {
    0.01
}

/// Which exact channel solution a case is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ChannelExact {
    /// Newtonian start-up from rest (series of Morris et al. 1997).
    Transient,
    /// Steady slit flow of the case's law.
    #[default]
    Steady,
}
