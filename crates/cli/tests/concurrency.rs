//! Processes sharing an output folder: concurrent runs publish whole sets in turn, a
//! reader never sees a mix, a second sweep on a folder is refused with the holder's PID,
//! a run killed by SIGKILL leaves the earlier outputs intact, and stale partial outputs
//! never sit beside later good ones.

#![cfg(unix)]

mod common;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::{HEADER, command, ok, read, stderr, vinsect};

/// A run folder's three files, read together: (trajectory rows, summary steps, summary
/// duration, scenario.toml duration); `None` if a file is missing.
fn snapshot(dir: &Path) -> Option<(usize, u64, f64, f64)> {
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).ok()?;
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let scenario = std::fs::read_to_string(dir.join("scenario.toml")).ok()?;
    let s: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let t: toml::Table = toml::from_str(&scenario).unwrap();
    assert_eq!(csv.lines().next(), Some(HEADER));
    Some((
        csv.lines().count() - 1,
        s["steps"].as_u64().unwrap(),
        s["duration_s"].as_f64().unwrap(),
        t["sim"]["duration_s"].as_float().unwrap(),
    ))
}

/// Whether a snapshot is of one run: its trajectory has its summary's steps, its
/// scenario its summary's duration.
fn consistent((rows, steps, d_summary, d_scenario): (usize, u64, f64, f64)) -> bool {
    rows as u64 == steps && d_summary == d_scenario
}

/// Reads the folder as a cooperating reader does: under a shared lock on
/// `DIR/.vinsect/lock` (no writer publishes meanwhile).
fn locked_snapshot(dir: &Path) -> Option<(usize, u64, f64, f64)> {
    let lock = File::open(dir.join(".vinsect/lock")).ok()?;
    lock.lock_shared().unwrap();
    let s = snapshot(dir);
    lock.unlock().unwrap();
    s
}

/// Reads the folder through the set its link shows at one moment (no lock): the three
/// files of one set, or `None` if the set was cleaned up under the reader's feet.
fn linked_snapshot(dir: &Path) -> Option<(usize, u64, f64, f64)> {
    let set = std::fs::read_link(dir.join(".vinsect/current")).ok()?;
    snapshot(&dir.join(".vinsect").join(set))
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp") || n.contains(".link-") || n.contains(".next-"))
        .collect()
}

fn sets(dir: &Path) -> usize {
    std::fs::read_dir(dir.join(".vinsect/sets")).map_or(0, |r| r.count())
}

/// Eight runs of different durations into one folder at once, three times, while
/// readers look: every run succeeds, every snapshot a reader takes and the final set
/// are one run's files, and one set remains.
#[test]
fn concurrent_runs_into_one_folder_publish_whole_sets() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("shared");
    let done = AtomicBool::new(false);
    let seen = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for reader in [locked_snapshot, linked_snapshot] {
            let (out, done, seen) = (&out, &done, &seen);
            scope.spawn(move || {
                while !done.load(Ordering::SeqCst) {
                    if let Some(s) = reader(out) {
                        assert!(consistent(s), "a reader saw a mix: {s:?}");
                        seen.fetch_add(1, Ordering::SeqCst);
                    }
                    std::thread::sleep(Duration::from_millis(3));
                }
            });
        }
        for round in 0..3 {
            let children: Vec<_> = (0..8)
                .map(|k| {
                    let duration = format!("{:.2}", 0.1 + 0.05 * (k + 8 * round) as f64);
                    command(&["run", "--out", "shared", "--duration", &duration], d)
                        .stdout(Stdio::null())
                        .stderr(Stdio::piped())
                        .spawn()
                        .unwrap()
                })
                .collect();
            for c in children {
                ok(&c.wait_with_output().unwrap());
            }
            let last = snapshot(&out).expect("a complete set");
            assert!(consistent(last), "{last:?}");
            assert_eq!(sets(&out), 1, "one set remains");
            assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
        }
        done.store(true, Ordering::SeqCst);
    });
    assert!(
        seen.load(Ordering::SeqCst) > 0,
        "the readers saw the folder"
    );
    // The names are links into the shown set.
    assert_eq!(
        std::fs::read_link(out.join("summary.json")).unwrap(),
        Path::new(".vinsect/current/summary.json")
    );
}

