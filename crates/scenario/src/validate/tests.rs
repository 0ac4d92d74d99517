//! The loader's rules (array lengths, long values cut, numbers kept bit for bit) and a
//! fuzz of the loader: arbitrary text and arbitrary TOML values at any key never panic,
//! are read or refused with an error (exit code 0 or 2), and a configuration that is read
//! either builds or fails as a model, never as an input error found too late.

use proptest::prelude::*;
use toml::{Table, Value};

use super::*;
use crate::Simulation;
use crate::config::DEFAULTS_TOML;

/// The defaults file with its optional keys (shown as comments) enabled: every key of the
/// sections (the optional disturbance tables at its end, arrays of tables among them, are
/// checked by `sim::disturbance_tests`).
fn every_key_text() -> String {
    DEFAULTS_TOML
        .lines()
        .take_while(|l| !l.starts_with("# Disturbances"))
        .map(|l| {
            if l.starts_with("# ") && l.contains(" = ") {
                &l[2..]
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn every_key_table() -> Table {
    toml::from_str(&every_key_text()).unwrap()
}

/// The dotted paths of every array in `v` (nested ones too, `control.q[1]`).
fn array_paths(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                array_paths(v, &p, out);
            }
        }
        Value::Array(a) => {
            out.push(path.to_string());
            for (i, v) in a.iter().enumerate() {
                array_paths(v, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// The value at a path of [`array_paths`].
fn at<'a>(v: &'a mut Value, path: &str) -> &'a mut Value {
    let mut v = v;
    for part in path.split('.') {
        let (name, indices) = part.split_once('[').map_or((part, ""), |(n, i)| (n, i));
        v = v.as_table_mut().unwrap().get_mut(name).unwrap();
        for i in indices.split('[').filter(|s| !s.is_empty()) {
            let i: usize = i.trim_end_matches(']').parse().unwrap();
            v = &mut v.as_array_mut().unwrap()[i];
        }
    }
    v
}

/// The value at a path of [`array_paths`], if it is there.
fn find<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    let mut v = v;
    for part in path.split('.') {
        let (name, indices) = part.split_once('[').map_or((part, ""), |(n, i)| (n, i));
        v = v.as_table()?.get(name)?;
        for i in indices.split('[').filter(|s| !s.is_empty()) {
            let i: usize = i.trim_end_matches(']').parse().unwrap();
            v = v.as_array()?.get(i)?;
        }
    }
    Some(v)
}

/// Every array key, longer by one element and shorter by one: refused with the key, the
/// length and the expected length, or read at the length written; never cut silently. By
/// text and by table (the sweep's path), the same.
#[test]
fn no_array_is_silently_shortened_or_padded() {
    let base = Value::Table(every_key_table());
    let mut paths = Vec::new();
    array_paths(&base, "", &mut paths);
    assert!(paths.len() >= 12, "{paths:?}");
    let mut refused = 0;
    for path in &paths {
        for grow in [true, false] {
            let mut v = base.clone();
            let a = at(&mut v, path).as_array_mut().unwrap();
            let written = if grow {
                a.push(a[0].clone());
                a.len()
            } else {
                a.pop();
                a.len()
            };
            let table = v.as_table().unwrap().clone();
            let text = toml::to_string(&table).unwrap();
            for (how, result) in [
                ("text", from_toml::<Config>(&text)),
                ("table", schema_from_table::<Config>(table.clone())),
            ] {
                match result {
                    Ok(c) => {
                        // An array emptied by the shrink is not written back (an empty
                        // list of coefficients is the same as none): length 0.
                        let back = Value::try_from(&c).unwrap();
                        let len = find(&back, path).map_or(0, |v| v.as_array().unwrap().len());
                        assert_eq!(len, written, "{how}: `{path}` read at another length");
                    }
                    Err(e) => {
                        refused += 1;
                        let m = e.to_string();
                        assert_eq!(e.key(), Some(path.as_str()), "{how}: {m}");
                        let expected = if grow { written - 1 } else { written + 1 };
                        assert!(
                            m.contains(&format!(
                                "invalid length {written}, expected an array of length {expected}"
                            )),
                            "{how}: {m}"
                        );
                        if how == "text" {
                            assert!(m.contains("line "), "{m}");
                        }
                    }
                }
            }
        }
    }
    // The fixed-size ones (q_diag, r_diag, q and its rows, r and its rows, start,
    // start_velocity, target, table points, curve points) both ways, by both paths.
    assert!(refused >= 4 * 12, "{refused}");
}

#[test]
fn the_examples_of_the_issue_are_refused_by_key_and_length() {
    for (text, key, len, expected) in [
        (
            "[control]\nq_diag = [1, 1, 1, 1, nan]",
            "control.q_diag",
            5,
            4,
        ),
        (
            "[scenario]\ntarget = [1, 1, 1e300]",
            "scenario.target",
            3,
            2,
        ),
        (
            "[control]\nq = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]]",
            "control.q",
            5,
            4,
        ),
        (
            "[wing]\nplanform = \"table\"\nplanform_table = [[0.0, 0.1], [1.0, 0.2, 7.0]]",
            "wing.planform_table[1]",
            3,
            2,
        ),
    ] {
        let e = parse(text).unwrap_err();
        assert_eq!(e.key(), Some(key), "{e}");
        let m = e.to_string();
        assert!(
            m.contains(&format!(
                "invalid length {len}, expected an array of length {expected}"
            )),
            "{m}"
        );
    }
}

/// A table read through its TOML text keeps every number bit for bit (a sweep's grid
/// points are read this way).
#[test]
fn numbers_survive_the_table_path_bit_for_bit() {
    for x in [
        1.25e-6,
        0.1 + 0.2,
        -0.0,
        5e-324,
        1e-300,
        f64::MAX,
        2.0e-6,
        4.95e-3,
        1.0 / 3.0,
    ] {
        let mut t = Table::new();
        let mut insect = Table::new();
        insect.insert("mass_kg".into(), Value::Float(x));
        t.insert("insect".into(), Value::Table(insect));
        let c: Config = schema_from_table(t).unwrap();
        assert_eq!(c.insect.mass_kg.to_bits(), x.to_bits(), "{x:e}");
    }
}

#[test]
fn long_values_are_cut_in_messages() {
    let long = "x".repeat(50_000_000);
    let e = parse(&format!("[sim]\nintegrator = \"{long}\"")).unwrap_err();
    let m = e.to_string();
    assert!(m.len() < 1000, "{} bytes", m.len());
    assert!(
        m.contains("characters cut") && m.contains("sim.integrator"),
        "{m}"
    );
    assert!(m.contains("rk4"), "the accepted names survive the cut: {m}");
    let e = parse(&format!("[scenario]\nname = \"{long}\"")).unwrap_err();
    assert!(e.to_string().len() < 1000);
    assert_eq!(shorten("short"), "short");
}

#[test]
fn numbers_in_messages_are_short() {
    let e = parse("[sim]\ndt_s = 1e-300").unwrap_err();
    assert_eq!(e.key(), Some("sim.dt_s"), "{e}");
    assert!(
        e.to_string().contains("1e-300") && e.to_string().len() < 200,
        "{e}"
    );
    let e = parse("[sim]\ndt_s = 1e-6\nduration_s = 10").unwrap_err();
    let m = e.to_string();
    assert_eq!(e.key(), Some("sim.duration_s"), "{m}");
    assert!(m.contains("limits.max_steps") && m.len() < 300, "{m}");
}

/// The table at a dotted section path (`wing`, `wing.kinematics`).
fn table_at<'a>(t: &'a mut Table, section: &str) -> &'a mut Table {
    section.split('.').fold(t, |t, part| {
        t.get_mut(part).and_then(Value::as_table_mut).unwrap()
    })
}

/// Every leaf key of the defaults file with a value of the wrong type and a non-finite or
/// absurd number: refused, naming the key.
#[test]
fn every_key_refuses_wrong_types_and_non_finite_values() {
    let base = every_key_table();
    let mut leaves = Vec::new();
    for (section, t) in &base {
        for (key, v) in t.as_table().unwrap() {
            match v {
                // A sub-table of optional keys (`[wing.kinematics]`): its own leaves (an
                // empty one is the default, not an error).
                Value::Table(sub) if sub.contains_key("kind") => {
                    for (k, x) in sub {
                        leaves.push((format!("{section}.{key}"), k.clone(), x.clone()));
                    }
                }
                _ => leaves.push((section.clone(), key.clone(), v.clone())),
            }
        }
    }
    assert!(leaves.len() >= 43, "{}", leaves.len());
    for (section, key, v) in &leaves {
        let path = format!("{section}.{key}");
        let wrong_type = match v {
            Value::String(_) => Value::Integer(1),
            Value::Boolean(_) => Value::String("yes".into()),
            _ => Value::String("1".into()),
        };
        let mut bad = vec![wrong_type, Value::Table(Table::new())];
        if matches!(v, Value::Float(_) | Value::Integer(_)) {
            bad.extend([
                Value::Float(f64::NAN),
                Value::Float(f64::INFINITY),
                Value::Float(-1e300),
                Value::Float(1e300),
            ]);
        }
        if let Value::Array(a) = v {
            bad.push(Value::Array(
                a.iter().map(|_| Value::Float(f64::NAN)).collect(),
            ));
        }
        for value in bad {
            let mut t = base.clone();
            // Bryson's rule makes Q and R: `control.bryson_max` is refused beside a full
            // `control.q` or `control.r`, so each is tried without the other.
            let control = t["control"].as_table_mut().unwrap();
            if path == "control.bryson_max" {
                control.remove("q");
                control.remove("r");
            } else {
                control.remove("bryson_max");
            }
            table_at(&mut t, section).insert(key.clone(), value.clone());
            // The table planform and the polyline are only checked when chosen.
            t["wing"]
                .as_table_mut()
                .unwrap()
                .insert("planform".into(), Value::String("table".into()));
            t["scenario"]
                .as_table_mut()
                .unwrap()
                .insert("curve".into(), Value::String("polyline".into()));
            t["scenario"]
                .as_table_mut()
                .unwrap()
                .insert("kind".into(), Value::String("tracking".into()));
            if path == "wing.planform" || path == "scenario.curve" || path == "scenario.kind" {
                table_at(&mut t, section).insert(key.clone(), value.clone());
            }
            let text = toml::to_string(&t).unwrap();
            let e = match parse(&text) {
                Err(e) => e,
                Ok(_) => panic!("`{path}` = {value} was accepted"),
            };
            let k = e.key().unwrap_or_default();
            assert!(
                k == path || k.starts_with(&format!("{path}[")),
                "`{path}` = {value}: the error names `{k}`: {e}"
            );
        }
    }
}

fn leaf() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<i64>().prop_map(Value::Integer),
        prop_oneof![
            Just(0i64),
            Just(-1),
            Just(1),
            Just(4),
            Just(20),
            Just(64),
            Just(65_536),
            Just(i64::MAX),
            Just(i64::MIN)
        ]
        .prop_map(Value::Integer),
        any::<f64>().prop_map(Value::Float),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(5e-324),
            Just(1e-300),
            Just(1e300),
            Just(-1e300),
            Just(0.0),
            Just(-0.0),
            Just(1.0),
            Just(1e-6)
        ]
        .prop_map(Value::Float),
        "\\PC{0,24}".prop_map(Value::String),
        prop_oneof![
            Just("table"),
            Just("polyline"),
            Just("tracking"),
            Just("scalar"),
            Just("semi-implicit-euler")
        ]
        .prop_map(|s| Value::String(s.into())),
        any::<bool>().prop_map(Value::Boolean),
        Just(Value::Datetime("1979-05-27T07:32:00Z".parse().unwrap())),
    ]
}

