//! The case-file schema of a rigid body (`[body]`, method.md §6). Every key has a unit and
//! a default; `docs/case-reference.md` documents them.

use serde::{Deserialize, Serialize};

/// Shape of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BodyShape {
    /// A symmetric wedge with vertical sides above the knuckles and a flat lid
    /// (`deadrise_deg`, `breadth`, `side_height`); its reference point is the keel.
    #[default]
    Wedge,
    /// A closed polygon (`vertices`, relative to the reference point).
    Polygon,
    /// 3D: a closed triangle mesh read from STL (`mesh`, `mesh_scale`), its coordinates
    /// relative to the reference point (docs/dimensions.md, "Mesh bodies").
    Mesh,
}

/// How a body moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BodyMotion {
    /// Translation in x and z under gravity and the fluid force, M dV/dt = F + M g (method.md §6),
    /// in the same predictor–corrector stages as the fluid.
    #[default]
    Free,
    /// Constant velocity (`velocity_x`, `velocity`); zero holds the body still.
    Prescribed,
}

/// Which fluid force drives a free body (both are always written to `body.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ForceMethod {
    /// method.md §6: wall pressure sampled in a rectangle on the fluid side of each wall
    /// particle, F = −Σ p n dS (the paper's method, after Oger et al. 2006).
    #[default]
    Pressure,
    /// The reaction to what the body exerts on the fluid (the repulsion and the dummy
    /// particles' pair forces), F = −Σ m_i a_i
    /// (what DualSPHysics sums): exactly momentum-conserving, noisier.
    Interaction,
}

/// How the method.md §6 pressure force reads the wall pressure p_M at each wall particle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PressureReading {
    /// method.md (6.1)–(6.2): the fluid particles in a rectangle on the fluid side, projected
    /// and averaged (the paper's, after Oger et al. 2006).
    #[default]
    Rectangle,
    /// method.md (6.6): the kernel-normalised extrapolation at the wall particle itself,
    /// the dummy particles' formula (Adami et al. 2012), dry below
    /// `pressure_min_kernel_sum`.
    Kernel,
}

/// How a body holds the fluid off its surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BodyBoundary {
    /// method.md §4 repulsive particles dx·`wall_offset_over_dx` inside the surface (the paper's).
    /// The fluid's kernel is cut off at the surface.
    Repulsive,
    /// Dummy particles filling the body to the depth of the kernel support, with the
    /// pressure extrapolated from the fluid around them (Adami, Hu & Adams 2012, J. Comput.
    /// Phys. 231, 7057): they complete the fluid's kernel sums, so the pressure next to the
    /// surface stays hydrostatic at rest. A departure from method.md §4.
    Dummy,
    /// Both: dummy particles in the sums and the method.md §4 repulsion as a guard against
    /// penetration (dummies alone let a few particles into a wedge entering at 6 m/s).
    #[default]
    DummyRepulsive,
}

/// The velocity the body's dummy particles carry in the fluid's pair terms (continuity,
/// XSPH, the dissipation), method.md (6.8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DummyVelocity {
    /// The body's velocity (Adami et al. 2012 for the continuity equation).
    #[default]
    Body,
    /// The fluid's velocity extrapolated to the dummy with its normal part relative to the
    /// body mirrored (free slip): a particle approaching the surface meets one approaching
    /// it as fast, as at a mirror wall (the wall state of Zhang, Hu & Adams 2017).
    Mirrored,
}

impl BodyBoundary {
    /// True with dummy particles.
    pub fn has_dummies(self) -> bool {
        matches!(self, Self::Dummy | Self::DummyRepulsive)
    }
    /// True with the method.md §4 repulsion.
    pub fn repels(self) -> bool {
        matches!(self, Self::Repulsive | Self::DummyRepulsive)
    }
}

