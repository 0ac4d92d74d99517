//! Reading and validation of a [`Config`]: every invalid value is an error naming its key,
//! the value and what is accepted.
//!
//! One loader, one rule: every configuration, whatever its source (a scenario file, a
//! sweep's `[config]`, `[set]` and `[[param]]` values), is read by [`from_toml`], which
//! refuses an array whose length is not the schema's (toml's text reader would silently
//! drop the extra elements of a fixed-size array) for every array key, present and
//! future. [`Config::validate`] then checks every value against its accepted range: the
//! ranges are wide (many orders of magnitude beyond any insect) but finite, so that a
//! validated configuration never makes the model compute with overflowing or underflowing
//! numbers, and the layers built from it ([`crate::build`]) cannot fail.

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::config::{Config, CurveKind, GridAxis, PlanformKind, ScenarioKind, SimMode};

/// Largest accepted |coordinate| of a start, target or curve point (m).
pub const MAX_DISTANCE_M: f64 = 1e6;
/// Largest accepted number of strips or samples per cycle.
pub const MAX_RESOLUTION: usize = 65_536;
/// Largest accepted |velocity| of a trim or an envelope grid (m/s).
pub const MAX_TRIM_SPEED_M_S: f64 = 100.0;
/// Largest accepted number of values on one axis of a velocity grid.
pub const MAX_GRID_STEPS: usize = 10_001;

/// Largest accepted number of points of a velocity grid, both axes together (an envelope
/// or a schedule trims and linearises at every point): a sweep's limit,
/// [`crate::sweep::MAX_GRID_POINTS`].
pub const MAX_VELOCITY_GRID_POINTS: usize = crate::sweep::MAX_GRID_POINTS;
/// Largest accepted number of worker threads of a sweep or an envelope (`--jobs`, `jobs=`):
/// a point is one thread's work, more threads than cores bring nothing, and a typo must
/// not start thousands of threads.
pub const MAX_JOBS: usize = 256;

/// The accepted ranges of a flight condition given directly (`vinsect forces` and
/// `vinsect wingbeat`, Python's `forces` and `wingbeat`): (name, lowest, highest, unit) of
/// θ (the input limits' range of `control.theta_*_deg`), φ (of `control.phi_*_deg`) and the
/// velocity components (of `scenario.start_velocity`). Beyond them the force overflows.
pub const CONDITION_RANGES: [(&str, f64, f64, &str); 4] = [
    ("theta_deg", -180.0, 180.0, "degrees"),
    ("phi_deg", 0.0, 360.0, "degrees"),
    ("vx", -1e3, 1e3, "m/s"),
    ("vy", -1e3, 1e3, "m/s"),
];

/// Checks a velocity grid: each axis ([`check_grid_axis`]) and the number of points,
/// at most [`MAX_VELOCITY_GRID_POINTS`]; the keys name the two axes.
pub fn check_grid(
    vx_key: &str,
    vx: &GridAxis,
    vy_key: &str,
    vy: &GridAxis,
) -> Result<(), ConfigError> {
    check_grid_axis(vx_key, vx)?;
    check_grid_axis(vy_key, vy)?;
    // Each axis has at most MAX_GRID_STEPS values: the product does not overflow.
    let points = vx.steps * vy.steps;
    if points > MAX_VELOCITY_GRID_POINTS {
        return Err(ConfigError::invalid(
            &format!("{vx_key} and {vy_key}"),
            format_args!(
                "{vx} and {vy}, {} × {} = {points} points",
                vx.steps, vy.steps
            ),
            format!(
                "at most {MAX_VELOCITY_GRID_POINTS} points together: a coarser grid, or several"
            ),
        ));
    }
    Ok(())
}

/// Checks a number of worker threads given as `key`: 1 to [`MAX_JOBS`].
pub fn check_jobs(key: &str, jobs: usize) -> Result<usize, ConfigError> {
    if (1..=MAX_JOBS).contains(&jobs) {
        Ok(jobs)
    } else {
        Err(ConfigError::invalid(key, jobs, jobs_accepted()))
    }
}

/// What a number of worker threads may be, for messages: 1 to [`MAX_JOBS`], with this
/// machine's cores.
pub fn jobs_accepted() -> String {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    format!("1 to {MAX_JOBS}; this machine has {cores} cores")
}

