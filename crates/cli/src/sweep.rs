//! `vinsect sweep` and `vinsect sweep-merge`: parameter sweeps flown in parallel, with a
//! progress bar, sharding over machines, and Ctrl-C / resume (issue 6, docs/sweeps.md).
//!
//! The grid, the overrides and the text of `sweep.csv` are `vinsect_scenario::sweep`'s;
//! this module runs the flights and does the I/O. Rows are kept by grid index and
//! `sweep.csv` is rewritten whole (atomically, at most every [`CHECKPOINT`]) with the rows
//! finished so far in index order, so the file is valid at any moment and the finished
//! file does not depend on the number of jobs, the shards or interruptions.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use rayon::prelude::*;
use vinsect_scenario::input::Kind;
use vinsect_scenario::output::{Columns, TrajectoryWriter};
use vinsect_scenario::sweep::{self, Base, Shard, Sweep, SweepError, SweepSpec};
use vinsect_scenario::validate::check_jobs;
use vinsect_scenario::{ConfigError, presets};

use crate::error::CliError;
use crate::output::{csv_io, errln, outln, read_text, read_text_if_present};
use vinsect_scenario::folder::{
    Busy, FolderLock, META, Outputs, remove_stale_temporaries, write_atomically,
};

/// Longest time between two rewrites of `sweep.csv` while flights finish.
const CHECKPOINT: Duration = Duration::from_millis(500);

/// The names under which a fresh sweep keeps the complete sweep it replaces (sweep.csv,
/// sweep.toml), until it completes itself: an interrupted or failed sweep destroys nothing.
const PREVIOUS: [(&str, &str); 2] = [
    ("sweep.csv", "sweep.previous.csv"),
    ("sweep.toml", "sweep.previous.toml"),
];
/// In `DIR/.vinsect/`: present while `DIR/sweep.csv` holds a complete sweep (or shard).
const COMPLETE_MARK: &str = "sweep.complete";

/// Before a fresh sweep (no `--resume`) writes its first `sweep.csv` into `out` (under the
/// folder's lock): a complete sweep there is renamed to [`PREVIOUS`]'s names. A
/// `sweep.csv` that is not complete (an interrupted attempt) is replaced, and the
/// complete one before it, already kept, stays kept. A folder written before the marks
/// existed has no mark: its `sweep.csv` is kept unless a kept one is there already.
fn keep_previous(out: &Path) -> Result<(), CliError> {
    let csv = out.join("sweep.csv");
    if !csv.exists() {
        return Ok(());
    }
    let marked = out.join(META).join(COMPLETE_MARK).exists();
    if marked || !out.join(PREVIOUS[0].1).exists() {
        for (name, kept) in PREVIOUS {
            let (from, to) = (out.join(name), out.join(kept));
            match std::fs::rename(&from, &to) {
                Ok(()) => {}
                // No sweep.toml beside it: no kept one either (never a mismatched pair).
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    let _ = std::fs::remove_file(&to);
                }
                Err(e) => return Err(CliError::io("rename", &from, e)),
            }
        }
        errln!(
            "note: the sweep in {} is kept as {} and {} until this one completes",
            out.display(),
            PREVIOUS[0].1,
            PREVIOUS[1].1
        );
    } else {
        errln!(
            "note: {} (unfinished) is replaced; the last complete sweep stays in {}",
            csv.display(),
            PREVIOUS[0].1
        );
    }
    Ok(())
}