/// A rigid body (method.md §6, §10.2). Its wall particles sit on the surface at the fluid spacing
/// dx and repel the fluid as method.md §4. Units: SI (m, s, kg per metre of length in 2D).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Shape.
    #[serde(default)]
    pub shape: BodyShape,
    /// Wedge deadrise angle β (degrees), in (0, 90).
    #[serde(default = "default_deadrise")]
    pub deadrise_deg: f64,
    /// Wedge breadth between the knuckles (m).
    #[serde(default = "default_breadth")]
    pub breadth: f64,
    /// Wedge: height of the vertical sides above the knuckles (m).
    #[serde(default = "default_side_height")]
    pub side_height: f64,
    /// Polygon vertices relative to the reference point (m), in either orientation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vertices: Vec<[f64; 2]>,
    /// `shape = "mesh"`: the STL file (ASCII or binary; relative to the case file's folder,
    /// else to the working directory, else one of the meshes built in from `cases/meshes/`
    /// by file name). The resolved case holds the path it was read from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    /// `shape = "mesh"`: metres per unit of the STL file's coordinates (e.g. 0.001 for a
    /// file in mm). Default 1.
    #[serde(default = "default_mesh_scale")]
    pub mesh_scale: f64,
    /// Initial x of the reference point (m). Default: the middle of the tank.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    /// 3D: initial y of the reference point, the middle of the body's length (m). Default:
    /// the middle of the tank's width. With `body.length`, y = 0 puts the mid-length on the
    /// tank's mirror face y = 0, a symmetry plane: half the body is simulated
    /// ([`BodySpec::on_symmetry_plane`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
    /// 3D: the body's length along y (m), its section extruded over it with both ends
    /// closed. Absent: the section spans the tank's periodic width (`tank.periodic_y`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Initial height of the reference point (the wedge's keel) above the undisturbed free
    /// surface (m); negative: below it.
    #[serde(default = "default_keel_height")]
    pub keel_height: f64,
    /// Mass per metre of length (kg/m). method.md §10.2: 241 kg for the 1 m drop-test rig.
    #[serde(default = "default_body_mass")]
    pub mass: f64,
    /// Initial vertical velocity (m/s, negative downward).
    #[serde(default)]
    pub velocity: f64,
    /// Initial horizontal velocity (m/s).
    #[serde(default)]
    pub velocity_x: f64,
    /// `"free"` or `"prescribed"` (constant velocity).
    #[serde(default)]
    pub motion: BodyMotion,
    /// Which force drives a free body: `"pressure"` (method.md §6) or `"interaction"`.
    #[serde(default)]
    pub force_method: ForceMethod,
    /// How the body holds the fluid off: `"repulsive"` (method.md §4), `"dummy"` (kernel-
    /// completing dummy particles, Adami et al. 2012) or `"dummy-repulsive"` (both).
    #[serde(default)]
    pub boundary: BodyBoundary,
    /// Put back a fluid particle that a step carried into the body, as the mirror walls do
    /// (`tank.reflect_crossings`). Resolved default: on for `boundary = "dummy"`, whose
    /// dummy rows leave the body's inside empty, so that a particle pushed through them at an
    /// impact stays there; off with the repulsion (the paper's method as it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflect_crossings: Option<bool>,
    /// The dummies' velocity in the pair terms (method.md (6.8)): `"body"` or `"mirrored"`.
    #[serde(default)]
    pub dummy_velocity: DummyVelocity,
    /// Length of the measuring section (m): `body.csv`'s `fz_section` is fz times it
    /// (method.md §6: the drop test measured a 0.2 m section).
    #[serde(default = "default_section")]
    pub section_length: f64,
    /// How p_M is read: `"rectangle"` (method.md (6.1)–(6.2), the paper's) or `"kernel"`
    /// (method.md (6.6)).
    #[serde(default)]
    pub pressure_reading: PressureReading,
    /// With `pressure_reading = "kernel"`: a wall particle whose fluid kernel sum
    /// Σ_f W V_f is below this is dry and carries P0 (–; ½ at a flat wall in full contact).
    #[serde(default = "default_min_kernel_sum")]
    pub pressure_min_kernel_sum: f64,
    /// method.md §6 sampling rectangle: its length along the wall, S_sensor, over dx (–).
    #[serde(default = "default_sensor_length")]
    pub sensor_length_over_dx: f64,
    /// method.md §6 sampling rectangle: its depth normal to the wall, d, over h (–).
    #[serde(default = "default_sensor_depth")]
    pub sensor_depth_over_h: f64,
    /// Repulsive strength D0 of the body's wall particles (m²/s²). Default: the tank's
    /// `boundary.d0` (5 g H). For the method.md §10.2 wedge 5 g H = 59 m²/s², about 1.6 V² at
    /// 6.15 m/s: a particle arriving at V is stopped within about a fifth of r0 (∫ f dr = V²/2
    /// at r = 0.83 r0), and the wall holds the peak impact pressure (Cp ≈ 8, 150 kPa) on the
    /// first fluid layer at r ≈ 0.9 r0 (f = p/(ρ dx)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d0: Option<f64>,
    /// Depth of the repulsive particles below the body surface, over dx (–). With 0.5 the
    /// fluid, held about r0 = dx from them, sits dx/2 outside the surface, as a lattice
    /// particle sits dx/2 from the face of its cell (the tank's repulsive walls stand dx/2
    /// outside its faces for the same reason); the surface itself carries the pressure
    /// sensors and the surface elements.
    #[serde(default = "half")]
    pub wall_offset_over_dx: f64,
    /// Fluid particles inside the body or closer than this many dx to its surface at the
    /// start are removed (–); 0.4 removes the lattice particles whose cells the body covers.
    #[serde(default = "default_clearance")]
    pub clearance_over_dx: f64,
    /// Height of the undisturbed free surface (m). Default: the top of the tallest block.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_surface: Option<f64>,
    /// Width of the centred moving average of `body.csv`'s `fz_filtered` (s); the peak
    /// figures of `summary.json` are given raw and filtered. Post-processing only: the
    /// motion uses the raw force. 0: no filtering.
    #[serde(default = "default_filter_window")]
    pub filter_window: f64,
    /// Width of the centred moving average that `summary.json`'s `fz_noise_rms_over_peak`
    /// measures the force's particle noise about (s). Post-processing only.
    #[serde(default = "default_noise_window")]
    pub noise_window: f64,
    /// Times of the `cp_t<time>.csv` pressure-coefficient files (s); method.md §10.2.
    #[serde(default = "default_cp_times")]
    pub cp_times: Vec<f64>,
    /// Bin width in z/(V t) of the time-pooled Cp profile of a constant-speed wedge
    /// (`summary.json`'s `cp_similarity_pooled`, [`crate::analysis::wedge::pooled_peak`]) (–).
    #[serde(default = "default_similarity_bin")]
    pub similarity_bin: f64,
    /// Time of the pressure-field picture `field_t<time>.png` (s); none when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_time: Option<f64>,
    /// Measured force: a built-in table of `reference/` or a CSV path (columns `t_s`, and `F3_measured_N` on the
    /// measuring section), drawn over `force_vertical.png`; t = 0 at keel contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_reference: Option<String>,
    /// Measured downward velocity: a built-in table of `reference/` or a CSV path (columns `t_s`,
    /// `V_measured_m_per_s`), drawn over `velocity_vertical.png`; t = 0 at keel contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_reference: Option<String>,
}