/// Checks one axis of a velocity grid (an envelope or a schedule): `steps` ≥ 1, `from` ≤
/// `to`, both finite within ±[`MAX_TRIM_SPEED_M_S`], and `from = to` when `steps` = 1.
pub fn check_grid_axis(key: &str, axis: &GridAxis) -> Result<(), ConfigError> {
    let finite = |v: f64| v.is_finite() && v.abs() <= MAX_TRIM_SPEED_M_S;
    let what = if !(1..=MAX_GRID_STEPS).contains(&axis.steps) {
        format!("N (steps) in 1..={MAX_GRID_STEPS}")
    } else if !(finite(axis.from) && finite(axis.to)) {
        format!("FROM and TO finite within ±{MAX_TRIM_SPEED_M_S} m/s")
    } else if axis.from > axis.to {
        "FROM <= TO".into()
    } else if axis.steps == 1 && axis.from != axis.to {
        "FROM = TO when N = 1".into()
    } else {
        return Ok(());
    };
    Err(ConfigError::invalid(key, axis.to_string(), what))
}
/// Largest accepted `limits.max_steps`.
pub const MAX_STEPS_CEILING: u64 = 1_000_000_000;
/// Largest accepted `limits.max_samples` (`MAX_RESOLUTION` squared).
pub const MAX_SAMPLES_CEILING: u64 = 1 << 32;
/// Shortest accepted segment of a polyline (m).
pub const MIN_SEGMENT_M: f64 = 1e-6;
/// Smallest accepted width of an input-limit interval (degrees).
pub const MIN_LIMIT_SPAN_DEG: f64 = 1e-6;
/// Largest accepted sensing delay (controller periods).
pub const MAX_DELAY_STEPS: u32 = 100_000;
/// Largest accepted magnitude of a wind, gust, kick or noise component (m/s, or m).
pub const MAX_SPEED_M_S: f64 = 1e3;
/// Largest accepted magnitude of an LQR weight entry.
pub const MAX_WEIGHT: f64 = 1e12;
/// Longest value or message (in characters) quoted whole in an error; longer ones are cut
/// in the middle.
pub const MAX_QUOTED_CHARS: usize = 240;

/// A configuration error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The TOML could not be read into the schema (syntax, unknown key, unknown name of a
    /// choice, wrong type, wrong array length).
    #[error("{}{message}", location(key, position))]
    Parse {
        /// Dotted key of the offending value or table, when known.
        key: Option<String>,
        /// Line and column (1-based) in the TOML text, when known.
        position: Option<(usize, usize)>,
        /// What is wrong, and what is accepted.
        message: String,
    },
    /// A value is outside its accepted range.
    #[error("invalid value for `{key}`: {value} (accepted: {accepted})")]
    Invalid {
        /// Dotted key, e.g. `insect.mass_kg`.
        key: String,
        /// The rejected value as written.
        value: String,
        /// What is accepted.
        accepted: String,
    },
}

impl ConfigError {
    /// An out-of-range value (its `Debug` form, cut if long).
    pub fn invalid(key: &str, value: impl std::fmt::Debug, accepted: impl Into<String>) -> Self {
        Self::Invalid {
            key: key.into(),
            value: shorten(&format!("{value:?}")),
            accepted: shorten(&accepted.into()),
        }
    }

    /// The dotted key the error is about, when known.
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Parse { key, .. } => key.as_deref(),
            Self::Invalid { key, .. } => Some(key),
        }
    }
}

/// `text` whole if it has at most [`MAX_QUOTED_CHARS`] characters, else its start and end
/// around a note of how much was cut (so that a 50 MB value is not echoed to a terminal).
pub fn shorten(text: &str) -> String {
    let n = text.chars().count();
    if n <= MAX_QUOTED_CHARS {
        return text.to_string();
    }
    let (head, tail) = (MAX_QUOTED_CHARS * 2 / 3, MAX_QUOTED_CHARS / 3);
    let start: String = text.chars().take(head).collect();
    let end: String = text.chars().skip(n - tail).collect();
    format!("{start}[... {} characters cut ...]{end}", n - head - tail)
}

/// A number as messages show it: the shortest form that reads back to it (`1e-300`, not
/// 300 digits).
fn num(x: f64) -> String {
    format!("{x:?}")
}

struct Checker {
    first: Option<ConfigError>,
}

impl Checker {
    fn check(&mut self, ok: bool, key: &str, value: impl std::fmt::Debug, accepted: &str) {
        if !ok && self.first.is_none() {
            self.first = Some(ConfigError::invalid(key, value, accepted));
        }
    }

    /// `v` in [lo, hi] (finite).
    fn within(&mut self, key: &str, v: f64, lo: f64, hi: f64, unit: &str) {
        self.check(
            v.is_finite() && v >= lo && v <= hi,
            key,
            v,
            &format!("a number in [{}, {}]{unit}", num(lo), num(hi)),
        );
    }