/// Marks `out`'s `sweep.csv` complete (or not), and on completion removes the kept
/// previous sweep.
fn mark_complete(out: &Path, complete: bool) -> Result<(), CliError> {
    let mark = out.join(META).join(COMPLETE_MARK);
    if complete {
        std::fs::write(&mark, "").map_err(|e| CliError::io("write", &mark, e))?;
        for (_, kept) in PREVIOUS {
            let _ = std::fs::remove_file(out.join(kept));
        }
    } else {
        match std::fs::remove_file(&mark) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(CliError::io("remove", &mark, e));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Fly a parameter sweep: every point of the grid of a sweep file, in parallel.
///
/// Writes DIR/sweep.csv (one row per flight: index, swept values, status, metrics, error)
/// and DIR/sweep.toml (the resolved sweep). A flight that fails is a row with status
/// `error`; the exit code is 0 all the same. Ctrl-C stops after the flights in progress,
/// leaves a valid sweep.csv and prints how to resume (exit code 130). See docs/sweeps.md.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Sweep file (TOML): a base scenario and the parameters to vary (docs/sweeps.md).
    pub sweep: PathBuf,
    /// Output folder (default: runs/sweep-NAME, NAME the sweep file's name).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Flights in parallel (default: all cores; at most 256, and more than the cores only
    /// with a warning); 1 flies them one by one, with identical results.
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Fly only the I-th of N interleaved slices of the grid (grid indices with
    /// index % N == I - 1), for spreading a sweep over machines; join with `sweep-merge`.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Skip the grid points already in DIR/sweep.csv (DIR/sweep.toml must be this sweep).
    #[arg(long)]
    pub resume: bool,
    /// Also write each flight's trajectory to DIR/flights/INDEX/trajectory.csv.
    #[arg(long)]
    pub keep_trajectories: bool,
    /// Check the sweep file and every grid point, print the grid, fly nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// Join the outputs of `vinsect sweep --shard I/N` runs into one sweep.csv, identical to
/// that of an unsharded run.
#[derive(Debug, Args)]
pub struct SweepMergeArgs {
    /// The shard output folders, each with sweep.csv and sweep.toml of the same sweep.
    #[arg(required = true, value_name = "SHARD_DIR")]
    pub shards: Vec<PathBuf>,
    /// Output folder for the merged sweep.csv and sweep.toml (may be one of the shards).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write the merged file even when grid points are missing (they stay missing; a later
    /// `vinsect sweep --resume` on the merged folder flies them).
    #[arg(long)]
    pub allow_missing: bool,
}

/// Reads a sweep file and its base scenario; per-point validation is the caller's.
fn load(path: &Path, text: &str) -> Result<Sweep, CliError> {
    let at = |source| CliError::sweep_in(path, source);
    let spec = SweepSpec::parse(text).map_err(at)?;
    let base = match spec.base().map_err(at)? {
        Base::File(f) => {
            let p = path.parent().unwrap_or(Path::new("")).join(f);
            crate::commands::load_config(Some(&p))?
        }
        Base::Preset(name) => presets::load(name).map_err(|_| {
            let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.0).collect();
            CliError::config_in(
                path,
                ConfigError::invalid("preset", name, format!("one of {names:?}")),
            )
        })?,
        Base::Inline(t) => sweep::config_from_table(t)
            .map_err(|e| at(SweepError::Spec(format!("[config]: {e}"))))?,
    };
    Sweep::unchecked(&spec, &base).map_err(at)
}

/// `vinsect sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = match args.jobs {
        Some(n) => {
            let n = check_jobs("--jobs", n)?;
            if n > cores {
                errln!(
                    "warning: --jobs {n} is more than the {cores} cores of this machine: the sweep is no faster than with --jobs {cores}"
                );
            }
            n
        }
        None => cores,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|source| CliError::Threads { jobs, source })?;
    let sweep = load(&args.sweep, &read_text(&args.sweep, Kind::CONFIG)?)?;
    // Every grid point is checked before any flight; the first invalid one is reported.
    if let Some(i) = pool.install(|| {
        (0..sweep.len())
            .into_par_iter()
            .find_first(|&i| sweep.config(i).is_err())
    }) {
        let source = sweep.config(i).expect_err("found invalid");
        return Err(CliError::sweep_in(&args.sweep, source));
    }
    let shard = args.shard.unwrap_or(Shard { i: 1, n: 1 });
    let mine: Vec<usize> = (0..sweep.len()).filter(|&i| shard.contains(i)).collect();
    if args.dry_run {
        return print_grid(&args.sweep, &sweep, args.shard, mine.len());
    }

    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .sweep
            .file_stem()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("runs").join(format!("sweep-{stem}"))
    });
    let resolved = sweep.resolved_toml();
    // One sweep per folder at a time: another process writing it (a second shard given
    // the same --out, say) is refused, naming its PID.
    let _lock = FolderLock::exclusive(&out, "sweep", Busy::Refuse)?;
    Outputs::Sweep.check(&out, "--out")?;
    remove_stale_temporaries(&out);
    let mut rows = BTreeMap::new();
    if args.resume {
        rows = resumable_rows(&sweep, &resolved, &out)?;
    } else {
        keep_previous(&out)?;
    }
    mark_complete(&out, false)?;
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|i| !rows.contains_key(i))
        .collect();
    // sweep.csv first: a failure between the two renames leaves a sweep.toml that does
    // not match the rows, which --resume refuses, rather than rows of another sweep.
    write_atomically(
        &out,
        &[
            ("sweep.csv", &sweep.csv_text(&rows)),
            ("sweep.toml", &resolved),
        ],
    )?;

    // Ctrl-C (or SIGTERM, SIGHUP) once: finish the flights in progress; twice: stop now
    // (the flights in progress are dropped with the process, sweep.csv keeps every row
    // finished before).
    let stop = Arc::new(AtomicBool::new(false));
    let abort = Arc::new(AtomicBool::new(false));
    let (handler_stop, handler_abort) = (Arc::clone(&stop), Arc::clone(&abort));
    if let Err(e) = ctrlc::set_handler(move || {
        if handler_stop.swap(true, Ordering::SeqCst) {
            handler_abort.store(true, Ordering::SeqCst);
        }
    }) {
        errln!("warning: Ctrl-C will not stop the sweep cleanly: {e}");
    }

    let keep = args.keep_trajectories.then(|| out.join("flights"));
    let width = (sweep.len() - 1).to_string().len();
    let total = mine.len();
    let pb = progress_bar(total, total - todo.len(), args.shard);
    let started = Instant::now();
    let (mut flown, mut fatal) = (0usize, None);
    let (tx, rx) = mpsc::channel::<Result<(usize, String), CliError>>();
    let sweep = Arc::new(sweep);
    // The flights run on a thread of their own, not a scoped one, so that a second
    // Ctrl-C can return from here without waiting for the flights in progress.
    let workers = {
        let (sweep, todo, stop) = (Arc::clone(&sweep), todo.clone(), Arc::clone(&stop));
        std::thread::spawn(move || {
            pool.install(|| {
                todo.par_iter().for_each_with(tx, |tx, &index| {
                    if !stop.load(Ordering::SeqCst) {
                        let _ = tx.send(fly_one(&sweep, index, keep.as_deref(), width));
                    }
                });
            });
        })
    };
    {
        // The first row is written at once, then at most every CHECKPOINT, or every ten
        // times as long as a write takes (a large sweep.csv).
        let (mut last_write, mut dirty, mut announced) = (None::<Instant>, false, false);
        let mut interval = CHECKPOINT;
        let mut logger = PlainLog::new(&pb, total);
        loop {
            match rx.recv_timeout(Duration::from_millis(100)) {
                Ok(Ok((index, line))) => {
                    rows.insert(index, line);
                    (flown, dirty) = (flown + 1, true);
                    pb.inc(1);
                    logger.log(&pb);
                }
                Ok(Err(e)) => {
                    fatal.get_or_insert(e);
                    stop.store(true, Ordering::SeqCst);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if abort.load(Ordering::SeqCst) {
                break;
            }
            if stop.load(Ordering::SeqCst) && !announced && fatal.is_none() {
                note(
                    &pb,
                    "interrupted: finishing the flights in progress (Ctrl-C again to stop now)",
                );
                announced = true;
            }
            if dirty && last_write.is_none_or(|t| t.elapsed() >= interval) {
                let t = Instant::now();
                if let Err(e) = write_atomically(&out, &[("sweep.csv", &sweep.csv_text(&rows))]) {
                    fatal.get_or_insert(e.into());
                    stop.store(true, Ordering::SeqCst);
                }
                interval = CHECKPOINT.max(t.elapsed() * 10);
                (last_write, dirty) = (Some(Instant::now()), false);
            }
        }
    }
    write_atomically(&out, &[("sweep.csv", &sweep.csv_text(&rows))])?;
    if !abort.load(Ordering::SeqCst) {
        // Every sender is gone: the workers have finished.
        let _ = workers.join();
    }
    let elapsed = started.elapsed().as_secs_f64();
    let done = mine.iter().filter(|i| rows.contains_key(i)).count();
    if let Some(e) = fatal {
        pb.finish_and_clear();
        errln!(
            "the {done} flights finished are in {}",
            out.join("sweep.csv").display()
        );
        return Err(e);
    }
    let csv_path = out.join("sweep.csv");
    if done < total {
        pb.finish_and_clear();
        let mut cmd = format!(
            "vinsect sweep {} --out {} --resume",
            args.sweep.display(),
            out.display()
        );
        if let Some(s) = args.shard {
            cmd.push_str(&format!(" --shard {s}"));
        }
        if args.keep_trajectories {
            cmd.push_str(" --keep-trajectories");
        }
        errln!(
            "interrupted: {done} of {total} flights are in {}; to fly the other {}:",
            csv_path.display(),
            total - done
        );
        errln!("  {cmd}");
        return Err(CliError::Interrupted);
    }
    pb.finish_and_clear();
    mark_complete(&out, true)?;
    let failed_total = count_failed(
        &sweep,
        rows.iter()
            .filter(|(i, _)| shard.contains(**i))
            .map(|(_, l)| l),
    );
    let shard_note = args.shard.map_or(String::new(), |s| {
        format!(" (shard {s} of a grid of {})", sweep.len())
    });
    errln!(
        "{flown} flights in {elapsed:.2} s ({:.1} per second, {jobs} jobs){}",
        flown as f64 / elapsed.max(1e-9),
        if todo.len() < total {
            format!("; {} were already done", total - todo.len())
        } else {
            String::new()
        }
    );
    if failed_total > 0 {
        errln!(
            "warning: {failed_total} of {total} flights failed: their rows have status `error` and the message in `error`"
        );
    }
    outln!(
        "{total} flights{shard_note}, {} ok, {failed_total} failed: {}",
        total - failed_total,
        csv_path.display()
    )
}

/// The rows of DIR/sweep.csv to keep with `--resume`, after checking DIR/sweep.toml.
fn resumable_rows(
    sweep: &Sweep,
    resolved: &str,
    out: &Path,
) -> Result<BTreeMap<usize, String>, CliError> {
    let toml_path = out.join("sweep.toml");
    match read_text_if_present(&toml_path, Kind::CONFIG)? {
        Some(t) if t == resolved => {}
        Some(_) => {
            return Err(CliError::Input(format!(
                "{} is a different sweep: --resume continues the same sweep only (choose another --out, or drop --resume to start over)",
                toml_path.display()
            )));
        }
        None => {
            errln!(
                "note: nothing to resume in {}: flying the whole sweep",
                out.display()
            );
            return Ok(BTreeMap::new());
        }
    }
    let csv_path = out.join("sweep.csv");
    let Some(text) = read_text_if_present(&csv_path, Kind::Table)? else {
        return Ok(BTreeMap::new());
    };
    let (rows, dropped) = sweep
        .parse_csv(&text)
        .map_err(|source| CliError::sweep_in(&csv_path, source))?;
    if dropped {
        errln!(
            "note: {}: its last line was incomplete; that flight is flown again",
            csv_path.display()
        );
    }
    Ok(rows)
}

/// Flies grid point `index`: its index and `sweep.csv` line, its trajectory streamed to
/// `keep/INDEX/` if given. Only an I/O failure (writing its trajectory) is an error; a
/// panic becomes a row with an error.
fn fly_one(
    sweep: &Sweep,
    index: usize,
    keep: Option<&Path>,
    width: usize,
) -> Result<(usize, String), CliError> {
    let (config, envelope) = match vinsect_scenario::input::sweep_point(sweep, index) {
        Ok(point) => point,
        Err(e) => return Ok((index, sweep.csv_row(&sweep::failed(index, e).row))),
    };
    let outcome = match keep {
        None => sweep::fly_catching(index, &config, envelope, &mut ()),
        Some(dir) => {
            let dir = dir.join(format!("{index:0width$}"));
            let mut kept = KeptTrajectory::new(&dir, Columns::of(&config))?;
            let outcome = sweep::fly_catching(index, &config, envelope, &mut kept.writer);
            kept.finish(outcome.flight.as_ref().map(|f| f.error.is_some()))?;
            outcome
        }
    };
    Ok((index, sweep.csv_row(&outcome.row)))
}

/// A flight's trajectory streamed to `flights/INDEX/` under a temporary name, renamed to
/// `trajectory.csv` (or `trajectory.partial.csv` for a flight that failed) when complete;
/// the other name, left by an earlier sweep into the folder, is removed.
struct KeptTrajectory {
    dir: PathBuf,
    tmp: PathBuf,
    writer: TrajectoryWriter<std::io::BufWriter<std::fs::File>>,
}

impl KeptTrajectory {
    fn new(dir: &Path, columns: Columns) -> Result<Self, CliError> {
        std::fs::create_dir_all(dir).map_err(|e| CliError::io("create", dir, e))?;
        remove_stale_temporaries(dir);
        let tmp = dir.join(format!(".trajectory.csv.tmp-{}", std::process::id()));
        let file = std::fs::File::create(&tmp).map_err(|e| CliError::io("create", &tmp, e))?;
        let writer = TrajectoryWriter::with_columns(
            std::io::BufWriter::with_capacity(1 << 16, file),
            columns,
        )
        .map_err(|e| CliError::io("write", &tmp, csv_io(e)))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            tmp,
            writer,
        })
    }

    /// `failed`: whether the flight failed, `None` if it never started (nothing kept).
    fn finish(self, failed: Option<bool>) -> Result<(), CliError> {
        let Self { dir, tmp, writer } = self;
        let written = writer
            .finish()
            .map_err(csv_io)
            .and_then(|w| w.into_inner().map_err(|e| e.into_error()));
        let Some(failed) = failed else {
            let _ = std::fs::remove_file(&tmp);
            let _ = std::fs::remove_dir(&dir);
            return Ok(());
        };
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            return Err(CliError::io("write", &tmp, e));
        }
        let (name, other) = if failed {
            ("trajectory.partial.csv", "trajectory.csv")
        } else {
            ("trajectory.csv", "trajectory.partial.csv")
        };
        let target = dir.join(name);
        std::fs::rename(&tmp, &target).map_err(|e| CliError::io("replace", &target, e))?;
        match std::fs::remove_file(dir.join(other)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                Err(CliError::io("remove", &dir.join(other), e))
            }
            _ => Ok(()),
        }
    }
}