fn value() -> impl Strategy<Value = Value> {
    leaf().prop_recursive(3, 32, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..7).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..3)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

/// A dotted key: mostly one of the schema's, sometimes a made-up one.
fn key() -> impl Strategy<Value = (String, String)> {
    let base = every_key_table();
    let known: Vec<(String, String)> = base
        .iter()
        .flat_map(|(s, t)| {
            t.as_table()
                .unwrap()
                .keys()
                .map(|k| (s.clone(), k.clone()))
                .collect::<Vec<_>>()
        })
        .collect();
    prop_oneof![
        4 => prop::sample::select(known),
        1 => ("[a-z]{1,8}", "[a-z_]{1,10}"),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Arbitrary text: read or refused (exit code 0 or 2), never a panic; a refusal is a
    /// message of bounded length.
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        if let Err(e) = parse(&text) {
            prop_assert!(e.to_string().len() < 2000);
        }
    }

    /// The defaults file cut or spliced at random places.
    #[test]
    fn damaged_defaults_never_panic(at in 0usize..4000, cut in 0usize..200, insert in "\\PC{0,40}") {
        let text = every_key_text();
        let at = at.min(text.len());
        let at = (0..=at).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
        let end = (at + cut).min(text.len());
        let end = (end..=text.len()).find(|&i| text.is_char_boundary(i)).unwrap_or(text.len());
        let spliced = format!("{}{insert}{}", &text[..at], &text[end..]);
        let _ = parse(&spliced);
    }
}

