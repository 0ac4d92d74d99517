//! Hostile input: a table of cases (a file's content or flags → the exit code and a part
//! of the message), for every class of defect of the reliability issue, and every key of
//! `vinsect config --defaults` with out-of-range, wrong-type, wrong-length and non-finite
//! values. Nothing panics, every refusal names what it refuses.

mod common;

use std::path::Path;
use std::process::{Output, Stdio};

use common::{command, ok, read, stderr, stdout, vinsect};

/// One case: files to write (name, bytes), the command, the exit code, and fragments the
/// message on stderr must contain.
struct Case {
    files: Vec<(&'static str, Vec<u8>)>,
    args: Vec<String>,
    code: i32,
    fragments: Vec<String>,
}

fn case(files: &[(&'static str, &[u8])], args: &[&str], code: i32, fragments: &[&str]) -> Case {
    Case {
        files: files.iter().map(|(n, b)| (*n, b.to_vec())).collect(),
        args: args.iter().map(|s| s.to_string()).collect(),
        code,
        fragments: fragments.iter().map(|s| s.to_string()).collect(),
    }
}

/// A scenario file `s.toml` with `text`, flown by `vinsect run`.
fn scenario(text: &str, code: i32, fragments: &[&str]) -> Case {
    case(
        &[("s.toml", text.as_bytes())],
        &["run", "s.toml", "--out", "out"],
        code,
        fragments,
    )
}

/// A sweep file `w.toml` of the paper preset with `body` (its [set] and [[param]]s).
fn sweep(body: &str, code: i32, fragments: &[&str]) -> Case {
    let text = format!("preset = \"paper-point-to-point\"\n{body}\n");
    Case {
        files: vec![("w.toml", text.into_bytes())],
        args: ["sweep", "w.toml", "--out", "out", "--dry-run"]
            .map(String::from)
            .to_vec(),
        code,
        fragments: fragments.iter().map(|s| s.to_string()).collect(),
    }
}

/// A CARE problem `p.json` with `text`.
fn care(text: &str, code: i32, fragments: &[&str]) -> Case {
    case(
        &[("p.json", text.as_bytes())],
        &["care", "--input", "p.json", "--json"],
        code,
        fragments,
    )
}

/// Runs every case, in a fresh folder each, a few at a time; reports every failure.
fn check(cases: Vec<Case>) {
    let failures: Vec<String> = std::thread::scope(|scope| {
        let chunks: Vec<&[Case]> = cases.chunks(cases.len().div_ceil(3).max(1)).collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| scope.spawn(move || chunk.iter().filter_map(run_case).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

fn run_case(c: &Case) -> Option<String> {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in &c.files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let args: Vec<&str> = c.args.iter().map(String::as_str).collect();
    let o = vinsect(&args, dir.path());
    let err = stderr(&o);
    let what = || {
        let first = c.files.first().map_or(String::new(), |(_, b)| {
            let t = String::from_utf8_lossy(b);
            t.chars().take(160).collect::<String>()
        });
        format!("{args:?} [{:?}] with {first:?}", c.fragments)
    };
    if o.status.code() != Some(c.code) {
        return Some(format!(
            "{}: exit {:?}, expected {}: {}",
            what(),
            o.status.code(),
            c.code,
            err.chars().take(400).collect::<String>()
        ));
    }
    if err.contains("panicked") || (c.code != 0 && err.trim().is_empty()) {
        return Some(format!("{}: a panic or no message: {err}", what()));
    }
    if err.len() > 5000 {
        return Some(format!("{}: a message of {} bytes", what(), err.len()));
    }
    for f in &c.fragments {
        if !err.contains(f.as_str()) {
            return Some(format!(
                "{}: the message lacks {f:?}: {}",
                what(),
                err.chars().take(400).collect::<String>()
            ));
        }
    }
    if c.code == 2 && dir.path().join("out").exists() {
        return Some(format!("{}: invalid input wrote outputs", what()));
    }
    None
}

const LENGTH: &str = "invalid length";

/// Extra or missing array elements are refused by key, length and expected length, by
/// every path a configuration comes in.
#[test]
fn array_lengths() {
    check(vec![
        scenario(
            "[control]\nq_diag = [1, 1, 1, 1, nan]",
            2,
            &[
                "control.q_diag",
                "invalid length 5, expected an array of length 4",
                "line 2",
            ],
        ),
        scenario(
            "[scenario]\ntarget = [1, 1, 1e300]",
            2,
            &[
                "scenario.target",
                "invalid length 3, expected an array of length 2",
            ],
        ),
        scenario(
            "[control]\nq = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [1, 2, 3, 4]]",
            2,
            &[
                "control.q",
                "invalid length 5, expected an array of length 4",
            ],
        ),
        scenario(
            "[control]\nq = [[1, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
            2,
            &[
                "control.q[1]",
                "invalid length 5, expected an array of length 4",
            ],
        ),
        scenario(
            "[control]\nr = [[1, 0], [0, 1, 0]]",
            2,
            &[
                "control.r[1]",
                "invalid length 3, expected an array of length 2",
            ],
        ),
        scenario(
            "[wing]\nplanform = \"table\"\nplanform_table = [[0.0, 0.1, 9], [1.0, 0.2, 9]]",
            2,
            &[
                "wing.planform_table[0]",
                "invalid length 3, expected an array of length 2",
            ],
        ),
        scenario(
            "[scenario]\nkind = \"tracking\"\ncurve = \"polyline\"\npoints = [[0, 0], [1, 1, 1]]",
            2,
            &["scenario.points[1]", LENGTH],
        ),
        scenario(
            "[control]\nr_diag = [1, 1, 1]",
            2,
            &["control.r_diag", LENGTH],
        ),
        scenario(
            "[control]\nr_diag = [1]",
            2,
            &["control.r_diag", "invalid length 1"],
        ),
        scenario("[scenario]\nstart = []", 2, &["scenario.start", LENGTH]),
        scenario(
            "[scenario]\nstart_velocity = [0, 0, 0, 0]",
            2,
            &["scenario.start_velocity", LENGTH],
        ),
        // The same through a sweep's [set] and [[param]] values.
        sweep(
            "[set]\n\"control.q_diag\" = [1, 1, 1, 1, 1]\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]",
            2,
            &[
                "control.q_diag",
                "invalid length 5, expected an array of length 4",
            ],
        ),
        sweep(
            "[[param]]\npath = \"scenario.target\"\nvalues = [[1, 1], [1, 1, 1]]",
            2,
            &[
                "scenario.target",
                "invalid length 3, expected an array of length 2",
            ],
        ),
        sweep(
            "[[param]]\npath = \"control.q\"\nvalues = [[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]]]",
            2,
            &["control.q", LENGTH],
        ),
        // And a CARE problem's matrices.
        care(
            r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1], [2]], "q": [[1, 0], [0, 1]], "r": [[1]]}"#,
            2,
            &["`b` is 3×1, expected 2×1"],
        ),
        care(
            r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "r": [[1]]}"#,
            2,
            &["`q` is 3×3, expected 2×2"],
        ),
        care(
            r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": [[1, 0], [0, 1]]}"#,
            2,
            &["`r` is 2×2, expected 1×1"],
        ),
        care(
            r#"{"a": [[0, 1, 2], [0, 0, 1], [1, 1, 1]], "b": [[0], [1], [1]], "q": [[1, 0, 0], [0, 1, 0], [0, 0, 1, 5]], "r": [[1]]}"#,
            2,
            &["`q` row 2 has length 4, expected 3"],
        ),
        care(
            r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": [[1]], "s": 1}"#,
            2,
            &["unknown key `s`"],
        ),
    ]);
}

/// Bytes that are not UTF-8 are malformed input, wherever they are read.
#[test]
fn invalid_utf8_is_malformed_input() {
    let bad: &[u8] = b"[insect]\nmass_kg = 2e-6 # \xff\xfe\n";
    check(vec![
        case(
            &[("s.toml", bad)],
            &["run", "s.toml", "--out", "out"],
            2,
            &["not UTF-8", "line 2"],
        ),
        case(
            &[("s.toml", bad)],
            &["hover", "--config", "s.toml"],
            2,
            &["s.toml", "not UTF-8"],
        ),
        case(
            &[("w.toml", b"preset = \"paper-point-to-point\" \xc3\x28\n")],
            &["sweep", "w.toml", "--out", "out"],
            2,
            &["w.toml", "not UTF-8"],
        ),
        case(
            &[
                (
                    "w.toml",
                    b"base = \"s.toml\"\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]\n",
                ),
                ("s.toml", bad),
            ],
            &["sweep", "w.toml", "--out", "out"],
            2,
            &["s.toml", "not UTF-8"],
        ),
        case(
            &[("p.json", b"{\"a\": \xff}")],
            &["care", "--input", "p.json"],
            2,
            &["not UTF-8"],
        ),
    ]);
}

/// Wind, kicks and the fly's limits (issue 13): a gust of no duration or no direction, a
/// negative delay or noise, a rate limit that is not positive exit 2 naming the key; an
/// event outside the flight warns on stderr and the run succeeds.
#[test]
fn disturbance_input_names_the_key() {
    let hold = "[scenario]\nkind = \"hold\"\n[sim]\nduration_s = 0.05\n";
    let gust =
        |body: &str| format!("{hold}[[wind.gusts]]\namplitude_m_s = 0.3\nstart_s = 0.01\n{body}\n");
    let with = |extra: &str| format!("{hold}{extra}");
    check(vec![
        scenario(
            &gust("duration_s = 0.0\ndirection = [1.0, 0.0]"),
            2,
            &["wind.gusts[0].duration_s"],
        ),
        scenario(
            &gust("duration_s = -0.1\ndirection = [1.0, 0.0]"),
            2,
            &["wind.gusts[0].duration_s"],
        ),
        scenario(
            &gust("duration_s = 0.1\ndirection = [0.0, 0.0]"),
            2,
            &["wind.gusts[0].direction"],
        ),
        scenario(
            &with(
                "[[wind.gusts]]\namplitude_m_s = nan\nstart_s = 0.01\nduration_s = 0.1\ndirection = [1.0, 0.0]",
            ),
            2,
            &["wind.gusts[0].amplitude_m_s"],
        ),
        scenario(
            &gust("duration_s = 0.1\ndirection = [1.0, inf]"),
            2,
            &["wind.gusts[0].direction"],
        ),
        scenario(
            &with("[[perturbations]]\ntime_s = 0.01\ndelta_velocity_m_s = [0.1, nan]"),
            2,
            &["perturbations[0].delta_velocity_m_s"],
        ),
        scenario(
            &with("[[perturbations]]\ntime_s = -1.0\ndelta_velocity_m_s = [0.1, 0.0]"),
            2,
            &["perturbations[0].time_s"],
        ),
        scenario(
            &with("[control]\ndelay_steps = -1"),
            2,
            &["control.delay_steps"],
        ),
        scenario(
            &with("[control]\nnoise_std = [0.0, 0.0, -1e-3, 0.0]"),
            2,
            &["control.noise_std[2]"],
        ),
        scenario(
            &with("[control]\ntheta_rate_max_deg_s = 0"),
            2,
            &["control.theta_rate_max_deg_s"],
        ),
        scenario(
            &with("[control]\nphi_rate_max_deg_s = -1.0"),
            2,
            &["control.phi_rate_max_deg_s"],
        ),
        scenario(
            &with("[[perturbations]]\ntime_s = 1.0\ndelta_velocity_m_s = [0.1, 0.0]"),
            0,
            &["perturbations[0].time_s", "no effect"],
        ),
        scenario(
            &gust("duration_s = 0.1\ndirection = [1.0, 0.0]"),
            0,
            &["wind.gusts[0]", "only its start is flown"],
        ),
    ]);
}

/// Values that pass for numbers but that the model cannot compute with are refused by
/// key, with the value in its short form; results that are not finite are never a
/// success; a run of no step is refused.
#[test]
fn messages_name_the_key() {
    let long = "x".repeat(50_000_000);
    check(vec![
        scenario("[wing]\nlength_m = 1e300", 2, &["`wing.length_m`", "1e300"]),
        // A table written as an array: serde would read it by position (mass, gravity).
        scenario(
            "insect = [1, 2]",
            2,
            &["`insect`", "line 1", "expected a table"],
        ),
        scenario(
            "[control]\nschedule_vx = [-1, 1, 3]",
            2,
            &["`control.schedule_vx`", "expected a table"],
        ),
        // Unsigned keys read beyond TOML's signed integers: named by key and line.
        scenario(
            "[control]\nnoise_seed = 9223372036854775808",
            2,
            &["`control.noise_seed`", "line 2", "9223372036854775808"],
        ),
        scenario(
            "[limits]\nmax_steps = 18446744073709551615",
            2,
            &["`limits.max_steps`", "18446744073709551615"],
        ),
        scenario(
            "[insect]\nbody_radius_m = 1e300",
            2,
            &["`insect.body_radius_m`"],
        ),
        scenario(
            "[control]\nq = [[1, 1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
            2,
            &["`control.q`", "symmetric"],
        ),
        scenario(
            "[control]\nq = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
            2,
            &["`control.q`", "positive semidefinite"],
        ),
        scenario(
            "[control]\nr = [[1, 2], [2, 1]]",
            2,
            &["`control.r`", "positive definite"],
        ),
        scenario("[sim]\ndt_s = 1e-300", 2, &["`sim.dt_s`", "1e-300"]),
        scenario("[sim]\ndt_s = 5e-324", 2, &["`sim.dt_s`", "5e-324"]),
        scenario(
            "[control]\nphi_max_deg = 5e-324",
            2,
            &["control.phi_max_deg", "5e-324"],
        ),
        scenario(
            "[control]\ntheta_min_deg = 10",
            2,
            &["`control.theta_min_deg`"],
        ),
        scenario("[wing]\nfrequency_hz = 5e-324", 2, &["`wing.frequency_hz`"]),
        scenario("[wing]\nfrequency_hz = 1e300", 2, &["`wing.frequency_hz`"]),
        scenario("[insect]\nmass_kg = 1e300", 2, &["`insect.mass_kg`"]),
        scenario("[air]\ndensity_kg_m3 = 1e300", 2, &["`air.density_kg_m3`"]),
        scenario("[wing]\nmean_chord_m = 1e300", 2, &["`wing.mean_chord_m`"]),
        scenario(
            "[wing]\nadded_mass_coefficient = 1e300",
            2,
            &["`wing.added_mass_coefficient`"],
        ),
        scenario(
            "[wing]\nfeathering_amplitude_deg = 5e-324",
            2,
            &["`wing.feathering_amplitude_deg`"],
        ),
        scenario(
            "[control]\nr_diag = [5e-324, 1]",
            2,
            &["`control.r_diag[0]`"],
        ),
        scenario(
            "[control]\nq_diag = [1e300, 1, 1, 1]",
            2,
            &["`control.q_diag[0]`"],
        ),
        scenario(
            "[scenario]\nkind = \"tracking\"\ncurve = \"polyline\"\npoints = [[0, 0], [1e-300, 0], [1, 1]]",
            2,
            &["`scenario.points[1]`", "1e-6 m from the previous"],
        ),
        scenario(
            &format!("[sim]\nintegrator = \"{long}\""),
            2,
            &["sim.integrator", "characters cut", "rk4"],
        ),
        scenario(
            &format!("[scenario]\nname = \"{long}\""),
            2,
            &["scenario.name", "characters cut"],
        ),
        scenario(&format!("[{long}]\nx = 1"), 2, &["characters cut"]),
        // A duration shorter than one step.
        scenario(
            "[sim]\nduration_s = 0.001",
            2,
            &["`sim.duration_s`", "sim.dt_s = 0.00495"],
        ),
        case(
            &[],
            &["run", "--duration", "0.004", "--out", "out"],
            2,
            &["`sim.duration_s`", "sim.dt_s"],
        ),
        case(
            &[],
            &["run", "--duration", "-1", "--out", "out"],
            2,
            &["--duration"],
        ),
        // Flags of `forces`: ranges, and no non-finite success.
        case(
            &[],
            &[
                "forces",
                "--theta-deg",
                "1e300",
                "--phi-deg",
                "1e300",
                "--json",
            ],
            2,
            &["--theta-deg", "1e300"],
        ),
        case(
            &[],
            &["forces", "--theta-deg", "0", "--phi-deg", "-5"],
            2,
            &["--phi-deg"],
        ),
        case(
            &[],
            &[
                "forces",
                "--theta-deg",
                "0",
                "--phi-deg",
                "90",
                "--vx",
                "inf",
            ],
            2,
            &["--vx"],
        ),
        // A sweep flies no grid point its validation would have refused: refused up front.
        sweep(
            "set.scenario.kind = \"tracking\"\nset.scenario.curve = \"polyline\"\n[[param]]\npath = \"scenario.points\"\nvalues = [[[0, 0], [1, 1]], [[0, 0], [1e-300, 0]]]",
            2,
            &["grid point 1", "scenario.points[1]"],
        ),
        sweep(
            "[[param]]\npath = \"wing.frequency_hz\"\nvalues = [202, 5e-324]",
            2,
            &["grid point 1", "`wing.frequency_hz`"],
        ),
        sweep(
            &format!("[[param]]\npath = \"{long}\"\nvalues = [1]"),
            2,
            &["characters cut"],
        ),
    ]);
}

/// `[set]` is validated with the `[[param]]` values applied: a table planform chosen in
/// `[set]` with its table swept is valid (docs/sweeps.md).
#[test]
fn set_is_validated_with_the_params_applied() {
    check(vec![
        sweep(
            "[set]\n\"wing.planform\" = \"table\"\n[[param]]\npath = \"wing.planform_table\"\nvalues = [[[0.0, 0.1], [1.0, 0.3]], [[0.0, 0.2], [0.5, 0.3], [1.0, 0.1]]]",
            0,
            &[],
        ),
        // A [set] that no grid point repairs is still refused, by key.
        sweep(
            "[set]\n\"sim.duration_s\" = -1.0\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]",
            2,
            &["`sim.duration_s`"],
        ),
    ]);
}

/// The resource limits: refused with the limit and how to raise it; raised, accepted.
#[test]
fn resource_limits() {
    let identity = |n: usize| {
        let rows: Vec<String> = (0..n)
            .map(|i| {
                let r: Vec<&str> = (0..n).map(|j| if i == j { "1" } else { "0" }).collect();
                format!("[{}]", r.join(","))
            })
            .collect();
        format!("[{}]", rows.join(","))
    };
    let neg = identity(12).replace('1', "-1");
    let p12 = format!(
        r#"{{"a": {neg}, "b": {id}, "q": {id}, "r": {id}}}"#,
        id = identity(12)
    );
    check(vec![
        scenario(
            "[aero]\nn_span = 65536\nn_tau = 65536",
            2,
            &["aero.n_tau", "limits.max_samples = 65536", "raise `limits.max_samples`"],
        ),
        scenario(
            "[aero]\nn_span = 300\nn_tau = 256",
            2,
            &["76800 samples", "limits.max_samples"],
        ),
        case(
            &[("s.toml", b"[aero]\nn_span = 300\nn_tau = 256\n[limits]\nmax_samples = 100000\n")],
            &["forces", "--config", "s.toml", "--theta-deg", "0", "--phi-deg", "90"],
            0,
            &[],
        ),
        scenario(
            "[sim]\nduration_s = 10000",
            2,
            &["`sim.duration_s`", "limits.max_steps = 1000000", "raise `limits.max_steps`"],
        ),
        scenario("[limits]\nmax_steps = 0", 2, &["`limits.max_steps`"]),
        // Resolved: N_τ integrator steps per beat (13 M rows of substeps here, 2.4 GB).
        scenario(
            "[sim]\nmode = \"resolved\"\nevery_substep = true\nduration_s = 1\n[aero]\nn_span = 1\nn_tau = 65536",
            2,
            &["`sim.duration_s`", "integrator steps with sim.every_substep", "aero.n_tau = 65536", "raise `limits.max_steps`"],
        ),
        // Without the substeps file, the beats count (checked without flying).
        sweep(
            "[set]\n\"sim.mode\" = \"resolved\"\n\"sim.duration_s\" = 1\n\"aero.n_span\" = 1\n\"aero.n_tau\" = 65536\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]",
            0,
            &[],
        ),
        scenario("[limits]\nmax_steps = 2000000000", 2, &["`limits.max_steps`"]),
        scenario("[limits]\nmax_samples = -1", 2, &["limits.max_samples"]),
        // Raised: valid (checked without flying, by a dry sweep).
        sweep(
            "[set]\n\"sim.duration_s\" = 10000\n\"limits.max_steps\" = 3000000\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]",
            0,
            &[],
        ),
        care(&p12, 0, &[]),
        case(
            &[("p.json", p12.as_bytes())],
            &["care", "--input", "p.json", "--max-n", "10"],
            2,
            &["n = 12", "--max-n 10", "--max-n 12"],
        ),
        case(
            &[("w.toml", b"preset = \"paper-point-to-point\"\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]\n")],
            &["sweep", "w.toml", "--out", "out", "--jobs", "100000"],
            2,
            &["--jobs", "100000", "1 to 256"],
        ),
        // A configuration is read up to 64 MiB: a device that never ends, or a large file
        // given by mistake, is refused by its size before it fills the memory.
        case(&[], &["run", "/dev/zero", "--out", "out"], 2, &["/dev/zero", "64 MiB"]),
        case(&[], &["hover", "--config", "/dev/zero"], 2, &["/dev/zero", "64 MiB"]),
        case(&[], &["sweep", "/dev/zero", "--out", "out", "--dry-run"], 2, &["/dev/zero", "64 MiB"]),
        case(&[], &["care", "--input", "/dev/zero"], 2, &["/dev/zero", "64 MiB"]),
        Case {
            files: vec![("big.toml", vec![b'#'; 65 << 20])],
            args: ["run", "big.toml", "--out", "out"].map(String::from).to_vec(),
            code: 2,
            fragments: ["big.toml", "65.0 MiB is more than a configuration may hold (64 MiB)"]
                .map(String::from)
                .to_vec(),
        },
    ]);
}

/// Every key of `vinsect config --defaults` with a value out of range, of the wrong type,
/// of the wrong length, or not finite: exit code 2, naming the key.
#[test]
fn every_key_of_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let o = vinsect(&["config", "--defaults"], dir.path());
    ok(&o);
    // The optional keys and tables are shown as comments: enable them.
    let text: String = stdout(&o)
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
    let mut base: toml::Table = toml::from_str(&text).unwrap();
    // Bryson's rule makes Q and R: `control.bryson_max` is refused beside a full
    // `control.q` or `control.r`, so the base leaves it out and its cases leave those out.
    let bryson = base["control"]
        .as_table_mut()
        .unwrap()
        .remove("bryson_max")
        .expect("config --defaults lists control.bryson_max");
    // The arrays of tables (`[[wind.gusts]]`, `[[perturbations]]`: any number of them) have
    // their own test, `disturbance_input_names_the_key`; `wind.steady_m_s` and
    // `[wind.turbulence]` are tested here.
    base.remove("perturbations")
        .expect("config --defaults lists [[perturbations]]");
    base["wind"]
        .as_table_mut()
        .expect("config --defaults lists [wind]")
        .remove("gusts")
        .expect("config --defaults lists [[wind.gusts]]");
    let mut entries: Vec<(String, String, toml::Value)> = base
        .iter()
        .flat_map(|(section, table)| {
            let table = table.as_table().unwrap();
            table
                .iter()
                .map(move |(k, v)| (section.clone(), k.clone(), v.clone()))
        })
        .collect();
    entries.push(("control".into(), "bryson_max".into(), bryson));
    let mut cases = Vec::new();
    let mut keys = 0;
    {
        for (section, key, value) in &entries {
            keys += 1;
            let path = format!("{section}.{key}");
            let mut bad: Vec<toml::Value> = Vec::new();
            match value {
                toml::Value::Float(_) | toml::Value::Integer(_) => {
                    bad.extend(
                        [-1e300, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
                            .map(toml::Value::Float),
                    );
                    bad.push(toml::Value::String("1".into()));
                    bad.push(toml::Value::Array(vec![value.clone()]));
                }
                toml::Value::Boolean(_) => {
                    bad.push(toml::Value::String("true".into()));
                    bad.push(toml::Value::Integer(1));
                }
                toml::Value::String(_) => {
                    // A file name is any string: whether it names a file is checked where
                    // it is read (`vinsect run` with a scheduled gain), not by the loader.
                    if !key.ends_with("_file") {
                        bad.push(toml::Value::String("../no-such-name".into()));
                    }
                    bad.push(toml::Value::Integer(1));
                    bad.push(toml::Value::Array(vec![value.clone()]));
                }
                toml::Value::Array(a) => {
                    let mut longer = a.clone();
                    longer.push(a[0].clone());
                    let nan = a
                        .iter()
                        .map(|v| match v {
                            toml::Value::Array(r) => toml::Value::Array(
                                r.iter().map(|_| toml::Value::Float(f64::NAN)).collect(),
                            ),
                            _ => toml::Value::Float(f64::INFINITY),
                        })
                        .collect();
                    bad.push(toml::Value::Array(nan));
                    bad.push(toml::Value::String("[1, 1]".into()));
                    let fixed = !matches!(
                        key.as_str(),
                        "planform_table" | "points" | "coefficients_table"
                    );
                    if fixed {
                        bad.push(toml::Value::Array(longer));
                        bad.push(toml::Value::Array(a[..a.len() - 1].to_vec()));
                    } else {
                        // A point of the wrong length.
                        let mut point = a[0].as_array().unwrap().clone();
                        point.push(toml::Value::Float(0.5));
                        let mut wrong = a.clone();
                        wrong[0] = toml::Value::Array(point);
                        bad.push(toml::Value::Array(wrong));
                    }
                }
                toml::Value::Table(sub) => {
                    // An inline table (a grid such as `control.schedule_vx`): each entry
                    // of the wrong type or not finite, and the table replaced by a number.
                    bad.push(toml::Value::Integer(1));
                    // `[wing.kinematics]`: an entry is checked when its kind is chosen,
                    // so the kind that reads it is chosen (with a valid Fourier series).
                    let chosen = |k: &str| {
                        let mut t = sub.clone();
                        if path == "wing.kinematics" {
                            let kind = match k {
                                "rotation_duration" | "rotation_phase" => "rotation-timing",
                                "feathering_mean_deg" => "fourier",
                                "table_file" => "table",
                                _ => return t,
                            };
                            t.insert("kind".into(), toml::Value::String(kind.into()));
                            let one = |x: f64| toml::Value::Array(vec![toml::Value::Float(x)]);
                            t.insert("stroke_sin".into(), one(1.0));
                            t.insert("feathering_cos_deg".into(), one(55.0));
                        }
                        t
                    };
                    for (k, x) in sub {
                        // A file name is any string (see above): a number instead.
                        let mut wrong = chosen(k);
                        let string = if k.ends_with("_file") {
                            toml::Value::Integer(1)
                        } else {
                            toml::Value::String("1".into())
                        };
                        wrong.insert(k.clone(), string);
                        bad.push(toml::Value::Table(wrong));
                        if matches!(x, toml::Value::Float(_) | toml::Value::Integer(_)) {
                            for f in [f64::NAN, f64::INFINITY, -1e300] {
                                let mut wrong = chosen(k);
                                wrong.insert(k.clone(), toml::Value::Float(f));
                                bad.push(toml::Value::Table(wrong));
                            }
                        }
                    }
                }
                other => panic!("{path}: {other:?}"),
            }
            for v in bad {
                let mut t = base.clone();
                // The table planform and the polyline are checked only when chosen.
                t["wing"]["planform"] = toml::Value::String("table".into());
                t["scenario"]["kind"] = toml::Value::String("tracking".into());
                t["scenario"]["curve"] = toml::Value::String("polyline".into());
                // The coefficient table likewise.
                if key == "coefficients_table" {
                    t["aero"]["coefficients"] = toml::Value::String("table".into());
                }
                if key == "bryson_max" {
                    let control = t["control"].as_table_mut().unwrap();
                    control.remove("q");
                    control.remove("r");
                }
                t[section.as_str()]
                    .as_table_mut()
                    .unwrap()
                    .insert(key.clone(), v.clone());
                let text = toml::to_string(&t).unwrap();
                let shown = format!("{path} = {v}");
                let mut c = scenario(&text, 2, &[]);
                c.fragments = vec![path.clone()];
                c.args = ["hover", "--config", "s.toml"].map(String::from).to_vec();
                let _ = shown;
                cases.push(c);
            }
        }
    }
    assert!(keys >= 43, "{keys} keys");
    // The base with the choices above is valid.
    let mut t = base.clone();
    t["wing"]["planform"] = toml::Value::String("table".into());
    t["scenario"]["kind"] = toml::Value::String("tracking".into());
    t["scenario"]["curve"] = toml::Value::String("polyline".into());
    std::fs::write(dir.path().join("base.toml"), toml::to_string(&t).unwrap()).unwrap();
    ok(&vinsect(&["hover", "--config", "base.toml"], dir.path()));
    check(cases);
}

/// A closed stdout ends the command quietly (exit code 0, no message); a full one is an
/// I/O error (exit code 4) with a message.
#[cfg(unix)]
#[test]
fn closed_and_full_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let closed = |args: &[&str]| -> Output {
        let mut child = command(args, d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        child.wait_with_output().unwrap()
    };
    for args in [
        &["hover"][..],
        &["hover", "--json"],
        &["config", "--defaults"],
        &["presets"],
        &["forces", "--theta-deg", "0", "--phi-deg", "90"],
        &["run", "--duration", "0.2", "--out", "r", "--json"],
    ] {
        let o = closed(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("error"), "{args:?}: {}", stderr(&o));
    }
    assert!(d.join("r/summary.json").exists());
    std::fs::write(
        d.join("w.toml"),
        "preset = \"paper-point-to-point\"\nset.sim.duration_s = 0.05\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6, 2.1e-6]\n",
    )
    .unwrap();
    let o = closed(&["sweep", "w.toml", "--out", "s"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(read(d.join("s/sweep.csv")).lines().count(), 3);

    if Path::new("/dev/full").exists() {
        for args in [
            &["config", "--defaults"][..],
            &["hover", "--json"],
            &["presets"],
        ] {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let o = command(args, d)
                .stdout(Stdio::from(full))
                .stderr(Stdio::piped())
                .output()
                .unwrap();
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(4), "{args:?}: {e}");
            assert!(
                e.contains("standard output") && !e.contains("panicked"),
                "{args:?}: {e}"
            );
        }
    }
}

/// `--jobs` above the cores: a warning, the same results.
#[test]
fn more_jobs_than_cores_warns() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("w.toml"),
        "preset = \"paper-point-to-point\"\nset.sim.duration_s = 0.05\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6, 2.1e-6]\n",
    )
    .unwrap();
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let many = (cores + 1).min(256).to_string();
    let o = vinsect(&["sweep", "w.toml", "--out", "a", "--jobs", &many], d);
    ok(&o);
    if cores < 256 {
        assert!(stderr(&o).contains("warning: --jobs"), "{}", stderr(&o));
    }
    ok(&vinsect(
        &["sweep", "w.toml", "--out", "b", "--jobs", "1"],
        d,
    ));
    assert_eq!(read(d.join("a/sweep.csv")), read(d.join("b/sweep.csv")));
}

/// The flight condition of `wingbeat` is checked as `forces` checks it; numbers with a
/// negative exponent are values, not flags; a velocity grid and the worker threads have
/// the limits of a sweep's.
#[test]
fn conditions_grids_and_jobs_are_bounded() {
    let wb = |extra: &[&str]| {
        let mut a = vec!["wingbeat", "--theta-deg", "0", "--phi-deg", "90", "--json"];
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let args = |a: Vec<String>, code: i32, fragments: &[&str]| Case {
        files: vec![],
        args: a,
        code,
        fragments: fragments.iter().map(|s| s.to_string()).collect(),
    };
    let cmd = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    check(vec![
        args(
            wb(&["--vx", "1e308"]),
            2,
            &["--vx", "1e308", "[-1000, 1000]"],
        ),
        args(
            cmd(&[
                "wingbeat",
                "--theta-deg",
                "0",
                "--phi-deg",
                "1e308",
                "--csv",
            ]),
            2,
            &["--phi-deg", "1e308", "[0, 360]"],
        ),
        args(
            cmd(&["wingbeat", "--theta-deg", "-200", "--phi-deg", "90"]),
            2,
            &["--theta-deg", "-200"],
        ),
        args(wb(&["--vx", "-1.5e-2", "--vy", "-1E-3"]), 0, &[]),
        // A value a flag of `run` set is refused by the flag and its key.
        args(
            cmd(&["run", "--duration", "1e12", "--out", "out"]),
            2,
            &["`--duration`", "1000000000000", "`sim.duration_s`"],
        ),
        args(
            cmd(&["run", "--every-substep", "--out", "out"]),
            2,
            &["`--every-substep`", "`sim.every_substep`"],
        ),
        args(
            cmd(&[
                "forces",
                "--theta-deg",
                "-1.5e1",
                "--phi-deg",
                "90",
                "--vx",
                "-1.5e-2",
            ]),
            0,
            &[],
        ),
        args(
            cmd(&[
                "forces",
                "--theta-deg",
                "0",
                "--phi-deg",
                "90",
                "--vx",
                "--json",
            ]),
            2,
            &["--vx", "--json"],
        ),
        args(
            cmd(&[
                "envelope",
                "--out",
                "out",
                "--vx",
                "0:1:3",
                "--vy",
                "0:0:1",
                "--jobs",
                "99999999999",
            ]),
            2,
            &["--jobs", "99999999999", "1 to 256"],
        ),
        args(
            cmd(&[
                "envelope",
                "--out",
                "out",
                "--vx",
                "-1:1:10001",
                "--vy",
                "-1:1:10001",
            ]),
            2,
            &["--vx and --vy", "100020001 points", "at most 1000000"],
        ),
        sweep(
            "[[param]]\npath = \"insect.mass_kg\"\nrange = { from = nan, to = 1, steps = 3 }",
            2,
            &["insect.mass_kg", "from = NaN"],
        ),
        sweep(
            "[[param]]\npath = \"insect.mass_kg\"\nrange = { from = 1e-6, to = 2e-6, steps = 0 }",
            2,
            &["insect.mass_kg", "steps = 0"],
        ),
        scenario(
            "[wing.kinematics]\nkind = \"table\"\ntable_file = \"nope.csv\"",
            4,
            &["`wing.kinematics.table_file`", "nope.csv"],
        ),
        scenario(
            "[control]\nschedule_vx = { from = -1, to = 1, steps = 10001 }\nschedule_vy = { from = -1, to = 1, steps = 1000 }",
            2,
            &[
                "control.schedule_vx and control.schedule_vy",
                "10001000 points",
            ],
        ),
    ]);
}

/// One kind of output per folder: a command refuses a folder holding another command's
/// outputs (exit 2, naming the folder, the command and the files), and leaves them intact.
#[test]
fn one_kind_of_output_per_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&vinsect(&["run", "--out", "r", "--duration", "0.05"], d));
    ok(&vinsect(
        &[
            "wingbeat",
            "--theta-deg",
            "0",
            "--phi-deg",
            "90",
            "--out",
            "w",
        ],
        d,
    ));
    std::fs::write(
        d.join("s.toml"),
        "preset = \"paper-point-to-point\"\nset.sim.duration_s = 0.02\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]\n",
    )
    .unwrap();
    ok(&vinsect(
        &["sweep", "s.toml", "--out", "s", "--jobs", "1"],
        d,
    ));
    let before = |f: &str| read(d.join(f));
    let kept = [
        ("r/trajectory.csv", before("r/trajectory.csv")),
        ("r/summary.json", before("r/summary.json")),
        ("r/scenario.toml", before("r/scenario.toml")),
        ("w/wingbeat.csv", before("w/wingbeat.csv")),
        ("w/wingbeat.json", before("w/wingbeat.json")),
        ("s/sweep.csv", before("s/sweep.csv")),
    ];
    let wingbeat = ["wingbeat", "--theta-deg", "0", "--phi-deg", "90", "--out"];
    let grid = ["--vx", "0:0:1", "--vy", "0:0:1"];
    let refusals: Vec<(Vec<&str>, &str, &str)> = vec![
        (
            [&wingbeat[..], &["r"]].concat(),
            "vinsect run",
            "trajectory.csv",
        ),
        (
            [&wingbeat[..], &["s"]].concat(),
            "vinsect sweep",
            "sweep.csv",
        ),
        (
            vec!["run", "--out", "w", "--duration", "0.05"],
            "vinsect wingbeat",
            "wingbeat.csv",
        ),
        (
            [&["envelope", "--out", "r"][..], &grid].concat(),
            "vinsect run",
            "summary.json",
        ),
        (
            vec!["sweep", "s.toml", "--out", "r"],
            "vinsect run",
            "trajectory.csv",
        ),
        (
            vec!["run", "--out", "s", "--duration", "0.05"],
            "vinsect sweep",
            "sweep.toml",
        ),
    ];
    for (args, holder, file) in refusals {
        let o = vinsect(&args, d);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for part in ["--out", holder, file] {
            assert!(err.contains(part), "{args:?}: {part:?} not in {err}");
        }
    }
    for (f, text) in kept {
        assert_eq!(read(d.join(f)), text, "{f} changed");
    }
    // The same kind replaces its own outputs, as before.
    ok(&vinsect(&["run", "--out", "r", "--duration", "0.1"], d));
    assert!(read(d.join("r/trajectory.csv")).lines().count() > 11);
}

/// A run of one step has no duration: `vinsect plot` draws it, without time marks (its
/// marks' loop once never ended).
#[test]
fn a_run_of_one_step_is_plotted() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&vinsect(
        &["run", "--out", "one", "--duration", "0.00495"],
        d,
    ));
    assert_eq!(read(d.join("one/trajectory.csv")).lines().count(), 2);
    ok(&vinsect(&["plot", "one"], d));
    assert!(d.join("one/plots/path.svg").exists());
}