/// The number of `rows` (sweep.csv lines) with status `error`.
fn count_failed<'a>(sweep: &Sweep, rows: impl Iterator<Item = &'a String>) -> usize {
    let status = sweep.params().len() + 1;
    rows.filter(|line| {
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line.as_bytes());
        rdr.records()
            .next()
            .and_then(Result::ok)
            .is_some_and(|r| r.get(status) == Some("error"))
    })
    .count()
}

/// A line on stderr, above the progress bar if it is drawn.
fn note(pb: &ProgressBar, line: &str) {
    if pb.is_hidden() {
        errln!("{line}");
    } else {
        pb.println(line);
    }
}

fn progress_bar(total: usize, done: usize, shard: Option<Shard>) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{prefix}{elapsed_precise} [{wide_bar}] {pos}/{len} flights, {rate}, ETA {eta}",
    )
    .expect("a valid template")
    .with_key(
        "rate",
        |state: &ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.1}/s", state.per_sec());
        },
    )
    .progress_chars("=> ");
    pb.set_style(style);
    if let Some(s) = shard {
        pb.set_prefix(format!("shard {s} "));
    }
    pb.set_position(done as u64);
    pb.reset_eta();
    pb
}

/// Progress lines for logs (a batch job's stderr), where the bar is hidden: one every
/// tenth of the sweep or minute, at most one every 2 s.
struct PlainLog {
    on: bool,
    total: usize,
    started: Instant,
    last: Instant,
    last_tenth: u64,
    start_pos: u64,
}