/// A key of the schema with a value of its default's type near the default (scaled by
/// up to 1e±4, negated, or a special number): often valid, often at the edge.
fn near_default() -> impl Strategy<Value = ((String, String), Value)> {
    let base: Table = toml::from_str(DEFAULTS_TOML).unwrap();
    let leaves: Vec<(String, String, Value)> = base
        .iter()
        .flat_map(|(s, t)| {
            t.as_table()
                .unwrap()
                .iter()
                .map(|(k, v)| (s.clone(), k.clone(), v.clone()))
                .collect::<Vec<_>>()
        })
        .collect();
    fn near(v: &Value, scale: f64, pick: usize) -> Value {
        const SPECIAL: [f64; 8] = [0.0, -1.0, 5e-324, 1e-300, 1e300, f64::NAN, 90.0, 1e-6];
        const NAMES: [&str; 8] = [
            "table",
            "elliptic",
            "tracking",
            "polyline",
            "scalar",
            "semi-implicit-euler",
            "paper-cosine",
            "dickinson",
        ];
        match v {
            Value::Float(_) if pick.is_multiple_of(5) => {
                Value::Float(SPECIAL[pick / 5 % SPECIAL.len()])
            }
            Value::Float(x) => Value::Float(if pick % 7 == 1 { -x * scale } else { x * scale }),
            Value::Integer(i) => Value::Integer(((*i as f64) * scale).round() as i64),
            Value::Boolean(b) => Value::Boolean(*b ^ pick.is_multiple_of(2)),
            Value::String(_) => Value::String(NAMES[pick % NAMES.len()].into()),
            Value::Array(a) => Value::Array(
                a.iter()
                    .enumerate()
                    .map(|(k, x)| {
                        near(
                            x,
                            if k == pick % a.len().max(1) {
                                scale
                            } else {
                                1.0
                            },
                            pick / 3,
                        )
                    })
                    .collect(),
            ),
            other => other.clone(),
        }
    }
    (prop::sample::select(leaves), -4.0f64..4.0, 0usize..1000)
        .prop_map(|((s, k, v), e, pick)| ((s, k), near(&v, 10f64.powf(e), pick)))
}

