//! From a validated [`Config`] to the physics layers, in SI units (degrees are converted
//! here, once).

use std::f64::consts::PI;

use vinsect_bem::{
    AddedMassForm, AeroModel, AeroParams, BladeElement, Coefficients, Dickinson, Elliptic,
    Geometry, Planform, Tabulated, TabulatedCoefficients, Wang2004,
};
use vinsect_dynamics::{BodyParams, Insect, Integrator, Rk4, SemiImplicitEuler};
use vinsect_kinematics::{
    BeatRow, Fourier, KinematicsError, RotationTiming, Sinusoidal, Tabulated as TabulatedBeat,
    WingKinematics,
};

use crate::ScenarioError;
use crate::config::{
    AddedMassKind, CoefficientsKind, Config, GeometryKind, IntegratorKind, KinematicsKind,
    PlanformKind, RotationalKind,
};
use crate::validate::ConfigError;

/// Input limits of the controller (rad), docs/model.md §5.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// θ ∈ [theta.0, theta.1] (rad).
    pub theta: (f64, f64),
    /// φ ∈ [phi.0, phi.1] (rad).
    pub phi: (f64, f64),
}

impl Limits {
    /// The limits configured in `[control]`.
    pub fn from_config(config: &Config) -> Self {
        let k = &config.control;
        Self {
            theta: (k.theta_min_deg.to_radians(), k.theta_max_deg.to_radians()),
            phi: (k.phi_min_deg.to_radians(), k.phi_max_deg.to_radians()),
        }
    }
}

/// The wing kinematics of `[wing]` and `[wing.kinematics]` (docs/model.md §2, §9.8).
pub fn kinematics(config: &Config) -> Result<Box<dyn WingKinematics>, ScenarioError> {
    Ok(checked_kinematics(config)?)
}