/// A diverged flight keeps the last complete outputs beside its partial ones; the next
/// complete run removes the partial ones.
#[test]
fn partial_outputs_never_sit_beside_later_good_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&vinsect(&["run", "--out", "o", "--duration", "0.3"], d));
    let before = std::fs::read(d.join("o/trajectory.csv")).unwrap();
    std::fs::write(
        d.join("div.toml"),
        "[sim]\ndt_s = 0.5\nduration_s = 100\nintegrator = \"semi-implicit-euler\"\n[control]\nq_diag = [1e8, 1.0, 1e8, 1.0]\n",
    )
    .unwrap();
    let o = vinsect(&["run", "div.toml", "--out", "o"], d);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(d.join("o/trajectory.partial.csv").exists());
    assert!(d.join("o/summary.partial.json").exists());
    assert_eq!(std::fs::read(d.join("o/trajectory.csv")).unwrap(), before);
    assert!(consistent(snapshot(&d.join("o")).unwrap()));
    ok(&vinsect(&["run", "--out", "o", "--duration", "0.4"], d));
    for name in ["trajectory.partial.csv", "summary.partial.json"] {
        assert!(
            std::fs::symlink_metadata(d.join("o").join(name)).is_err(),
            "{name} is still there"
        );
    }
    let s = snapshot(&d.join("o")).unwrap();
    assert!(consistent(s) && s.0 == 80, "{s:?}");
    assert_eq!(sets(&d.join("o")), 1);
    // Outputs of an earlier version (plain files) are replaced as a set too.
    let legacy = d.join("legacy");
    std::fs::create_dir(&legacy).unwrap();
    for name in [
        "trajectory.csv",
        "summary.json",
        "scenario.toml",
        "trajectory.partial.csv",
    ] {
        std::fs::write(legacy.join(name), "old").unwrap();
    }
    ok(&vinsect(
        &["run", "--out", "legacy", "--duration", "0.2"],
        d,
    ));
    assert!(consistent(snapshot(&legacy).unwrap()));
    assert!(!legacy.join("trajectory.partial.csv").exists());
}

/// A folder where one of a run's names goes (here `summary.partial.json`, which a complete
/// run removes) makes the run fail with exit code 4 before its set is shown: the earlier
/// run's files are all still those shown, and the failed set is gone.
#[test]
fn a_folder_in_the_way_fails_the_run_before_the_switch() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&vinsect(&["run", "--out", "o", "--duration", "0.3"], d));
    let before = snapshot(&d.join("o")).unwrap();
    let current = std::fs::read_link(d.join("o/.vinsect/current")).unwrap();
    std::fs::create_dir(d.join("o/summary.partial.json")).unwrap();
    let o = vinsect(&["run", "--out", "o", "--duration", "0.4"], d);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("summary.partial.json: it is a folder"),
        "{}",
        stderr(&o)
    );
    assert_eq!(snapshot(&d.join("o")), Some(before));
    assert_eq!(
        std::fs::read_link(d.join("o/.vinsect/current")).unwrap(),
        current
    );
    assert_eq!(sets(&d.join("o")), 1);
    assert!(leftovers(&d.join("o")).is_empty());
    // A plain file of an earlier version where the folder stands is kept as well.
    let plain = d.join("plain");
    std::fs::create_dir_all(plain.join("summary.json")).unwrap();
    std::fs::write(plain.join("trajectory.csv"), "old").unwrap();
    let o = vinsect(&["run", "--out", "plain", "--duration", "0.1"], d);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(plain.join("trajectory.csv")).unwrap(),
        "old"
    );
}

/// A run killed by SIGKILL while it flies leaves the earlier outputs as they were; the
/// next run cleans up what it left.
#[test]
fn sigkill_during_a_run_leaves_earlier_outputs_intact() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&vinsect(&["run", "--out", "k", "--duration", "0.5"], d));
    let files = ["trajectory.csv", "summary.json", "scenario.toml"];
    let before: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(d.join("k").join(f)).unwrap())
        .collect();
    // A long flight with the slow kernel, killed once its trajectory is being written.
    std::fs::write(
        d.join("long.toml"),
        "[aero]\nkernel = \"scalar\"\nn_span = 40\n[sim]\nduration_s = 2000\n",
    )
    .unwrap();
    let mut child = command(&["run", "long.toml", "--out", "k"], d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let growing = || -> bool {
        std::fs::read_dir(d.join("k/.vinsect/sets"))
            .into_iter()
            .flatten()
            .flatten()
            .any(|set| {
                std::fs::metadata(set.path().join("trajectory.csv"))
                    .is_ok_and(|m| m.len() > HEADER.len() as u64 + 1000)
                    && std::fs::metadata(set.path().join("summary.json")).is_err()
            })
    };
    while !growing() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the run never started"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success());
    for (f, b) in files.iter().zip(&before) {
        assert_eq!(
            &std::fs::read(d.join("k").join(f)).unwrap(),
            b,
            "{f} changed"
        );
    }
    assert_eq!(sets(&d.join("k")), 2, "the killed run's set is left");
    ok(&vinsect(&["run", "--out", "k", "--duration", "0.2"], d));
    assert_eq!(sets(&d.join("k")), 1, "and cleaned up by the next run");
    assert!(consistent(snapshot(&d.join("k")).unwrap()));
}

