//! The one configuration schema of vinsect: a TOML scenario file with a section per layer.
//!
//! Angles are in degrees at this edge (keys ending in `_deg`) and converted to radians
//! once, when the layers are built ([`crate::build`]). Every other quantity is SI; the
//! unit is in the key name or in the field's doc comment. Every value of docs/model.md §7 is
//! the default. Unknown keys are errors.

use serde::{Deserialize, Serialize};
pub use vinsect_bem::Kernel;

/// Declares a configuration choice: a unit-variant enum read from and written to its
/// kebab-case name, so that an unknown name is a parse error naming the accepted ones.
macro_rules! choice {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $text)] $variant),+
        }

        impl $name {
            /// The name used in configuration files and outputs.
            pub fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $text),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

choice! {
    /// `wing.planform`: how the chord distribution c(r) is given (docs/model.md §3.5).
    PlanformKind {
        /// Elliptic, from `wing.mean_chord_m`.
        Elliptic = "elliptic",
        /// Tabulated, from `wing.planform_table`.
        Table = "table",
    }
}

choice! {
    /// `aero.coefficients`: the force-coefficient fits (docs/model.md §3.2, §9.9).
    CoefficientsKind {
        /// Dickinson, Lehmann and Sane (1999), paper eqs. 15–16.
        Dickinson = "dickinson",
        /// Wang, Birch and Dickinson (2004): C_L = 1.2 sin 2α, C_D = 1.4 − cos 2α.
        Wang2004 = "wang-2004",
        /// C_L and C_D against α from `aero.coefficients_table`.
        Table = "table",
    }
}

choice! {
    /// `wing.kinematics.kind`: the wing-beat waveform (docs/model.md §2, §9.8).
    KinematicsKind {
        /// The paper's sinusoids (eqs. 1, 3).
        Sinusoidal = "sinusoidal",
        /// Fourier series of the stroke and the feathering.
        Fourier = "fourier",
        /// Sinusoidal stroke, feathering flip of adjustable duration and phase.
        RotationTiming = "rotation-timing",
        /// One measured beat, interpolated by a periodic spline.
        Table = "table",
    }
}

choice! {
    /// `aero.rotational`: the rotational term (docs/model.md §3.1, §9.9).
    RotationalKind {
        /// Walker's pitching velocity V_r of the ¾-chord point (eq. 10, the paper).
        Walker = "walker",
        /// Sane and Dickinson's (2002) rotational circulation force, C_rot = π(0.75 − x̂₀).
        SaneDickinson = "sane-dickinson",
        /// No rotational term.
        None = "none",
    }
}

choice! {
    /// `aero.geometry`: how the stroke moves (docs/model.md §12.1, §9.9).
    GeometryKind {
        /// The paper's 2-D stroke translating in the stroke plane.
        Translating = "translating",
        /// The wing revolves about its hinge: in-plane body velocity and chordwise force
        /// projected by cos φ_w.
        Revolving = "revolving",
    }
}

/// `aero.added_mass`: the added-mass force (docs/model.md §3.3, §9.9). Written as `true`
/// (the paper's form) or `false` (none) as before, or by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AddedMassKind {
    /// The paper's eqs. (21)–(24) with their artefact (`"paper"` or `true`).
    Paper,
    /// The time derivative of the entrained fluid's momentum (`"momentum"`).
    Momentum,
    /// No added mass (`"none"` or `false`).
    None,
}

impl AddedMassKind {
    /// The name used in configuration files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Momentum => "momentum",
            Self::None => "none",
        }
    }
}

impl std::fmt::Display for AddedMassKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for AddedMassKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        // The two forms of wave 1 stay booleans, so their resolved files are unchanged.
        match self {
            Self::Paper => s.serialize_bool(true),
            Self::None => s.serialize_bool(false),
            Self::Momentum => s.serialize_str("momentum"),
        }
    }
}