/// [`kinematics`], with errors naming the key (or the table file and line).
pub(crate) fn checked_kinematics(config: &Config) -> Result<Box<dyn WingKinematics>, ConfigError> {
    let w = &config.wing;
    let k = &w.kinematics;
    let f = w.frequency_hz;
    let deg = |v: &[f64]| v.iter().map(|x| x.to_radians()).collect::<Vec<_>>();
    let amplitude = w.feathering_amplitude_deg.to_radians();
    Ok(match k.kind {
        KinematicsKind::Sinusoidal => {
            Box::new(Sinusoidal::new(f, amplitude).map_err(|e| kinematics_error(config, &e))?)
        }
        KinematicsKind::Fourier => Box::new(
            Fourier::new(
                f,
                k.stroke_cos.clone(),
                k.stroke_sin.clone(),
                k.feathering_mean_deg.to_radians(),
                deg(&k.feathering_cos_deg),
                deg(&k.feathering_sin_deg),
            )
            .map_err(|e| {
                // A non-finite coefficient names its own key.
                let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
                let non_finite = [
                    ("wing.kinematics.stroke_cos", finite(&k.stroke_cos)),
                    ("wing.kinematics.stroke_sin", finite(&k.stroke_sin)),
                    (
                        "wing.kinematics.feathering_mean_deg",
                        k.feathering_mean_deg.is_finite(),
                    ),
                    (
                        "wing.kinematics.feathering_cos_deg",
                        finite(&k.feathering_cos_deg),
                    ),
                    (
                        "wing.kinematics.feathering_sin_deg",
                        finite(&k.feathering_sin_deg),
                    ),
                ]
                .into_iter()
                .find(|(_, ok)| !ok);
                if let Some((key, _)) = non_finite {
                    let value = match key {
                        "wing.kinematics.stroke_cos" => format!("{:?}", k.stroke_cos),
                        "wing.kinematics.stroke_sin" => format!("{:?}", k.stroke_sin),
                        "wing.kinematics.feathering_mean_deg" => k.feathering_mean_deg.to_string(),
                        "wing.kinematics.feathering_cos_deg" => {
                            format!("{:?}", k.feathering_cos_deg)
                        }
                        _ => format!("{:?}", k.feathering_sin_deg),
                    };
                    return ConfigError::Invalid {
                        key: key.into(),
                        value,
                        accepted: e.to_string(),
                    };
                }
                let key = match e {
                    KinematicsError::FeatheringAmplitude(_) => "wing.kinematics.feathering_cos_deg",
                    _ => "wing.kinematics.stroke_sin",
                };
                let value = match key {
                    "wing.kinematics.stroke_sin" => {
                        format!("{:?} (stroke_cos = {:?})", k.stroke_sin, k.stroke_cos)
                    }
                    _ => format!(
                        "{:?} (feathering_mean_deg = {}, feathering_sin_deg = {:?})",
                        k.feathering_cos_deg, k.feathering_mean_deg, k.feathering_sin_deg
                    ),
                };
                ConfigError::Invalid {
                    key: key.into(),
                    value,
                    accepted: e.to_string(),
                }
            })?,
        ),
        KinematicsKind::RotationTiming => Box::new(
            RotationTiming::new(f, amplitude, k.rotation_duration, k.rotation_phase).map_err(
                |e| {
                    let key = if e.to_string().contains("duration") {
                        "wing.kinematics.rotation_duration"
                    } else if e.to_string().contains("phase") {
                        "wing.kinematics.rotation_phase"
                    } else {
                        "wing.feathering_amplitude_deg"
                    };
                    ConfigError::invalid(
                        key,
                        (k.rotation_duration, k.rotation_phase),
                        e.to_string(),
                    )
                },
            )?,
        ),
        KinematicsKind::Table => {
            let Some(table) = &k.table else {
                return Err(ConfigError::invalid(
                    "wing.kinematics.table_file",
                    &k.table_file,
                    "a CSV file tau_over_period,stroke_deg,feathering_deg (read relative to \
                     the scenario file by the command-line tool and the Python package; from \
                     TOML text or a dict, give the rows), or rows in `wing.kinematics.table`, \
                     when kind = \"table\"",
                ));
            };
            let rows: Vec<BeatRow> = table
                .iter()
                .map(|r| BeatRow {
                    phase: r[0],
                    stroke: r[1].to_radians(),
                    feather: r[2].to_radians(),
                })
                .collect();
            Box::new(TabulatedBeat::new(f, &rows).map_err(|e| {
                match (&e, &k.table_file) {
                    (KinematicsError::Row { row, message }, Some(file)) => ConfigError::Invalid {
                        key: format!("wing.kinematics.table_file `{file}` line {}", row + 2),
                        value: format!("{:?}", table[*row]),
                        accepted: message.clone(),
                    },
                    (KinematicsError::Row { row, message }, None) => ConfigError::Invalid {
                        key: format!("wing.kinematics.table[{row}]"),
                        value: format!("{:?}", table.get(*row)),
                        accepted: message.clone(),
                    },
                    _ => ConfigError::invalid(
                        k.table_file
                            .as_deref()
                            .map_or("wing.kinematics.table", |_| "wing.kinematics.table_file"),
                        k.table_file.as_deref().unwrap_or("(inline table)"),
                        e.to_string(),
                    ),
                }
            })?)
        }
    })
}

/// The force coefficients named in `aero.coefficients` (docs/model.md §3.2, §9.9).
pub fn coefficients(config: &Config) -> Result<Coefficients, ConfigError> {
    let a = &config.aero;
    Ok(match a.coefficients {
        CoefficientsKind::Dickinson => Coefficients::Dickinson(Dickinson),
        CoefficientsKind::Wang2004 => Coefficients::Wang2004(Wang2004),
        CoefficientsKind::Table => {
            let Some(t) = &a.coefficients_table else {
                return Err(ConfigError::invalid(
                    "aero.coefficients_table",
                    "missing",
                    "rows [alpha_deg, C_L, C_D] from 0 to 90 deg when coefficients = \"table\"",
                ));
            };
            let rows: Vec<(f64, f64, f64)> =
                t.iter().map(|r| (r[0].to_radians(), r[1], r[2])).collect();
            Coefficients::Table(TabulatedCoefficients::new(&rows).map_err(|(row, message)| {
                ConfigError::Invalid {
                    key: format!("aero.coefficients_table[{row}]"),
                    value: format!("{:?}", t.get(row)),
                    accepted: message,
                }
            })?)
        }
    })
}

