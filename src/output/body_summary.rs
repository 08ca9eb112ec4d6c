//! The body figures of `summary.json` (method.md §9, §10.2): the force peak and its noise,
//! the comparison with the drop test, and the Cp peaks against the similarity solution.

use serde::Serialize;

/// Body figures in `summary.json`.
#[derive(Debug, Clone, Serialize, Default)]
pub struct BodySummary {
    /// Time of keel contact with the undisturbed surface (s; none if it never hit).
    pub impact_time: Option<f64>,
    /// Downward speed at contact (m/s).
    pub impact_speed: Option<f64>,
    /// Largest vertical force (N/m in 2D; N on the whole body in 3D).
    pub peak_fz: f64,
    /// Time of the largest vertical force (s).
    pub peak_fz_time: f64,
    /// Largest vertical force on the measuring section (N): in 2D the largest fz times
    /// `body.section_length`, in 3D the largest of the section's own force (6.8).
    pub peak_fz_section: f64,
    /// The force's particle noise: the RMS of fz minus its centred moving average over
    /// `body.noise_window`, from contact on, over the peak fz (–;
    /// [`crate::analysis::signal::noise_rms`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fz_noise_rms_over_peak: Option<f64>,
    /// The same for the interaction force (6.4), over its own peak (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fz_interaction_noise_rms_over_peak: Option<f64>,
    /// A constant-speed wedge: the noise of the driving and of the interaction force from
    /// contact until the Wagner wetted half-width reaches the knuckles, before the flow
    /// separates (that change is physics a 2 ms average cannot follow) (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_before_knuckles: Option<[f64; 2]>,
    /// 3D: the largest `fz_section_filtered`, the measuring section's force averaged over
    /// `body.filter_window` (N), what the drop-test comparison uses there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_fz_section_filtered: Option<f64>,
    /// 3D: its time (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_fz_section_filtered_time: Option<f64>,
    /// Largest `fz_filtered` (N/m).
    pub peak_fz_filtered: f64,
    /// Time of the largest `fz_filtered` (s).
    pub peak_fz_filtered_time: f64,
    /// max |fx| / max fz over the run (–).
    pub max_abs_fx_over_peak_fz: f64,
    /// Vertical impulse ∫ fz dt over the run (N s/m).
    pub impulse_z: f64,
    /// Downward speed at the end (m/s).
    pub final_speed: f64,
    /// Most fluid particles inside the body at any output time.
    pub max_fluid_inside: usize,
    /// F/(ρ V³ τ) fitted through the origin while the Wagner wetted half-width is below the
    /// knuckles (constant-speed wedges) (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_coefficient: Option<f64>,
    /// The references for that coefficient: von Kármán, generalised Wagner, Wagner (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_coefficient_theory: Option<[f64; 3]>,
    /// Largest Cp of each `cp_t<time>.csv`: (time, Cp_max, Zf at it).
    pub cp_max: Vec<(f64, f64, f64)>,
    /// A constant-speed wedge whose deadrise the similarity table has
    /// ([`crate::analysis::wedge::similarity_peak`]): at each `cp_t<time>.csv` before the
    /// Wagner knuckle wetting, (time, Cp_max, its z/(V t), Cp_max / exact − 1, z/(V t) −
    /// exact) (s, –, –, –, –).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cp_similarity: Vec<[f64; 5]>,
    /// The same instants pooled ([`crate::analysis::wedge::pooled_peak`], bins of
    /// `body.similarity_bin`): (Cp_max, its z/(V t), Cp_max / exact − 1, z/(V t) − exact,
    /// instants pooled) (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cp_similarity_pooled: Option<[f64; 5]>,
    /// Generalised-Wagner Cp_max for the wedge's deadrise (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cp_max_gen_wagner: Option<f64>,
    /// Experiment comparison, on the filtered force: peak time (simulated − measured) (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_time_error: Option<f64>,
    /// Experiment comparison, on the filtered force: peak section force (simulated −
    /// measured) (N).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_force_error: Option<f64>,
    /// Experiment comparison: max |V_sim − V_measured| until 20 ms after contact (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_max_error_20ms: Option<f64>,
    /// Consistency of the experiment: max |V_F − V_measured| until 20 ms after contact, V_F
    /// the speed the measured section force alone gives a rigid body of `body.mass` entering
    /// at the simulated contact speed (m/s). What no 2-D computation of this mass can do
    /// better than, if it reproduces the measured force.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_from_measured_force_max_error_20ms: Option<f64>,
}