impl<'de> Deserialize<'de> for AddedMassKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = AddedMassKind;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("`paper`, `momentum`, `none`, true or false")
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
                Ok(if v {
                    AddedMassKind::Paper
                } else {
                    AddedMassKind::None
                })
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "paper" => Ok(AddedMassKind::Paper),
                    "momentum" => Ok(AddedMassKind::Momentum),
                    "none" => Ok(AddedMassKind::None),
                    _ => Err(E::unknown_variant(v, &["paper", "momentum", "none"])),
                }
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// `[wing.kinematics]`: the wing-beat waveform (docs/model.md §9.8). Absent: the paper's
/// sinusoids with `wing.feathering_amplitude_deg`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KinematicsConfig {
    /// `"sinusoidal"` (default), `"fourier"`, `"rotation-timing"` or `"table"`.
    pub kind: KinematicsKind,
    /// `fourier`: stroke cosine coefficients [a_1, …] (dimensionless; φ_w = φ·Σ…).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stroke_cos: Vec<f64>,
    /// `fourier`: stroke sine coefficients [b_1, …] (the paper: [1.0]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stroke_sin: Vec<f64>,
    /// `fourier`: mean feathering angle (degrees, default 0).
    pub feathering_mean_deg: f64,
    /// `fourier`: feathering cosine coefficients [c_1, …] (degrees; the paper: [55.0]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub feathering_cos_deg: Vec<f64>,
    /// `fourier`: feathering sine coefficients [d_1, …] (degrees).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub feathering_sin_deg: Vec<f64>,
    /// `rotation-timing`: duration Δτ_r/T of the feathering flip, a fraction of the period
    /// in [0.02, 0.318] (default 0.2; the paper's cosine is 1/π ≈ 0.318).
    pub rotation_duration: f64,
    /// `rotation-timing`: phase of the flip, a fraction of the period in [−0.25, 0.25]
    /// (default 0; positive = advanced, before stroke reversal).
    pub rotation_phase: f64,
    /// `table`: a CSV file `tau_over_period,stroke_deg,feathering_deg` (one header line),
    /// read relative to the scenario file's folder into `table` by
    /// [`crate::input::resolve_files`] (the command-line tool and the Python package, for
    /// a scenario given as a file). A configuration that has `table` already (a run's
    /// `scenario.toml` holds both, the path as read) keeps its rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table_file: Option<String>,
    /// `table`: rows [τ/T, stroke (deg), feathering (deg)], τ/T from 0 to a closing row at 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<[f64; 3]>>,
}

impl Default for KinematicsConfig {
    fn default() -> Self {
        Self {
            kind: KinematicsKind::Sinusoidal,
            stroke_cos: Vec::new(),
            stroke_sin: Vec::new(),
            feathering_mean_deg: 0.0,
            feathering_cos_deg: Vec::new(),
            feathering_sin_deg: Vec::new(),
            rotation_duration: 0.2,
            rotation_phase: 0.0,
            table_file: None,
            table: None,
        }
    }
}

impl KinematicsConfig {
    /// Whether this is the default (then it is not written out, so that the resolved
    /// scenario files of the paper's runs stay as they were).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

choice! {
    /// `sim.integrator`: the time-stepping scheme (docs/model.md §4.3).
    IntegratorKind {
        /// Classical fourth-order Runge–Kutta.
        Rk4 = "rk4",
        /// Semi-implicit (symplectic) Euler.
        SemiImplicitEuler = "semi-implicit-euler",
    }
}

choice! {
    /// `sim.mode`: which wing force the body feels (docs/model.md §4.3, §9.2).
    SimMode {
        /// The force averaged over each wing beat, the paper's model (the default).
        Averaged = "averaged",
        /// The instantaneous force within each beat; the controller acts once per beat.
        Resolved = "resolved",
    }
}

choice! {
    /// `scenario.kind`: what the insect is asked to do (docs/model.md §6).
    ScenarioKind {
        /// Fly to a fixed target (§6.1).
        PointToPoint = "point-to-point",
        /// Follow a reference curve with a look-ahead target (§6.2).
        Tracking = "tracking",
        /// Hover and hold the start position (a fixed target at `scenario.start`), for
        /// disturbance experiments (docs/model.md §9.3).
        Hold = "hold",
    }
}

choice! {
    /// `scenario.curve`: the reference curve of a tracking flight (docs/model.md §6.2).
    CurveKind {
        /// The paper's y = 0.5 cos(2πx − π) + 0.5 on [0, 1] m (eq. 36).
        PaperCosine = "paper-cosine",
        /// Straight segments through `scenario.points`.
        Polyline = "polyline",
    }
}

choice! {
    /// `control.linearization`: how A and B are obtained (docs/model.md §5.2, §9.1).
    LinearizationKind {
        /// Exact derivatives (forward-mode automatic differentiation through the force
        /// kernel); the design then uses the configured `aero.kernel`.
        Exact = "exact",
        /// Central differences with `control.linearization_step` (the paper reproduction of
        /// wave 1); the design uses the scalar kernel.
        Central = "central",
        /// Richardson extrapolation of central differences (steps 1e-5 … 1.25e-6); the design
        /// uses the scalar kernel.
        Richardson = "richardson",
    }
}

choice! {
    /// `control.gain`: which gain and trim the regulator uses (docs/model.md §9.1).
    GainKind {
        /// The paper's: one gain, designed at the hover trim.
        Fixed = "fixed",
        /// Trims and gains interpolated over a precomputed envelope at the current
        /// air-relative velocity.
        Scheduled = "scheduled",
        /// A fresh trim, linearisation and CARE at the current air-relative velocity every
        /// `control.relinearise_every` controller periods.
        Relinearised = "relinearised",
    }
}

/// One axis of a velocity grid: `steps` values from `from` to `to` (m/s), evenly spaced
/// (value i is from + (to − from)·i/(steps − 1)); `steps = 1` needs `from = to`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxis {
    /// First value (m/s).
    pub from: f64,
    /// Last value (m/s).
    pub to: f64,
    /// Number of values (≥ 1).
    pub steps: usize,
}