    fn point(&mut self, key: &str, p: [f64; 2]) {
        let ok = p.iter().all(|c| c.is_finite() && c.abs() <= MAX_DISTANCE_M);
        self.check(
            ok,
            key,
            p,
            &format!("two finite coordinates within ±{MAX_DISTANCE_M:e} m"),
        );
    }

    /// Input limits `key_min` < `key_max`, both in [lo, hi] degrees, at least
    /// [`MIN_LIMIT_SPAN_DEG`] apart.
    fn limits(&mut self, key_min: &str, min: f64, max: f64, lo: f64, hi: f64) {
        self.within(key_min, min, lo, hi, " degrees");
        let key_max = key_min.replace("_min_", "_max_");
        self.within(&key_max, max, lo, hi, " degrees");
        self.check(
            max - min >= MIN_LIMIT_SPAN_DEG,
            key_min,
            min,
            &format!(
                "at least {MIN_LIMIT_SPAN_DEG:e} degrees less than `{key_max}` = {}",
                num(max)
            ),
        );
    }

    /// A full weight matrix: finite entries within ±[`MAX_WEIGHT`], symmetric.
    fn weight_matrix<const N: usize>(&mut self, key: &str, m: &[[f64; N]; N]) {
        let ok = m
            .iter()
            .flatten()
            .all(|x| x.is_finite() && x.abs() <= MAX_WEIGHT);
        self.check(
            ok,
            key,
            m,
            &format!("a {N}x{N} matrix of finite entries within ±{MAX_WEIGHT:e}"),
        );
        if !ok {
            return;
        }
        let scale = m.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..N {
            for j in i + 1..N {
                let (a, b) = (m[i][j], m[j][i]);
                self.check(
                    (a - b).abs() <= 1e-10 * scale,
                    key,
                    m,
                    &format!(
                        "a symmetric matrix (row {i}, column {j} is {}, row {j}, column {i} is {})",
                        num(a),
                        num(b)
                    ),
                );
            }
        }
    }
}

impl Config {
    /// Checks every value; the first invalid one is reported.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let mut c = Checker { first: None };
        let i = &self.insect;
        c.within("insect.mass_kg", i.mass_kg, 1e-12, 1e6, " kg");
        c.within("insect.gravity_m_s2", i.gravity_m_s2, 0.0, 1e3, " m/s^2");
        c.within(
            "insect.body_drag_coefficient",
            i.body_drag_coefficient,
            0.0,
            1e3,
            "",
        );
        if let Some(r) = i.body_radius_m {
            c.within("insect.body_radius_m", r, 1e-9, 1e3, " m");
        }
        if let Some(m) = i.muscle_mass_kg {
            c.within("insect.muscle_mass_kg", m, 1e-12, 1e6, " kg");
        }

        let w = &self.wing;
        c.within("wing.length_m", w.length_m, 1e-9, 1e3, " m");
        c.within("wing.frequency_hz", w.frequency_hz, 1e-6, 1e6, " Hz");
        let a0 = w.feathering_amplitude_deg;
        c.check(
            a0.is_finite() && (1e-6..90.0).contains(&a0),
            "wing.feathering_amplitude_deg",
            a0,
            "a number in [1e-6, 90) degrees",
        );
        c.within("wing.mean_chord_m", w.mean_chord_m, 1e-9, 1e3, " m");
        if w.planform == PlanformKind::Table {
            match &w.planform_table {
                None => c.check(
                    false,
                    "wing.planform_table",
                    "missing",
                    "a list of [r/R, c/R] when planform = \"table\"",
                ),
                Some(t) => {
                    c.check(
                        !t.is_empty(),
                        "wing.planform_table",
                        t,
                        "at least one point [r/R, c/R]",
                    );
                    for (k, p) in t.iter().enumerate() {
                        let key = format!("wing.planform_table[{k}]");
                        c.check(
                            p[0].is_finite() && (0.0..=1.0).contains(&p[0]),
                            &key,
                            p,
                            "r/R in [0, 1]",
                        );
                        c.check(
                            p[1].is_finite() && (0.0..=100.0).contains(&p[1]),
                            &key,
                            p,
                            "c/R in [0, 100]",
                        );
                        if k > 0 {
                            c.check(p[0] > t[k - 1][0], &key, p, "r/R strictly increasing");
                        }
                    }
                }
            }
        }
        c.within(
            "wing.feathering_axis_chord_fraction",
            w.feathering_axis_chord_fraction,
            0.0,
            1.0,
            " (a fraction of the chord)",
        );
        c.within(
            "wing.action_point_chord_fraction",
            w.action_point_chord_fraction,
            0.0,
            1.0,
            " (a fraction of the chord)",
        );
        c.within(
            "wing.added_mass_coefficient",
            w.added_mass_coefficient,
            0.0,
            1e3,
            "",
        );