fn default_deadrise() -> f64 {
    30.0
}
fn default_breadth() -> f64 {
    0.5
}
fn default_side_height() -> f64 {
    0.1
}
fn default_keel_height() -> f64 {
    0.04
}
fn default_body_mass() -> f64 {
    241.0
}
fn default_section() -> f64 {
    0.2
}
fn default_sensor_length() -> f64 {
    2.0
}
fn default_min_kernel_sum() -> f64 {
    0.2
}
fn default_sensor_depth() -> f64 {
    2.5
}
fn half() -> f64 {
    0.5
}
fn default_clearance() -> f64 {
    0.4
}
fn default_filter_window() -> f64 {
    1.0e-3
}

fn default_noise_window() -> f64 {
    2e-3
}
fn default_mesh_scale() -> f64 {
    1.0
}
fn default_similarity_bin() -> f64 {
    0.05
}
fn default_cp_times() -> Vec<f64> {
    vec![0.01085, 0.0223, 0.0267]
}

impl BodySpec {
    /// `body.reflect_crossings`, or its default for the body's boundary before
    /// [`super::Case::resolve`] filled it in.
    pub fn reflects_crossings(&self) -> bool {
        self.reflect_crossings
            .unwrap_or(self.boundary == BodyBoundary::Dummy)
    }

    /// 3D: true if the body is centred on the tank's face y = 0 (`body.y = 0` with
    /// `body.length`, or a mesh symmetric about its plane y = 0): validation admits that
    /// only where the face is a mirror wall, which makes it a symmetry plane through the
    /// body's mid-length.
    pub fn on_symmetry_plane(&self) -> bool {
        (self.length.is_some() || self.shape == BodyShape::Mesh) && self.y == Some(0.0)
    }

    /// Makes a relative `mesh` path that names a file in the case file's folder `dir`
    /// that file's absolute path (the resolved case then runs from any folder).
    pub fn resolve_mesh_path(&mut self, dir: &std::path::Path) {
        if let Some(m) = &self.mesh
            && std::path::Path::new(m).is_relative()
            && let Ok(p) = dir.join(m).canonicalize()
        {
            self.mesh = Some(p.display().to_string());
        }
    }
}