impl GridAxis {
    /// The values of the axis.
    pub fn values(&self) -> Vec<f64> {
        if self.steps <= 1 {
            return vec![self.from];
        }
        let n = (self.steps - 1) as f64;
        (0..self.steps)
            .map(|i| {
                if i + 1 == self.steps {
                    self.to
                } else {
                    self.from + (self.to - self.from) * (i as f64) / n
                }
            })
            .collect()
    }

    /// Parses the command-line form `FROM:TO:N`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(':').collect();
        let [from, to, steps] = parts[..] else {
            return Err(format!("`{text}` is not FROM:TO:N"));
        };
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("`{s}` in `{text}` is not a number"))
        };
        let steps = steps
            .trim()
            .parse::<usize>()
            .map_err(|_| format!("N = `{steps}` in `{text}` is not a whole number >= 1"))?;
        Ok(Self {
            from: num(from)?,
            to: num(to)?,
            steps,
        })
    }
}

impl std::fmt::Display for GridAxis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.from, self.to, self.steps)
    }
}

/// A complete scenario: physics, controller, simulation and flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// The body.
    pub insect: InsectConfig,
    /// The wing: geometry and kinematics.
    pub wing: WingConfig,
    /// The air.
    pub air: AirConfig,
    /// The blade-element model's resolution and switches.
    pub aero: AeroConfig,
    /// The controller: input limits and LQR weights.
    pub control: ControlConfig,
    /// Time stepping.
    pub sim: SimConfig,
    /// The flight: start, target or reference curve.
    pub scenario: ScenarioConfig,
    /// Guards against typing mistakes that would make a run take hours or fill the disk.
    /// Left out of a resolved `scenario.toml` while they keep their defaults.
    #[serde(skip_serializing_if = "LimitsConfig::is_default")]
    pub limits: LimitsConfig,
    /// The air's motion (docs/model.md §9.3); absent means still air (the paper's). When
    /// given, `trajectory.csv` gains the columns `wind_x_m_s,wind_y_m_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindConfig>,
    /// Impulsive velocity kicks (`[[perturbations]]`), in the order given.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub perturbations: Vec<PerturbationConfig>,
    /// Optional outputs. Left out of a resolved `scenario.toml` while at their defaults.
    #[serde(skip_serializing_if = "OutputConfig::is_default")]
    pub output: OutputConfig,
}

/// `[wind]`: the air's velocity w_air(t), uniform in space (docs/model.md §9.3): the sum of
/// a steady part, discrete 1 − cos gusts and seeded turbulence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct WindConfig {
    /// Steady wind [w_x, w_y] (m/s, default [0, 0]).
    pub steady_m_s: [f64; 2],
    /// Discrete 1 − cos gusts (`[[wind.gusts]]`), added to the steady wind.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gusts: Vec<GustConfig>,
    /// Seeded Dryden-like turbulence (`[wind.turbulence]`), absent means none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turbulence: Option<TurbulenceConfig>,
}