        c.within(
            "air.density_kg_m3",
            self.air.density_kg_m3,
            1e-9,
            1e4,
            " kg/m^3",
        );

        let l = &self.limits;
        c.check(
            (1..=MAX_STEPS_CEILING).contains(&l.max_steps),
            "limits.max_steps",
            l.max_steps,
            &format!("an integer in 1..={MAX_STEPS_CEILING}"),
        );
        c.check(
            (1..=MAX_SAMPLES_CEILING).contains(&l.max_samples),
            "limits.max_samples",
            l.max_samples,
            &format!("an integer in 1..={MAX_SAMPLES_CEILING}"),
        );

        let a = &self.aero;
        c.check(
            (1..=MAX_RESOLUTION).contains(&a.n_span),
            "aero.n_span",
            a.n_span,
            &format!("an integer in 1..={MAX_RESOLUTION}"),
        );
        c.check(
            (4..=MAX_RESOLUTION).contains(&a.n_tau) && a.n_tau.is_multiple_of(4),
            "aero.n_tau",
            a.n_tau,
            &format!("a multiple of 4 in 4..={MAX_RESOLUTION}"),
        );
        let samples = a.n_span as u64 * a.n_tau as u64;
        c.check(
            samples <= l.max_samples,
            "aero.n_tau",
            a.n_tau,
            &format!(
                "aero.n_span * aero.n_tau = {} * {} = {samples} samples per force evaluation \
                 is more than limits.max_samples = {} (raise `limits.max_samples` if this is meant)",
                a.n_span, a.n_tau, l.max_samples
            ),
        );