impl PlainLog {
    fn new(pb: &ProgressBar, total: usize) -> Self {
        let on = pb.is_hidden() && !std::io::stderr().is_terminal();
        let now = Instant::now();
        Self {
            on,
            total,
            started: now,
            last: now,
            last_tenth: pb.position() * 10 / total.max(1) as u64,
            start_pos: pb.position(),
        }
    }

    fn log(&mut self, pb: &ProgressBar) {
        let pos = pb.position();
        let tenth = pos * 10 / self.total.max(1) as u64;
        let since = self.last.elapsed();
        if !self.on
            || since < Duration::from_secs(2)
            || (tenth == self.last_tenth && since < Duration::from_secs(60))
        {
            return;
        }
        (self.last_tenth, self.last) = (tenth, Instant::now());
        let rate = (pos - self.start_pos) as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        let left = (self.total as u64 - pos) as f64 / rate.max(1e-9);
        errln!(
            "sweep: {pos}/{} flights, {rate:.1} per second, about {left:.0} s left",
            self.total
        );
    }
}

fn print_grid(
    path: &Path,
    sweep: &Sweep,
    shard: Option<Shard>,
    mine: usize,
) -> Result<(), CliError> {
    let shard = shard.map_or(String::new(), |s| format!(", {mine} in shard {s}"));
    outln!(
        "{}: {} grid points{shard}, every one valid",
        path.display(),
        sweep.len()
    )?;
    for p in sweep.params() {
        let vals: Vec<String> = p.values.iter().map(sweep::format_value).collect();
        let shown = if vals.len() <= 6 {
            vals.join("; ")
        } else {
            format!("{}; {}; ...; {}", vals[0], vals[1], vals[vals.len() - 1])
        };
        outln!("  {} ({} values): {shown}", p.path, vals.len())?;
    }
    Ok(())
}