/// `[[wind.gusts]]`: w(t) = (A/2)(1 − cos(2π(t − t₀)/L)) ê for t₀ ≤ t ≤ t₀ + L
/// (docs/model.md §9.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustConfig {
    /// Peak gust speed A (m/s); may be zero or negative (then against `direction`).
    pub amplitude_m_s: f64,
    /// Start t₀ (s).
    pub start_s: f64,
    /// Duration L (s), > 0.
    pub duration_s: f64,
    /// Direction [e_x, e_y]: any non-zero vector, normalised when the wind is built.
    pub direction: [f64; 2],
}

/// `[wind.turbulence]`: each wind component is an independent Gauss–Markov process with
/// the first-order (longitudinal) Dryden spectrum, standard deviation σ = `intensity_m_s`
/// and correlation time T = L / V, L = `length_scale_m`, V = max(|steady wind|, σ)
/// (docs/model.md §9.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceConfig {
    /// Standard deviation σ of each component (m/s).
    pub intensity_m_s: f64,
    /// Length scale L (m).
    pub length_scale_m: f64,
    /// Seed of the random sequence (the same seed, the same wind).
    #[serde(default)]
    pub seed: u64,
}

/// `[[perturbations]]`: an impulsive velocity kick, as in experiments that knock a
/// hovering fly. Applied at the start of the first step at or after `time_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerturbationConfig {
    /// Time of the kick (s).
    pub time_s: f64,
    /// The jump of the velocity [Δẋ, Δẏ] (m/s).
    pub delta_velocity_m_s: [f64; 2],
}

/// `[output]`: optional outputs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Write the aerodynamic power (per step in `trajectory.csv` as `power_w`, and its
    /// means in `summary.json`; default false).
    pub power: bool,
}

impl OutputConfig {
    /// Whether every option has its default.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// `[insect]`: the body (Table 2, paper §2.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InsectConfig {
    /// Body mass m (kg, default 2.0e-6).
    pub mass_kg: f64,
    /// Gravitational acceleration g (m/s², default 9.81).
    pub gravity_m_s2: f64,
    /// Body drag coefficient C_f (default 1.0).
    pub body_drag_coefficient: f64,
    /// Radius of the spherical body for the drag area S = π r² (m); absent means the wing
    /// length, as in the paper §2.3.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_radius_m: Option<f64>,
    /// Flight-muscle mass (kg), for the muscle-mass-specific power; absent means unknown.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub muscle_mass_kg: Option<f64>,
}

impl Default for InsectConfig {
    fn default() -> Self {
        Self {
            mass_kg: 2.0e-6,
            gravity_m_s2: 9.81,
            body_drag_coefficient: 1.0,
            body_radius_m: None,
            muscle_mass_kg: None,
        }
    }
}

/// `[wing]`: geometry and kinematics of one wing (both wings are identical).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WingConfig {
    /// Wing length R (m, default 2.5e-3).
    pub length_m: f64,
    /// Flapping frequency f (Hz, default 202).
    pub frequency_hz: f64,
    /// Feathering amplitude α₀ (degrees, default 55), in (0, 90).
    pub feathering_amplitude_deg: f64,
    /// Planform: `"elliptic"` (from `mean_chord_m`) or `"table"` (from `planform_table`).
    pub planform: PlanformKind,
    /// Mean chord c̄ of the elliptic planform (m, default 0.8e-3).
    pub mean_chord_m: f64,
    /// Tabulated planform: points [r/R, c/R], r/R increasing in [0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planform_table: Option<Vec<[f64; 2]>>,
    /// Feathering axis x_r as a fraction of the chord from the leading edge (default 0.25).
    pub feathering_axis_chord_fraction: f64,
    /// Force action point x_i as a fraction of the chord (default 0.75, Walker's ¾ chord).
    pub action_point_chord_fraction: f64,
    /// Added-mass coefficient β_n (default 1.0).
    pub added_mass_coefficient: f64,
    /// The wing-beat waveform (`[wing.kinematics]`, default the paper's sinusoids).
    #[serde(skip_serializing_if = "KinematicsConfig::is_default")]
    pub kinematics: KinematicsConfig,
}

impl Default for WingConfig {
    fn default() -> Self {
        Self {
            length_m: 2.5e-3,
            frequency_hz: 202.0,
            feathering_amplitude_deg: 55.0,
            planform: PlanformKind::Elliptic,
            mean_chord_m: 0.8e-3,
            planform_table: None,
            feathering_axis_chord_fraction: 0.25,
            action_point_chord_fraction: 0.75,
            added_mass_coefficient: 1.0,
            kinematics: KinematicsConfig::default(),
        }
    }
}