/// A sweep that takes minutes (400 flights with the slow kernel): it is always stopped.
fn long_sweep(d: &Path) -> PathBuf {
    let file = d.join("long.toml");
    std::fs::write(
        &file,
        "preset = \"paper-point-to-point\"\nset.sim.duration_s = 1.0\nset.aero.kernel = \"scalar\"\n\
         [[param]]\npath = \"insect.mass_kg\"\nrange = { from = 1.5e-6, to = 2.5e-6, steps = 400 }\n",
    )
    .unwrap();
    file
}

fn read_rows(csv: &Path) -> usize {
    std::fs::read_to_string(csv).map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Starts the long sweep into `d/s` and waits for its first row.
fn start_long_sweep(d: &Path) -> std::process::Child {
    long_sweep(d);
    let child = command(&["sweep", "long.toml", "--out", "s", "--jobs", "1"], d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while read_rows(&d.join("s/sweep.csv")) < 1 {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no row written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// Two sweeps on one folder: the second is refused with the first's PID while the first
/// runs, and it touches nothing; a merge into or from the folder is refused too.
#[test]
fn a_second_sweep_on_a_folder_is_refused_with_the_holders_pid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut first = start_long_sweep(d);
    let pid = first.id().to_string();
    for args in [
        &["sweep", "long.toml", "--out", "s", "--shard", "2/2"][..],
        &["sweep", "long.toml", "--out", "s", "--resume"],
        &["sweep-merge", "--out", "s", "s"],
        &["sweep-merge", "--out", "m", "s"],
    ] {
        let o = vinsect(args, d);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(4), "{args:?}: {e}");
        assert!(
            e.contains("in use") && e.contains(&format!("PID {pid} (sweep)")),
            "{args:?}: {e}"
        );
    }
    assert!(!d.join("m").exists());
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first sweep still runs"
    );
    // The first sweep is not disturbed: stopped, it leaves whole rows in index order.
    let _ = std::process::Command::new("kill")
        .args(["-INT", &pid])
        .status();
    let status = first.wait().unwrap();
    assert!(matches!(status.code(), Some(130) | Some(0)), "{status:?}");
    let text = read(d.join("s/sweep.csv"));
    assert!(text.ends_with('\n') && read_rows(&d.join("s/sweep.csv")) >= 1);
}

/// A sweep killed by SIGKILL releases its folder: the next process takes it at once.
#[test]
fn a_killed_sweep_releases_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut first = start_long_sweep(d);
    first.kill().unwrap();
    let _ = first.wait();
    let text = read(d.join("s/sweep.csv"));
    assert!(text.ends_with('\n'));
    // A merge needs the folder unlocked by writers: it is.
    let o = vinsect(&["sweep-merge", "--out", "m", "s", "--allow-missing"], d);
    ok(&o);
    assert_eq!(read(d.join("m/sweep.csv")), text);
}

/// Runs serialise: a run into a folder another process holds waits for it, saying so,
/// and then publishes its set.
#[test]
fn a_run_waits_for_the_folders_lock() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("w/.vinsect")).unwrap();
    let mut lock = File::create(d.join("w/.vinsect/lock")).unwrap();
    lock.lock().unwrap();
    writeln!(lock, "4242 test").unwrap();
    let child = command(&["run", "--out", "w", "--duration", "0.2"], d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert!(!d.join("w/summary.json").exists(), "it did not wait");
    lock.unlock().unwrap();
    let o = child.wait_with_output().unwrap();
    ok(&o);
    assert!(
        stderr(&o).contains("waiting for PID 4242 (test)"),
        "{}",
        stderr(&o)
    );
    assert!(consistent(snapshot(&d.join("w")).unwrap()));
}