/// Arbitrary TOML values at arbitrary keys of an otherwise valid scenario (by text and by
/// table, the sweep's path): no panic, the same verdict both ways, and a scenario that is
/// read either flies or fails as the model's physics can (no hover trim within the
/// limits or a lift that jumps across the weight, no stabilising gain, a singular mass
/// matrix, a divergence), never with an input error that validation should have found nor
/// with a non-finite number.
#[test]
fn arbitrary_values_at_any_key() {
    use proptest::test_runner::{Config as RunnerConfig, TestRunner};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use vinsect_dynamics::{DynamicsError, TrimError};

    use crate::ScenarioError;

    let flown = AtomicUsize::new(0);
    let mut runner = TestRunner::new(RunnerConfig {
        cases: 200,
        failure_persistence: None,
        ..RunnerConfig::default()
    });
    let strategy = prop::collection::vec(
        prop_oneof![
            1 => (key(), value()),
            3 => near_default(),
        ],
        1..4,
    );
    runner
        .run(&strategy, |changes| {
            let mut t: Table = toml::from_str(DEFAULTS_TOML).unwrap();
            t["sim"]
                .as_table_mut()
                .unwrap()
                .insert("duration_s".into(), Value::Float(0.02));
            for ((section, name), v) in &changes {
                let s = t
                    .entry(section.clone())
                    .or_insert_with(|| Value::Table(Table::new()));
                if let Some(s) = s.as_table_mut() {
                    s.insert(name.clone(), v.clone());
                }
            }
            let text = toml::to_string(&t).unwrap();
            let by_text = parse(&text);
            let by_table = from_table(t.clone());
            prop_assert_eq!(
                by_text.is_ok(),
                by_table.is_ok(),
                "{:?} / {:?}",
                by_text,
                by_table
            );
            let config = match by_text {
                Err(e) => {
                    prop_assert!(e.to_string().len() < 2000);
                    return Ok(());
                }
                Ok(c) => c,
            };
            // A huge resolution or a long flight is valid but slow in a test.
            if config.aero.n_span * config.aero.n_tau > 4096
                || vinsect_dynamics::step_count(config.duration(), config.sim.dt_s) > 200
            {
                return Ok(());
            }
            flown.fetch_add(1, Ordering::Relaxed);
            match Simulation::new(&config) {
                Ok(mut sim) => {
                    let run = sim.run_observed(&mut (), false);
                    match &run.flight.error {
                        None => prop_assert!(run.metrics.final_distance_m.is_finite()),
                        Some(e) => prop_assert!(
                            matches!(e, ScenarioError::Diverged { .. }),
                            "validated, then the flight failed: {}",
                            e
                        ),
                    }
                }
                Err(e) => prop_assert!(
                    matches!(
                        e,
                        ScenarioError::Trim(
                            TrimError::TooLittleLift { .. }
                                | TrimError::TooMuchLift { .. }
                                | TrimError::LiftJump { .. }
                        ) | ScenarioError::Lqr(_)
                            | ScenarioError::Dynamics(DynamicsError::SingularMass { .. })
                    ),
                    "validated, then refused: {}",
                    e
                ),
            }
            Ok(())
        })
        .unwrap();
    // The property is not vacuous: some of the changed scenarios were valid and flown.
    assert!(
        flown.load(Ordering::Relaxed) >= 20,
        "{}",
        flown.load(Ordering::Relaxed)
    );
}