/// `[air]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AirConfig {
    /// Air density ρ (kg/m³, default 1.184).
    pub density_kg_m3: f64,
}

impl Default for AirConfig {
    fn default() -> Self {
        Self {
            density_kg_m3: 1.184,
        }
    }
}

/// `[aero]`: resolution and switches of the blade-element model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AeroConfig {
    /// Spanwise strips N_r (default 20, as in the paper).
    pub n_span: usize,
    /// Samples per wing beat N_τ (default 64; a multiple of 4).
    pub n_tau: usize,
    /// Include the pitching velocity V_r of eq. (10) (default true); `false` is the same
    /// as `rotational = "none"`.
    pub rotational_velocity: bool,
    /// Rotational term: `"walker"` (default, eq. 10), `"sane-dickinson"` or `"none"`
    /// (docs/model.md §9.9). Absent: `"walker"`, or `"none"` with
    /// `rotational_velocity = false`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotational: Option<RotationalKind>,
    /// Added mass: `true` or `"paper"` (default, eqs. 21–24), `"momentum"`, `false` or
    /// `"none"` (docs/model.md §3.3, §9.9).
    pub added_mass: AddedMassKind,
    /// Force coefficients: `"dickinson"` (default, eqs. 15–16), `"wang-2004"` or `"table"`.
    pub coefficients: CoefficientsKind,
    /// `coefficients = "table"`: rows [α (deg), C_L, C_D], α increasing from 0 to 90,
    /// linearly interpolated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coefficients_table: Option<Vec<[f64; 3]>>,
    /// Geometry of the stroke: `"translating"` (default, the paper) or `"revolving"`
    /// (docs/model.md §9.9).
    #[serde(skip_serializing_if = "is_translating")]
    pub geometry: GeometryKind,
    /// Force-evaluation kernel: `"scalar"` (the straightforward loop) or `"fast"`
    /// (vectorised, polynomial transcendentals; agrees with `"scalar"` to better than
    /// 1e-12 relative, see docs/performance.md). The fast kernel covers Dickinson's
    /// coefficients with the translating geometry and Walker's or no rotational term; with
    /// any other variant `"fast"` evaluates by the scalar kernel (docs/model.md §9.9).
    pub kernel: Kernel,
}

fn is_translating(g: &GeometryKind) -> bool {
    *g == GeometryKind::Translating
}

impl AeroConfig {
    /// The rotational term in effect: `rotational` if given, else Walker's, or none with
    /// `rotational_velocity = false`.
    pub fn rotational_kind(&self) -> RotationalKind {
        match (self.rotational, self.rotational_velocity) {
            (Some(r), _) => r,
            (None, true) => RotationalKind::Walker,
            (None, false) => RotationalKind::None,
        }
    }

    /// Whether the fast kernel evaluates this configuration's variants (otherwise
    /// `kernel = "fast"` evaluates by the scalar kernel).
    pub fn fast_kernel_supported(&self) -> bool {
        self.coefficients == CoefficientsKind::Dickinson
            && self.geometry == GeometryKind::Translating
            && self.rotational_kind() != RotationalKind::SaneDickinson
    }
}

impl Default for AeroConfig {
    fn default() -> Self {
        Self {
            n_span: 20,
            n_tau: 64,
            rotational_velocity: true,
            rotational: None,
            added_mass: AddedMassKind::Paper,
            coefficients: CoefficientsKind::Dickinson,
            coefficients_table: None,
            geometry: GeometryKind::Translating,
            kernel: Kernel::Fast,
        }
    }
}