/// A kinematics error of the layers of `config`, naming the key it comes from. (A
/// validated configuration never makes one: this names the key should the layers'
/// checks ever be stricter than [`Config::validate`].)
fn kinematics_error(config: &Config, e: &vinsect_kinematics::KinematicsError) -> ConfigError {
    use vinsect_kinematics::KinematicsError as K;
    let w = &config.wing;
    match e {
        K::Frequency(_) => ConfigError::invalid("wing.frequency_hz", w.frequency_hz, e.to_string()),
        K::FeatheringAmplitude(_) => ConfigError::invalid(
            "wing.feathering_amplitude_deg",
            w.feathering_amplitude_deg,
            e.to_string(),
        ),
        K::Samples(_) => ConfigError::invalid("aero.n_tau", config.aero.n_tau, e.to_string()),
        K::Waveform(_) | K::Row { .. } => {
            ConfigError::invalid("wing.kinematics", w.kinematics.kind, e.to_string())
        }
    }
}

/// A blade-element error of the layers of `config`, naming the key it comes from (as
/// [`kinematics_error`]).
pub(crate) fn bem_error(config: &Config, e: &vinsect_bem::BemError) -> ConfigError {
    use vinsect_bem::BemError as B;
    let (w, a) = (&config.wing, &config.aero);
    let text = e.to_string();
    match e {
        B::Kinematics(k) => kinematics_error(config, k),
        B::Strips { .. } => ConfigError::invalid("aero.n_span", a.n_span, text),
        // The builder attaches the kinematics the model was built from; a mismatch is a
        // bug, reported against the key that sets the cycle table.
        B::KinematicsMismatch | B::NotInstantaneous => {
            ConfigError::invalid("aero.n_tau", a.n_tau, text)
        }
        B::Planform(_) => ConfigError::invalid("wing.planform_table", &w.planform_table, text),
        B::Parameter { name, .. } => {
            let (key, value) = match *name {
                "air density" => ("air.density_kg_m3", config.air.density_kg_m3),
                "rotation axis x_r" => (
                    "wing.feathering_axis_chord_fraction",
                    w.feathering_axis_chord_fraction,
                ),
                "action point x_i" => (
                    "wing.action_point_chord_fraction",
                    w.action_point_chord_fraction,
                ),
                "added-mass coefficient" => {
                    ("wing.added_mass_coefficient", w.added_mass_coefficient)
                }
                "mean chord" => ("wing.mean_chord_m", w.mean_chord_m),
                _ => ("wing.length_m", w.length_m),
            };
            ConfigError::invalid(key, value, text)
        }
    }
}

/// A body error of `config`'s `[insect]` and `[air]`, naming the key it comes from (as
/// [`kinematics_error`]).
pub(crate) fn body_error(config: &Config, e: &vinsect_dynamics::DynamicsError) -> ConfigError {
    let i = &config.insect;
    let text = e.to_string();
    let (key, value) = match e {
        vinsect_dynamics::DynamicsError::Parameter { name, .. } => match *name {
            "body mass" => ("insect.mass_kg", i.mass_kg),
            "gravity" => ("insect.gravity_m_s2", i.gravity_m_s2),
            "air density" => ("air.density_kg_m3", config.air.density_kg_m3),
            "body drag coefficient" => ("insect.body_drag_coefficient", i.body_drag_coefficient),
            _ if i.body_radius_m.is_none() => ("wing.length_m", config.wing.length_m),
            _ => ("insect.body_radius_m", config.body_radius()),
        },
        _ => ("insect.mass_kg", i.mass_kg),
    };
    ConfigError::invalid(key, value, text)
}

/// The planform of `[wing]`.
pub fn planform(config: &Config) -> Result<Box<dyn Planform>, ScenarioError> {
    let w = &config.wing;
    let invalid = |e: vinsect_bem::BemError| bem_error(config, &e);
    Ok(match (w.planform, &w.planform_table) {
        (PlanformKind::Table, Some(t)) => {
            let pts: Vec<(f64, f64)> = t.iter().map(|p| (p[0], p[1])).collect();
            Box::new(Tabulated::new(w.length_m, &pts).map_err(invalid)?)
        }
        _ => Box::new(Elliptic::new(w.length_m, w.mean_chord_m).map_err(invalid)?),
    })
}