        if let Some(r) = a.rotational
            && !a.rotational_velocity
            && r != crate::config::RotationalKind::None
        {
            c.check(
                false,
                "aero.rotational",
                r.name(),
                "\"none\" or no `aero.rotational` with `aero.rotational_velocity = false` (they contradict)",
            );
        }
        // Every number of `[wing.kinematics]` finite whatever the kind, so that a value the
        // chosen kind does not read is not a NaN waiting for another kind.
        let kin = &self.wing.kinematics;
        for (key, v) in [
            ("wing.kinematics.stroke_cos", &kin.stroke_cos),
            ("wing.kinematics.stroke_sin", &kin.stroke_sin),
            (
                "wing.kinematics.feathering_cos_deg",
                &kin.feathering_cos_deg,
            ),
            (
                "wing.kinematics.feathering_sin_deg",
                &kin.feathering_sin_deg,
            ),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                c.check(false, &format!("{key}[{i}]"), v[i], "a finite number");
            }
        }
        c.within(
            "wing.kinematics.feathering_mean_deg",
            kin.feathering_mean_deg,
            -90.0,
            90.0,
            " degrees",
        );
        c.within(
            "wing.kinematics.rotation_duration",
            kin.rotation_duration,
            vinsect_kinematics::RotationTiming::MIN_DURATION,
            vinsect_kinematics::RotationTiming::MAX_DURATION,
            " (a fraction of the period)",
        );
        c.within(
            "wing.kinematics.rotation_phase",
            kin.rotation_phase,
            -0.25,
            0.25,
            " (a fraction of the period)",
        );
        if c.first.is_none()
            && let Err(e) = crate::build::checked_kinematics(self)
        {
            c.first = Some(e);
        }
        if c.first.is_none()
            && let Err(e) = crate::build::coefficients(self)
        {
            c.first = Some(e);
        }

        let k = &self.control;
        c.limits(
            "control.theta_min_deg",
            k.theta_min_deg,
            k.theta_max_deg,
            -180.0,
            180.0,
        );
        // The wings are mirror-symmetric: the hover trim has theta_bar = 0 (docs/model.md
        // §5.1), which the limits must contain.
        c.check(
            k.theta_min_deg <= 0.0,
            "control.theta_min_deg",
            k.theta_min_deg,
            "at most 0 degrees: the hover trim has theta_bar = 0",
        );
        c.check(
            k.theta_max_deg >= 0.0,
            "control.theta_max_deg",
            k.theta_max_deg,
            "at least 0 degrees: the hover trim has theta_bar = 0",
        );
        c.limits(
            "control.phi_min_deg",
            k.phi_min_deg,
            k.phi_max_deg,
            0.0,
            360.0,
        );
        for (n, q) in k.q_diag.iter().enumerate() {
            c.within(&format!("control.q_diag[{n}]"), *q, 0.0, MAX_WEIGHT, "");
        }
        for (n, r) in k.r_diag.iter().enumerate() {
            c.within(
                &format!("control.r_diag[{n}]"),
                *r,
                1.0 / MAX_WEIGHT,
                MAX_WEIGHT,
                "",
            );
        }
        if let Some(q) = &k.q {
            c.weight_matrix("control.q", q);
        }
        if let Some(r) = &k.r {
            c.weight_matrix("control.r", r);
        }
        if (k.q.is_some() || k.r.is_some())
            && c.first.is_none()
            && let Err(e) = crate::hover::check_weights(self)
        {
            c.first = Some(e);
        }
        c.within(
            "control.linearization_step",
            k.linearization_step,
            1e-7,
            1e-5,
            " (rad and m/s)",
        );
        c.check(
            (1..=1_000_000).contains(&k.relinearise_every),
            "control.relinearise_every",
            k.relinearise_every,
            "a whole number of controller periods in 1..=1000000",
        );
        if let Err(e) = check_grid(
            "control.schedule_vx",
            &k.schedule_vx,
            "control.schedule_vy",
            &k.schedule_vy,
        ) && c.first.is_none()
        {
            c.first = Some(e);
        }
        if let Some(f) = &k.envelope_file {
            c.check(!f.is_empty(), "control.envelope_file", f, "a file path");
        }
        for (n, w) in k.integral_weights.iter().enumerate() {
            c.within(
                &format!("control.integral_weights[{n}]"),
                *w,
                0.0,
                MAX_WEIGHT,
                " (1/(m^2 s^2))",
            );
        }
        if let Some(b) = &k.bryson_max {
            let units = ["m", "m/s", "m", "m/s", "deg", "deg"];
            for (n, (v, unit)) in b.iter().zip(units).enumerate() {
                // Q = 1/max² and R = 1/max² stay within the weights' range.
                c.within(
                    &format!("control.bryson_max[{n}]"),
                    *v,
                    if unit == "deg" { 1e-4 } else { 1e-6 },
                    1e6,
                    &format!(" {unit}"),
                );
            }
            c.check(
                k.q.is_none() && k.r.is_none(),
                "control.bryson_max",
                b,
                "no full `control.q` or `control.r` with it (Bryson's rule makes Q and R)",
            );
        }

        let s = &self.sim;
        c.within("sim.dt_s", s.dt_s, 1e-6, 1.0, " s");
        let d = self.duration();
        c.within("sim.duration_s", d, 1e-6, 1e9, " s");
        if c.first.is_none() {
            let steps = vinsect_dynamics::step_count(d, s.dt_s);
            c.check(
                steps >= 1,
                "sim.duration_s",
                d,
                &format!(
                    "at least one step: a duration >= sim.dt_s = {} s",
                    num(s.dt_s)
                ),
            );
            c.check(
                steps <= l.max_steps,
                "sim.duration_s",
                d,
                &format!(
                    "at most limits.max_steps = {} steps of sim.dt_s = {} s, i.e. at most {} s \
                     (raise `limits.max_steps` if this is meant)",
                    l.max_steps,
                    num(s.dt_s),
                    num(l.max_steps as f64 * s.dt_s)
                ),
            );
        }

        // The within-stroke mode (docs/model.md §9.2): the controller acts once per beat.
        c.check(
            !(s.every_substep && s.mode == SimMode::Averaged),
            "sim.every_substep",
            true,
            "false when sim.mode = \"averaged\" (substeps exist only within resolved beats)",
        );
        if s.mode == SimMode::Resolved && c.first.is_none() {
            let period = 1.0 / self.wing.frequency_hz;
            c.check(
                (s.dt_s - period).abs() <= 1e-3 * period,
                "sim.dt_s",
                s.dt_s,
                &format!(
                    "the wing-beat period 1/f = {} s within 0.1 % when sim.mode = \"resolved\" \
                     (the controller acts once per beat; set sim.dt_s = {})",
                    num(period),
                    num(period)
                ),
            );
            // With sim.every_substep, a row of trajectory_substeps.csv (≈ 180 bytes) per
            // integrator step, N_τ per beat: those rows are bounded as the steps are.
            let n_tau = self.aero.n_tau as u64;
            let beats = vinsect_dynamics::step_count(d, s.dt_s);
            c.check(
                !s.every_substep || beats.saturating_mul(n_tau) <= l.max_steps,
                "sim.duration_s",
                d,
                &format!(
                    "at most limits.max_steps = {} integrator steps with sim.every_substep (one row \
                     each), aero.n_tau = {} per beat of {} s, i.e. at most {} s (raise \
                     `limits.max_steps` if this is meant)",
                    l.max_steps,
                    n_tau,
                    num(s.dt_s),
                    num((l.max_steps / n_tau.max(1)) as f64 * s.dt_s)
                ),
            );
        }

        let sc = &self.scenario;
        let name_ok = !sc.name.is_empty()
            && sc.name.len() <= 100
            && sc
                .name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch))
            && !sc.name.starts_with('.');
        c.check(
            name_ok,
            "scenario.name",
            &sc.name,
            "1-100 characters from A-Z a-z 0-9 - _ . (a folder name)",
        );
        c.point("scenario.start", sc.start);
        let v_ok = sc
            .start_velocity
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1e3);
        c.check(
            v_ok,
            "scenario.start_velocity",
            sc.start_velocity,
            "two finite components within ±1000 m/s",
        );
        c.point("scenario.target", sc.target);
        if sc.kind == ScenarioKind::Tracking && sc.curve == CurveKind::Polyline {
            match &sc.points {
                None => c.check(
                    false,
                    "scenario.points",
                    "missing",
                    "a list of at least two [x, y] points when curve = \"polyline\"",
                ),
                Some(pts) => {
                    c.check(
                        pts.len() >= 2,
                        "scenario.points",
                        pts,
                        "at least two [x, y] points",
                    );
                    for (k, p) in pts.iter().enumerate() {
                        c.point(&format!("scenario.points[{k}]"), *p);
                        if k > 0 && c.first.is_none() {
                            let q = pts[k - 1];
                            let step = (p[0] - q[0]).hypot(p[1] - q[1]);
                            c.check(
                                step >= MIN_SEGMENT_M,
                                &format!("scenario.points[{k}]"),
                                p,
                                &format!(
                                    "a point at least {MIN_SEGMENT_M:e} m from the previous one {q:?}"
                                ),
                            );
                        }
                    }
                }
            }
        }
        c.within("scenario.lookahead_m", sc.lookahead_m, 1e-9, 1e6, " m");
        c.within(
            "scenario.end_tolerance_m",
            sc.end_tolerance_m,
            1e-9,
            1e6,
            " m",
        );
        self.validate_disturbances(&mut c);
        c.first.map_or(Ok(()), Err)
    }

    /// `[wind]`, `[[perturbations]]` and the fly's limits in `[control]` (docs/model.md
    /// §9.3, §9.5).
    fn validate_disturbances(&self, c: &mut Checker) {
        let k = &self.control;
        c.check(
            k.delay_steps <= MAX_DELAY_STEPS,
            "control.delay_steps",
            k.delay_steps,
            &format!("an integer in 0..={MAX_DELAY_STEPS} (controller periods)"),
        );
        for (n, s) in k.noise_std.iter().enumerate() {
            c.within(
                &format!("control.noise_std[{n}]"),
                *s,
                0.0,
                MAX_SPEED_M_S,
                " (m or m/s)",
            );
        }
        for (key, rate) in [
            ("control.theta_rate_max_deg_s", k.theta_rate_max_deg_s),
            ("control.phi_rate_max_deg_s", k.phi_rate_max_deg_s),
        ] {
            if let Some(r) = rate {
                c.check(
                    r.is_finite() && r > 0.0 && r <= 1e9,
                    key,
                    r,
                    "a number in (0, 1e9] degrees/s",
                );
            }
        }
        let vector = |c: &mut Checker, key: &str, v: [f64; 2]| {
            c.check(
                v.iter().all(|x| x.is_finite() && x.abs() <= MAX_SPEED_M_S),
                key,
                v,
                &format!("two finite components within ±{MAX_SPEED_M_S} m/s"),
            );
        };
        if let Some(w) = &self.wind {
            vector(c, "wind.steady_m_s", w.steady_m_s);
            for (n, g) in w.gusts.iter().enumerate() {
                let key = |name: &str| format!("wind.gusts[{n}].{name}");
                c.within(
                    &key("amplitude_m_s"),
                    g.amplitude_m_s,
                    -MAX_SPEED_M_S,
                    MAX_SPEED_M_S,
                    " m/s",
                );
                c.within(&key("start_s"), g.start_s, 0.0, 1e9, " s");
                c.check(
                    g.duration_s.is_finite() && g.duration_s > 0.0 && g.duration_s <= 1e9,
                    &key("duration_s"),
                    g.duration_s,
                    "a number in (0, 1e9] s",
                );
                let norm = g.direction[0].hypot(g.direction[1]);
                c.check(
                    g.direction.iter().all(|x| x.is_finite()) && norm > 1e-12 && norm <= 1e12,
                    &key("direction"),
                    g.direction,
                    "a finite non-zero vector [ex, ey] (it is normalised)",
                );
            }
            if let Some(t) = &w.turbulence {
                c.within(
                    "wind.turbulence.intensity_m_s",
                    t.intensity_m_s,
                    0.0,
                    MAX_SPEED_M_S,
                    " m/s",
                );
                c.within(
                    "wind.turbulence.length_scale_m",
                    t.length_scale_m,
                    1e-9,
                    1e9,
                    " m",
                );
            }
        }
        for (n, p) in self.perturbations.iter().enumerate() {
            c.within(
                &format!("perturbations[{n}].time_s"),
                p.time_s,
                0.0,
                1e9,
                " s",
            );
            vector(
                c,
                &format!("perturbations[{n}].delta_velocity_m_s"),
                p.delta_velocity_m_s,
            );
        }
    }

    /// Warnings about a valid configuration that is likely not what was meant: a gust or
    /// a perturbation outside the flight's duration (it then has no effect).
    pub fn warnings(&self) -> Vec<String> {
        let d = self.duration();
        let mut out = Vec::new();
        if let Some(w) = &self.wind {
            for (n, g) in w.gusts.iter().enumerate() {
                if g.start_s >= d {
                    out.push(format!(
                        "`wind.gusts[{n}].start_s` = {} s is not within the flight's duration {} s: the gust has no effect",
                        num(g.start_s),
                        num(d)
                    ));
                } else if g.start_s + g.duration_s > d {
                    out.push(format!(
                        "`wind.gusts[{n}]` ends at {} s, after the flight's duration {} s: only its start is flown",
                        num(g.start_s + g.duration_s),
                        num(d)
                    ));
                }
            }
        }
        for (n, p) in self.perturbations.iter().enumerate() {
            if p.time_s >= d {
                out.push(format!(
                    "`perturbations[{n}].time_s` = {} s is not within the flight's duration {} s: the kick has no effect",
                    num(p.time_s),
                    num(d)
                ));
            }
        }
        out
    }
}