/// `[control]`: input limits (docs/model.md §5.3) and LQR weights (eq. 32).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlConfig {
    /// Lower limit of the stroke angle θ (degrees, default −90).
    pub theta_min_deg: f64,
    /// Upper limit of the stroke angle θ (degrees, default 90).
    pub theta_max_deg: f64,
    /// Lower limit of the stroke amplitude φ (degrees, default 0).
    pub phi_min_deg: f64,
    /// Upper limit of the stroke amplitude φ (degrees, default 180).
    pub phi_max_deg: f64,
    /// Diagonal of Q for X = (y, ẏ, x, ẋ) in m and m/s (default [1, 1, 1, 1]).
    pub q_diag: [f64; 4],
    /// Diagonal of R for U = (θ̃, φ̃) in rad (default [1, 1]).
    pub r_diag: [f64; 2],
    /// Full Q (4×4, row-major); replaces `q_diag` when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<[[f64; 4]; 4]>,
    /// Full R (2×2, row-major); replaces `r_diag` when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r: Option<[[f64; 2]; 2]>,
    /// Central-difference step for the linearisation (rad and m/s, default 1e-6,
    /// accepted 1e-7 to 1e-5, docs/model.md §5.2); used by `linearization = "central"`.
    pub linearization_step: f64,
    /// How A and B are obtained: `"exact"` (default; automatic differentiation),
    /// `"central"` or `"richardson"` (docs/model.md §5.2).
    pub linearization: LinearizationKind,
    /// Which gain the regulator uses: `"fixed"` (default, the paper's hover gain),
    /// `"scheduled"` or `"relinearised"` (docs/model.md §9.1).
    pub gain: GainKind,
    /// `gain = "relinearised"`: controller periods between two re-linearisations
    /// (default 10, at least 1).
    pub relinearise_every: usize,
    /// `gain = "scheduled"`: the forward-velocity axis of the envelope computed when the
    /// simulation is built (m/s, default −1.5 to 1.5 in 13 steps).
    pub schedule_vx: GridAxis,
    /// `gain = "scheduled"`: the vertical-velocity axis (m/s, default −1 to 1.5 in 11 steps).
    pub schedule_vy: GridAxis,
    /// `gain = "scheduled"`: an `envelope.csv` written by `vinsect envelope` to schedule
    /// with instead (its `scenario.toml` beside it must have the same physics and limits);
    /// a relative path is taken from the scenario file's folder (made absolute when the
    /// file is loaded, [`crate::input::resolve_files`]), or from the working folder for a
    /// configuration that is not a file (Python's TOML text or dict).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope_file: Option<String>,
    /// Integral action on the position errors (LQI, docs/model.md §9.4; default false).
    pub integral: bool,
    /// Weights of the integrals ξ = ∫(y − y_r, x − x_r) dt in Q (1/(m² s²), default [1, 1]).
    pub integral_weights: [f64; 2],
    /// Bryson's rule: the largest acceptable deviation of each state and input,
    /// [y (m), ẏ (m/s), x (m), ẋ (m/s), θ (deg), φ (deg)]; Q = diag(1/max²) and
    /// R = diag(1/max²) in SI units, replacing `q_diag`, `r_diag` (absent: the paper's
    /// weights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bryson_max: Option<[f64; 6]>,
    /// Sensing delay d in controller periods (docs/model.md §9.5, default 0): the
    /// controller at step k sees the state of step k − d (the start state before the start).
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub delay_steps: u32,
    /// Standard deviation of the measurement noise added to the sensed state
    /// (x, y, ẋ, ẏ) (m, m/s; default zero: no noise).
    #[serde(skip_serializing_if = "is_zero_4")]
    pub noise_std: [f64; 4],
    /// Seed of the measurement noise.
    #[serde(skip_serializing_if = "is_zero_u64")]
    pub noise_seed: u64,
    /// Largest rate of change of the applied θ (degrees/s); absent means unlimited. The
    /// applied θ moves at most this times the controller period per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_rate_max_deg_s: Option<f64>,
    /// Largest rate of change of the applied φ (degrees/s); absent means unlimited.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_rate_max_deg_s: Option<f64>,
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

fn is_zero_u64(v: &u64) -> bool {
    *v == 0
}

fn is_zero_4(v: &[f64; 4]) -> bool {
    v.iter().all(|x| *x == 0.0)
}

impl Default for ControlConfig {
    fn default() -> Self {
        Self {
            theta_min_deg: -90.0,
            theta_max_deg: 90.0,
            phi_min_deg: 0.0,
            phi_max_deg: 180.0,
            q_diag: [1.0; 4],
            r_diag: [1.0; 2],
            q: None,
            r: None,
            linearization_step: 1e-6,
            linearization: LinearizationKind::Exact,
            gain: GainKind::Fixed,
            relinearise_every: 10,
            schedule_vx: GridAxis {
                from: -1.5,
                to: 1.5,
                steps: 13,
            },
            schedule_vy: GridAxis {
                from: -1.0,
                to: 1.5,
                steps: 11,
            },
            envelope_file: None,
            integral: false,
            integral_weights: [1.0, 1.0],
            bryson_max: None,
            delay_steps: 0,
            noise_std: [0.0; 4],
            noise_seed: 0,
            theta_rate_max_deg_s: None,
            phi_rate_max_deg_s: None,
        }
    }
}