/// Should a layer's own checks ever refuse what validation let through, the error names
/// the key, not a section with a dump of it.
#[test]
fn layer_errors_name_their_key() {
    let mut c = Config::default();
    c.wing.length_m = 1e300; // the body radius follows it: an infinite drag area
    let e = crate::build::insect(&c).err().unwrap().to_string();
    assert!(
        e.starts_with("invalid value for `wing.length_m`: 1e300"),
        "{e}"
    );
    c.insect.body_radius_m = Some(1e300);
    let e = crate::build::insect(&c).err().unwrap().to_string();
    assert!(
        e.starts_with("invalid value for `insect.body_radius_m`"),
        "{e}"
    );
    let mut c = Config::default();
    c.wing.frequency_hz = -1.0;
    let e = crate::build::aero_model(&c).err().unwrap().to_string();
    assert!(
        e.starts_with("invalid value for `wing.frequency_hz`"),
        "{e}"
    );
    let mut c = Config::default();
    c.aero.n_span = 0;
    let e = crate::build::aero_model(&c).err().unwrap().to_string();
    assert!(e.starts_with("invalid value for `aero.n_span`"), "{e}");
    let mut c = Config::default();
    c.control.q = Some([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, -1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    let e = c.validate().unwrap_err();
    assert_eq!(e.key(), Some("control.q"), "{e}");
}