/// `vinsect sweep-merge`.
pub fn sweep_merge(args: &SweepMergeArgs) -> Result<(), CliError> {
    // The output folder is written by this process alone, and no shard is being written
    // while it is read. An existing output folder (perhaps one of the shards) is locked
    // before anything is read; a new one only once the shards are checked, so that a
    // failed merge creates nothing.
    Outputs::Sweep.check(&args.out, "--out")?;
    let out_dir = args.out.canonicalize().ok();
    let mut out_lock = match out_dir {
        Some(_) => Some(FolderLock::exclusive(
            &args.out,
            "sweep-merge",
            Busy::Refuse,
        )?),
        None => None,
    };
    let mut _shard_locks = Vec::new();
    for dir in &args.shards {
        if out_dir.is_none() || dir.canonicalize().ok() != out_dir {
            _shard_locks.push(FolderLock::shared(dir)?);
        }
    }
    let first_toml = args.shards[0].join("sweep.toml");
    let resolved = read_text(&first_toml, Kind::CONFIG)?;
    let sweep = load(&first_toml, &resolved)?;
    let mut rows = BTreeMap::new();
    for dir in &args.shards {
        let toml_path = dir.join("sweep.toml");
        if read_text(&toml_path, Kind::CONFIG)? != resolved {
            return Err(CliError::Input(format!(
                "{} is a different sweep from {}: merge shards of one sweep only",
                toml_path.display(),
                first_toml.display()
            )));
        }
        let csv_path = dir.join("sweep.csv");
        let in_csv = |source| CliError::sweep_in(&csv_path, source);
        let (shard_rows, dropped) = sweep
            .parse_csv(&read_text(&csv_path, Kind::Table)?)
            .map_err(in_csv)?;
        if dropped {
            errln!(
                "note: {}: its last line was incomplete and is left out",
                csv_path.display()
            );
        }
        for (index, line) in shard_rows {
            if let Some(old) = rows.insert(index, line)
                && old != rows[&index]
            {
                return Err(in_csv(SweepError::Csv(format!(
                    "grid point {index} differs from the same point in an earlier shard"
                ))));
            }
        }
    }
    let missing: Vec<usize> = (0..sweep.len()).filter(|i| !rows.contains_key(i)).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        let msg = format!(
            "{} of {} grid points are in none of the shards (indices {}{})",
            missing.len(),
            sweep.len(),
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        );
        if !args.allow_missing {
            return Err(CliError::Input(format!(
                "{msg}: fly the missing shards (or pass --allow-missing)"
            )));
        }
        errln!("warning: {msg}");
    }
    if out_lock.is_none() {
        out_lock = Some(FolderLock::exclusive(
            &args.out,
            "sweep-merge",
            Busy::Refuse,
        )?);
    }
    remove_stale_temporaries(&args.out);
    write_atomically(
        &args.out,
        &[
            ("sweep.csv", &sweep.csv_text(&rows)),
            ("sweep.toml", &resolved),
        ],
    )?;
    mark_complete(&args.out, missing.is_empty())?;
    drop(out_lock);
    let failed = count_failed(&sweep, rows.values());
    outln!(
        "{} flights from {} shards, {} ok, {failed} failed: {}",
        rows.len(),
        args.shards.len(),
        rows.len() - failed,
        args.out.join("sweep.csv").display()
    )
}

#[cfg(test)]
mod tests {
    /// The sweep writer and the sweep plotter name the metric columns alike (the two
    /// crates do not depend on each other, so the binary checks it).
    #[test]
    fn sweep_metrics_are_the_ones_the_plotter_knows() {
        let written: Vec<&str> = vinsect_scenario::sweep::METRICS
            .into_iter()
            .chain(vinsect_scenario::sweep::DISTURBANCE_METRICS)
            .collect();
        assert_eq!(written, vinsect_plot::KNOWN_METRICS);
    }
}