/// Reads a scenario from TOML text: the schema with defaults, then [`Config::validate`].
pub fn parse(text: &str) -> Result<Config, ConfigError> {
    let config: Config = from_toml(text)?;
    config.validate()?;
    Ok(config)
}

/// Reads a scenario from a TOML table (a sweep's inline `[config]` or a grid point), by
/// the same rules as [`parse`].
pub fn from_table(table: toml::Table) -> Result<Config, ConfigError> {
    let config: Config = schema_from_table(table)?;
    config.validate()?;
    Ok(config)
}

/// Reads TOML text into `T` (the schema only, no range checks): errors name the dotted
/// key, the line and the column. Every array of the text must have the length of the
/// schema's array at its place (a fixed-size array with extra elements is an error, not
/// silently shortened).
pub fn from_toml<T: DeserializeOwned + Serialize>(text: &str) -> Result<T, ConfigError> {
    from_toml_at(text, true)
}

fn from_toml_at<T: DeserializeOwned + Serialize>(
    text: &str,
    positions: bool,
) -> Result<T, ConfigError> {
    let position = |span: Option<std::ops::Range<usize>>| {
        span.filter(|_| positions)
            .map(|span| line_column(text, span.start))
    };
    let at = |key: Option<String>, e: toml::de::Error| ConfigError::Parse {
        key,
        position: position(e.span()),
        message: shorten(e.message()),
    };
    let de = toml::Deserializer::parse(text).map_err(|e| at(None, e))?;
    let value: T = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = dotted(e.path());
        at(key, e.into_inner())
    })?;
    // The schema's arrays, as the value serialises, against the text's arrays.
    let written = toml::de::DeTable::parse(text).map_err(|e| at(None, e))?;
    let read = toml::Value::try_from(&value).map_err(|e| {
        // An integer the reader took (an unsigned key, up to 2⁶⁴ − 1) that TOML cannot
        // write back (its integers are signed 64-bit): named by key and line.
        let mut path = String::new();
        match integer_beyond_i64(written.get_ref(), &mut path) {
            Some((span, digits)) => ConfigError::Parse {
                key: Some(path),
                position: position(Some(span)),
                message: format!(
                    "the integer {} is beyond TOML's integers (at most {})",
                    shorten(&digits),
                    i64::MAX
                ),
            },
            None => ConfigError::Parse {
                key: None,
                position: None,
                message: shorten(&e.to_string()),
            },
        }
    })?;
    let mut path = String::new();
    if let Some((span, message)) = length_mismatch_in_table(written.get_ref(), &read, &mut path) {
        return Err(ConfigError::Parse {
            key: Some(path),
            position: position(Some(span)),
            message,
        });
    }
    Ok(value)
}