/// `[sim]`: time stepping (docs/model.md §4.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Sampling period Δt (s, default 4.95e-3, Table 1).
    pub dt_s: f64,
    /// Duration D (s); absent means 10 s for point to point and 40 s for tracking.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Integrator: `"rk4"` (default) or `"semi-implicit-euler"`.
    pub integrator: IntegratorKind,
    /// `"averaged"` (default: the cycle-averaged force, one step per Δt) or `"resolved"`
    /// (the instantaneous force, N_τ integrator steps per wing beat and the controller
    /// once per beat, which needs `dt_s` = 1/f within 0.1 %; docs/model.md §9.2).
    pub mode: SimMode,
    /// Resolved mode: also write `trajectory_substeps.csv`, one row per integrator step
    /// (default false).
    pub every_substep: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_s: 4.95e-3,
            duration_s: None,
            integrator: IntegratorKind::Rk4,
            mode: SimMode::Averaged,
            every_substep: false,
        }
    }
}

/// `[scenario]`: the flight (paper §3, docs/model.md §6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// Name of the scenario (used for the default output folder `runs/<name>`).
    pub name: String,
    /// `"point-to-point"` (a fixed target, §6.1) or `"tracking"` (a reference curve, §6.2).
    pub kind: ScenarioKind,
    /// Start position [x, y] (m, default [0, 0]).
    pub start: [f64; 2],
    /// Start velocity [ẋ, ẏ] (m/s, default [0, 0]).
    pub start_velocity: [f64; 2],
    /// Fixed target [x, y] (m, default [1, 1]) for point to point.
    pub target: [f64; 2],
    /// Reference curve for tracking: `"paper-cosine"` (eq. 36) or `"polyline"`.
    pub curve: CurveKind,
    /// Polyline points [[x, y], …] (m) when `curve = "polyline"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 2]>>,
    /// Look-ahead arc length Δs from the closest point to the target (m, default 0.1).
    pub lookahead_m: f64,
    /// Tracking ends when the insect is within this distance of the curve's end
    /// (m, default 0.01).
    pub end_tolerance_m: f64,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            name: "paper-point-to-point".into(),
            kind: ScenarioKind::PointToPoint,
            start: [0.0, 0.0],
            start_velocity: [0.0, 0.0],
            target: [1.0, 1.0],
            curve: CurveKind::PaperCosine,
            points: None,
            lookahead_m: 0.1,
            end_tolerance_m: 0.01,
        }
    }
}

/// `[limits]`: resource guards. A value beyond one of them is far likelier a mistake (a
/// duration in ms, a resolution with an extra digit) than a need; raise the limit in the
/// scenario file when a large run is meant.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsConfig {
    /// Largest number of time steps of a run, D / Δt (default 1,000,000: 83 min of flight
    /// at the paper's Δt, ≈ 180 MB of `trajectory.csv`; accepted up to 1e9).
    pub max_steps: u64,
    /// Largest number of blade-element samples per force evaluation,
    /// `aero.n_span × aero.n_tau` (default 65,536; the paper uses 20 × 64 = 1,280;
    /// accepted up to 2^32).
    pub max_samples: u64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        Self {
            max_steps: 1_000_000,
            max_samples: 65_536,
        }
    }
}

impl LimitsConfig {
    /// Whether every limit has its default (it is then left out of resolved outputs).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

impl Config {
    /// The duration D (s), resolving the kind-dependent default.
    pub fn duration(&self) -> f64 {
        self.sim.duration_s.unwrap_or(match self.scenario.kind {
            ScenarioKind::Tracking => 40.0,
            ScenarioKind::PointToPoint | ScenarioKind::Hold => 10.0,
        })
    }

    /// The body radius for the drag area (m), resolving the default (the wing length).
    pub fn body_radius(&self) -> f64 {
        self.insect.body_radius_m.unwrap_or(self.wing.length_m)
    }