/// The blade-element parameters of `[wing]`, `[air]` and `[aero]`.
pub fn aero_params(config: &Config) -> AeroParams {
    AeroParams {
        density: config.air.density_kg_m3,
        rotation_axis: config.wing.feathering_axis_chord_fraction,
        action_point: config.wing.action_point_chord_fraction,
        added_mass_coefficient: config.wing.added_mass_coefficient,
        n_span: config.aero.n_span,
        rotational_velocity: config.aero.rotational_kind() == RotationalKind::Walker,
        added_mass: config.aero.added_mass != AddedMassKind::None,
        added_mass_form: match config.aero.added_mass {
            AddedMassKind::Momentum => AddedMassForm::Momentum,
            _ => AddedMassForm::Paper,
        },
        rotational_force: config.aero.rotational_kind() == RotationalKind::SaneDickinson,
        geometry: match config.aero.geometry {
            GeometryKind::Translating => Geometry::Translating,
            GeometryKind::Revolving => Geometry::Revolving,
        },
    }
}

/// The blade-element model of one wing with Dickinson's coefficients, with the scalar
/// kernel (for its strips, cycle table and cycle history; [`aero_model`] honours
/// `aero.kernel`), its kinematics attached for instantaneous evaluation (docs/model.md
/// §9.2). Every other key is honoured; [`blade_element_with_coefficients`] also honours
/// `aero.coefficients`.
pub fn blade_element(config: &Config) -> Result<BladeElement, ScenarioError> {
    let k: std::sync::Arc<dyn WingKinematics> = std::sync::Arc::from(kinematics(config)?);
    let p = planform(config)?;
    BladeElement::new(
        k.as_ref(),
        p.as_ref(),
        aero_params(config),
        config.aero.n_tau,
    )
    .and_then(|m| m.with_kinematics(k))
    .map_err(|e| bem_error(config, &e).into())
}

/// The blade-element model of one wing with the coefficients of `aero.coefficients`
/// (scalar kernel), its kinematics attached (docs/model.md §9.2).
pub fn blade_element_with_coefficients(
    config: &Config,
) -> Result<BladeElement<Coefficients>, ScenarioError> {
    let k: std::sync::Arc<dyn WingKinematics> = std::sync::Arc::from(kinematics(config)?);
    let p = planform(config)?;
    BladeElement::with_coefficients(
        k.as_ref(),
        p.as_ref(),
        aero_params(config),
        config.aero.n_tau,
        coefficients(config)?,
    )
    .and_then(|m| m.with_kinematics(k))
    .map_err(|e| bem_error(config, &e).into())
}

/// The aerodynamic model of one wing, evaluated by the kernel named in `aero.kernel`
/// (variants the fast kernel does not cover are evaluated by the scalar one,
/// docs/model.md §9.9).
pub fn aero_model(config: &Config) -> Result<Box<dyn AeroModel>, ScenarioError> {
    if config.aero.coefficients == CoefficientsKind::Dickinson {
        Ok(config.aero.kernel.evaluate(blade_element(config)?))
    } else {
        Ok(Box::new(blade_element_with_coefficients(config)?))
    }
}

/// The body parameters of `[insect]` and `[air]`.
pub fn body(config: &Config) -> BodyParams {
    BodyParams {
        mass: config.insect.mass_kg,
        gravity: config.insect.gravity_m_s2,
        density: config.air.density_kg_m3,
        drag_coefficient: config.insect.body_drag_coefficient,
        drag_area: PI * config.body_radius().powi(2),
    }
}

/// The insect: the blade-element wings and the body.
pub fn insect(config: &Config) -> Result<Insect, ScenarioError> {
    let aero = aero_model(config)?;
    Insect::new(aero, body(config)).map_err(|e| body_error(config, &e).into())
}

/// The integrator named in `sim.integrator`.
pub fn integrator(config: &Config) -> Box<dyn Integrator> {
    match config.sim.integrator {
        IntegratorKind::Rk4 => Box::new(Rk4),
        IntegratorKind::SemiImplicitEuler => Box::new(SemiImplicitEuler),
    }
}