/// The first integer of `written` (a parsed TOML table) outside i64: its span and digits;
/// `path` is left at its dotted key.
fn integer_beyond_i64(
    written: &toml::de::DeTable<'_>,
    path: &mut String,
) -> Option<(std::ops::Range<usize>, String)> {
    fn value(
        v: &toml::Spanned<toml::de::DeValue<'_>>,
        path: &mut String,
    ) -> Option<(std::ops::Range<usize>, String)> {
        match v.get_ref() {
            toml::de::DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .is_err()
                .then(|| (v.span(), i.as_str().to_string())),
            toml::de::DeValue::Table(t) => integer_beyond_i64(t, path),
            toml::de::DeValue::Array(a) => a.iter().enumerate().find_map(|(k, x)| {
                let len = path.len();
                path.push_str(&format!("[{k}]"));
                let found = value(x, path);
                if found.is_none() {
                    path.truncate(len);
                }
                found
            }),
            _ => None,
        }
    }
    for (key, v) in written.iter() {
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(key.get_ref());
        if let Some(found) = value(v, path) {
            return Some(found);
        }
        path.truncate(len);
    }
    None
}

/// The first array of `written` (a parsed TOML table) whose length differs from the array
/// at the same place in `read` (the value it was read into, serialised), or that stands
/// where `read` has a table (serde reads a struct from a sequence by position, so
/// `insect = [1, 2]` would set the first two fields): its span and the message; `path` is
/// left at its dotted key.
fn length_mismatch_in_table(
    written: &toml::de::DeTable<'_>,
    read: &toml::Value,
    path: &mut String,
) -> Option<(std::ops::Range<usize>, String)> {
    let toml::Value::Table(read) = read else {
        return None;
    };
    for (key, value) in written.iter() {
        let Some(inner) = read.get(key.get_ref().as_ref()) else {
            continue;
        };
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(key.get_ref());
        if let Some(found) = length_mismatch(value, inner, path) {
            return Some(found);
        }
        path.truncate(len);
    }
    None
}