    /// The configuration with every default that depends on other keys written out, so
    /// that writing it and reading it back repeats a run exactly.
    pub fn resolved(&self) -> Self {
        let mut c = self.clone();
        c.insect.body_radius_m = Some(self.body_radius());
        c.sim.duration_s = Some(self.duration());
        c
    }
}

/// The header line of a measured wing beat's CSV (`wing.kinematics.table_file`).
pub const BEAT_CSV_HEADER: &str = "tau_over_period,stroke_deg,feathering_deg";

/// Reads a measured wing beat's CSV text (a header line [`BEAT_CSV_HEADER`], then rows of
/// three numbers) into rows [τ/T, stroke (deg), feathering (deg)]. An error gives the
/// 1-based line and what is wrong; the rows' physical checks come when the kinematics is
/// built (`Tabulated::new`, errors naming row + 2 as the line).
pub fn beat_table_from_csv(text: &str) -> Result<Vec<[f64; 3]>, (usize, String)> {
    let all: Vec<&str> = text.lines().collect();
    let used = all.len() - all.iter().rev().take_while(|l| l.trim().is_empty()).count();
    let mut lines = all[..used].iter().copied().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim().replace(' ', "") == BEAT_CSV_HEADER => {}
        Some((_, h)) => {
            return Err((
                1,
                format!("the header must be `{BEAT_CSV_HEADER}`, got `{h}`"),
            ));
        }
        None => {
            return Err((
                1,
                format!("empty file; expected the header `{BEAT_CSV_HEADER}`"),
            ));
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let [a, b, c] = fields[..] else {
            return Err((
                i + 1,
                format!("expected 3 comma-separated numbers, got `{line}`"),
            ));
        };
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| (i + 1, format!("`{s}` is not a number")))
        };
        rows.push([num(a)?, num(b)?, num(c)?]);
    }
    Ok(rows)
}

/// A complete scenario file with every key, its unit and its default as comments
/// (`vinsect config --defaults`). A test checks it parses to the defaults.
pub const DEFAULTS_TOML: &str = include_str!("defaults.toml");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documented_defaults_are_the_defaults() {
        let parsed: Config = toml::from_str(DEFAULTS_TOML).unwrap();
        let mut expected = Config::default();
        expected.sim.duration_s = Some(10.0);
        assert_eq!(parsed, expected);
    }

    #[test]
    fn grid_axes_have_exact_ends_and_parse() {
        let a = GridAxis::parse("-1:1.5:21").unwrap();
        let v = a.values();
        assert_eq!((v.len(), v[0], v[8], v[20]), (21, -1.0, 0.0, 1.5));
        assert_eq!(GridAxis::parse("0.5:0.5:1").unwrap().values(), vec![0.5]);
        for bad in ["1:2", "a:1:3", "0:1:-2", "0:1:x"] {
            assert!(GridAxis::parse(bad).is_err(), "{bad}");
        }
        // The default schedules have hover (0, 0) as a node.
        let c = ControlConfig::default();
        assert!(c.schedule_vx.values().contains(&0.0) && c.schedule_vy.values().contains(&0.0));
    }

    #[test]
    fn resolved_config_round_trips() {
        for kind in [ScenarioKind::PointToPoint, ScenarioKind::Tracking] {
            let mut c = Config::default();
            c.scenario.kind = kind;
            let text = toml::to_string(&c.resolved()).unwrap();
            let back: Config = toml::from_str(&text).unwrap();
            assert_eq!(back, c.resolved());
            assert_eq!(
                back.duration(),
                if kind == ScenarioKind::Tracking {
                    40.0
                } else {
                    10.0
                }
            );
        }
    }

    #[test]
    fn commented_optional_keys_parse() {
        // The optional keys shown as comments in the defaults file are valid when enabled.
        let text: String = DEFAULTS_TOML
            .lines()
            .map(|l| {
                if l.starts_with("# ") && (l.contains(" = ") || l.starts_with("# [")) {
                    &l[2..]
                } else {
                    l
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let c: Config = toml::from_str(&text).unwrap();
        assert_eq!(c.insect.body_radius_m, Some(2.5e-3));
        assert!(
            c.wing.planform_table.is_some() && c.control.q.is_some() && c.scenario.points.is_some()
        );
        let wind = c.wind.as_ref().expect("the [wind] table");
        assert_eq!(wind.gusts.len(), 1);
        assert!(wind.turbulence.is_some() && c.perturbations.len() == 1);
        assert!(c.control.theta_rate_max_deg_s.is_some() && c.control.phi_rate_max_deg_s.is_some());
        assert!(c.control.bryson_max.is_some() && c.control.envelope_file.is_some());
    }
}