fn length_mismatch(
    written: &toml::Spanned<toml::de::DeValue<'_>>,
    read: &toml::Value,
    path: &mut String,
) -> Option<(std::ops::Range<usize>, String)> {
    match (written.get_ref(), read) {
        (toml::de::DeValue::Table(t), toml::Value::Table(_)) => {
            length_mismatch_in_table(t, read, path)
        }
        (toml::de::DeValue::Array(_), toml::Value::Table(_)) => Some((
            written.span(),
            "invalid type: an array, expected a table (a section or `{ key = value, ... }`)"
                .to_string(),
        )),
        (toml::de::DeValue::Array(a), toml::Value::Array(r)) => {
            if a.len() != r.len() {
                return Some((
                    written.span(),
                    format!(
                        "invalid length {}, expected an array of length {}",
                        a.len(),
                        r.len()
                    ),
                ));
            }
            for (k, (w, r)) in a.iter().zip(r).enumerate() {
                let len = path.len();
                path.push_str(&format!("[{k}]"));
                if let Some(found) = length_mismatch(w, r, path) {
                    return Some(found);
                }
                path.truncate(len);
            }
            None
        }
        _ => None,
    }
}

/// Reads a TOML table into `T` (the schema only), by the rules of [`from_toml`]: errors
/// name the dotted key (no line: the table has no text).
pub fn schema_from_table<T: DeserializeOwned + Serialize>(
    table: toml::Table,
) -> Result<T, ConfigError> {
    let text = toml::to_string(&table).map_err(|e| ConfigError::Parse {
        key: None,
        position: None,
        message: shorten(&e.to_string()),
    })?;
    from_toml_at(&text, false)
}

/// The dotted form of a deserialisation path (`aero.kernel`, `control.q[4]`); `None` at
/// the top level.
fn dotted(path: &serde_path_to_error::Path) -> Option<String> {
    let text = path.to_string();
    (text != ".").then_some(text)
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// "invalid TOML at `key` (line L, column C): " with the parts of it that are known.
fn location(key: &Option<String>, position: &Option<(usize, usize)>) -> String {
    let key = key.as_deref().map(shorten);
    match (key, position) {
        (Some(k), Some((l, c))) => format!("invalid TOML at `{k}` (line {l}, column {c}): "),
        (Some(k), None) => format!("invalid value at `{k}`: "),
        (None, Some((l, c))) => format!("invalid TOML at line {l}, column {c}: "),
        (None, None) => "invalid TOML: ".into(),
    }
}

#[cfg(test)]
mod tests;
