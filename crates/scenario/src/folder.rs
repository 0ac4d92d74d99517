//! Output folders shared by processes: a lock per folder, and a run's files published as
//! one set. `vinsect` and the Python package write their output folders through here, so
//! a folder is the same whichever wrote it.
//!
//! **The lock.** Every writer of an output folder (a run publishing its files, a sweep for
//! its whole duration, `sweep-merge`) holds an exclusive advisory lock (`flock`, through
//! std's `File::lock`) on `DIR/.vinsect/lock`, and writes its PID and command into it. The
//! kernel releases the lock when the process ends, even by SIGKILL, so a stale lock
//! cannot block a folder. A sweep refuses a folder another process holds, naming its PID;
//! a run waits (up to [`RUN_LOCK_WAIT`]) because a run holds the lock for milliseconds.
//!
//! **The set.** A run writes its files, streaming the trajectory, into a fresh folder
//! `DIR/.vinsect/sets/<id>/` that nobody reads. When they are complete, it switches the
//! symbolic link `DIR/.vinsect/current` to that folder with one `rename` (atomic), while
//! holding the lock. The names readers use, `DIR/trajectory.csv`, `DIR/summary.json`,
//! `DIR/scenario.toml` (and the `.partial.` names of a diverged flight), are symbolic links
//! to `.vinsect/current/<name>`: at every moment they all show the same run, the old one
//! or the new one, never a mix. Every file of a set is on disk (fsynced, and the set's
//! folder too) before the switch; [`WriteBehind`] puts a streamed file's data on disk as it
//! grows, so that the fsync before the switch has little left. A run killed before the
//! switch leaves the old set as it was; its unfinished folder is removed by the next run.
//! A diverged flight's set holds its partial files beside (hard links to) the last
//! complete run's files, so a failed run destroys nothing; a complete run's set has no
//! partial files, so stale partial outputs never sit beside later good ones. A program
//! that reads several of the files while another run may replace them can hold a shared
//! lock on `DIR/.vinsect/lock` (`flock -s`) meanwhile.

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Why an output folder could not be used or written.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// The folder holds the outputs of another kind (the CLI's exit code 2): writing
    /// there would replace or hide them.
    #[error("{0}")]
    OtherKind(String),
    /// Another process is writing the folder (it holds its lock).
    #[error(
        "{} is in use: {holder} is writing it (wait for it to finish, or choose another folder)",
        dir.display()
    )]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// Who holds it, in words ("PID 123 (sweep)").
        holder: String,
    },
    /// An input/output failure on `path`.
    #[error("cannot {what} {}: {source}", path.display())]
    Io {
        /// What was being done ("create", "write", ...).
        what: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The system's error.
        #[source]
        source: io::Error,
    },
}

impl FolderError {
    fn io(what: &'static str, path: &Path, source: io::Error) -> Self {
        Self::Io {
            what,
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A note on standard error (a failure to write it changes nothing).
macro_rules! note {
    ($($arg:tt)*) => {{
        let _ = writeln!(io::stderr(), $($arg)*);
    }};
}

/// The folder of vinsect's bookkeeping inside an output folder.
pub const META: &str = ".vinsect";
/// The lock file, inside [`META`].
const LOCK: &str = "lock";
/// The folder of output sets, inside [`META`].
const SETS: &str = "sets";
/// The link to the published set, inside [`META`].
const CURRENT: &str = "current";
/// The file a set's writer holds locked while it writes the set.
const WRITER: &str = ".writer.lock";

/// The files of a complete run.
pub const COMPLETE: [&str; 4] = [
    "trajectory.csv",
    "summary.json",
    "scenario.toml",
    // Only with `--every-substep` (resolved mode, docs/model.md §9.2).
    "trajectory_substeps.csv",
];
/// The files of a diverged flight.
pub const PARTIAL: [&str; 3] = [
    "trajectory.partial.csv",
    "summary.partial.json",
    "trajectory_substeps.partial.csv",
];

/// The files of a wing-beat trace (`vinsect wingbeat --out`; the resampled one only with
/// `--samples`).
pub const WINGBEAT: [&str; 3] = ["wingbeat.csv", "wingbeat.json", "wingbeat_resampled.csv"];

/// What an output folder holds: one kind of output per folder, so that no command's
/// outputs replace or dangle another's (a run's set switch would hide a wing-beat trace's
/// files, an envelope's `scenario.toml` would replace a run's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outputs {
    /// `vinsect run`: [`COMPLETE`] and [`PARTIAL`].
    Run,
    /// `vinsect wingbeat --out`: [`WINGBEAT`].
    WingBeat,
    /// `vinsect envelope`: `envelope.csv` (and its `scenario.toml`, figures).
    Envelope,
    /// `vinsect sweep`, `vinsect sweep-merge`: `sweep.csv`, `sweep.toml`.
    Sweep,
}

impl Outputs {
    const ALL: [Self; 4] = [Self::Run, Self::WingBeat, Self::Envelope, Self::Sweep];

    /// The command that writes this kind.
    fn command(self) -> &'static str {
        match self {
            Self::Run => "vinsect run",
            Self::WingBeat => "vinsect wingbeat",
            Self::Envelope => "vinsect envelope",
            Self::Sweep => "vinsect sweep",
        }
    }

    /// The files that show a folder holds this kind (`scenario.toml`, written by a run and
    /// an envelope alike, is none of them).
    fn files(self) -> &'static [&'static str] {
        match self {
            Self::Run => &[
                "trajectory.csv",
                "summary.json",
                "trajectory_substeps.csv",
                "trajectory.partial.csv",
                "summary.partial.json",
                "trajectory_substeps.partial.csv",
            ],
            Self::WingBeat => &WINGBEAT,
            Self::Envelope => &["envelope.csv"],
            Self::Sweep => &["sweep.csv", "sweep.toml"],
        }
    }

    /// Refuses output folder `out` (given as `flag`) when it holds outputs of another
    /// kind (exit code 2): writing there would replace or hide them. A missing or empty
    /// folder, or one of this kind, is accepted.
    pub fn check(self, out: &Path, flag: &str) -> Result<(), FolderError> {
        for other in Self::ALL.into_iter().filter(|&k| k != self) {
            // Through the links: a dangling link of ours shows nothing.
            let held: Vec<&str> = other
                .files()
                .iter()
                .copied()
                .filter(|f| out.join(f).exists())
                .collect();
            if !held.is_empty() {
                return Err(FolderError::OtherKind(format!(
                    "invalid value for {flag}: {} holds the outputs of `{}` ({}); `{}` would replace or hide them (accepted: a new or empty folder, or one written by `{}`)",
                    out.display(),
                    other.command(),
                    held.join(", "),
                    self.command(),
                    self.command(),
                )));
            }
        }
        Ok(())
    }
}

/// Longest wait of a run for another process's lock on its output folder.
pub const RUN_LOCK_WAIT: Duration = Duration::from_secs(60);

/// An exclusive (or shared) lock on an output folder, released when dropped.
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
}

/// How to take a lock another process holds.
#[derive(Debug, Clone, Copy)]
pub enum Busy {
    /// Refuse at once, naming the holder.
    Refuse,
    /// Wait up to this long (saying so on stderr), then refuse.
    Wait(Duration),
}

impl FolderLock {
    /// Locks `dir` (created if missing) exclusively for `what` (e.g. "sweep"), writing this
    /// process's PID and `what` into the lock file for others to read.
    pub fn exclusive(dir: &Path, what: &str, busy: Busy) -> Result<Self, FolderError> {
        let mut file = open_lock_file(dir, true)?.expect("created");
        acquire(&file, dir, busy, false)?;
        let holder = format!("{} {what}\n", std::process::id());
        // The holder's note is for messages only: failing to write it changes nothing.
        // Written over the old note, then cut to its length: the same length (a run's
        // note at publishing is the one it wrote at staging) changes no block of the file,
        // where truncating to zero first made the file system free and allocate one.
        let _ = file
            .rewind()
            .and_then(|()| file.write_all(holder.as_bytes()))
            .and_then(|()| file.set_len(holder.len() as u64));
        Ok(Self { _file: file })
    }

    /// Locks `dir` shared (for reading it while no writer is at work), refusing if a
    /// writer holds it; `None` if `dir` has no lock file (nothing vinsect wrote holds it).
    pub fn shared(dir: &Path) -> Result<Option<Self>, FolderError> {
        let Some(file) = open_lock_file(dir, false)? else {
            return Ok(None);
        };
        acquire(&file, dir, Busy::Refuse, true)?;
        Ok(Some(Self { _file: file }))
    }
}

fn lock_path(dir: &Path) -> PathBuf {
    dir.join(META).join(LOCK)
}

fn open_lock_file(dir: &Path, create: bool) -> Result<Option<File>, FolderError> {
    let meta = dir.join(META);
    if create {
        fs::create_dir_all(&meta)
            .map_err(|e| FolderError::io("create the output folder", &meta, e))?;
    }
    let path = lock_path(dir);
    match OpenOptions::new()
        .read(true)
        .write(true)
        .create(create)
        .truncate(false)
        .open(&path)
    {
        Ok(f) => Ok(Some(f)),
        Err(e) if !create && e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(FolderError::io("open the lock file", &path, e)),
    }
}

/// Who holds the lock of `dir`, in words ("PID 123 (sweep)").
fn holder(dir: &Path) -> String {
    let mut text = String::new();
    let _ = File::open(lock_path(dir)).and_then(|mut f| f.read_to_string(&mut text));
    let mut parts = text.split_whitespace();
    match (
        parts.next().and_then(|p| p.parse::<u32>().ok()),
        parts.next(),
    ) {
        (Some(pid), Some(what)) => format!("PID {pid} ({what})"),
        (Some(pid), None) => format!("PID {pid}"),
        _ => "another vinsect process".into(),
    }
}

fn acquire(file: &File, dir: &Path, busy: Busy, shared: bool) -> Result<(), FolderError> {
    let try_once = || {
        if shared {
            file.try_lock_shared()
        } else {
            file.try_lock()
        }
    };
    let started = Instant::now();
    let mut said = false;
    loop {
        match try_once() {
            Ok(()) => return Ok(()),
            Err(TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => {
                note!(
                    "warning: {} cannot be locked on this file system: concurrent vinsect processes writing it are not kept apart",
                    dir.display()
                );
                return Ok(());
            }
            Err(TryLockError::Error(e)) => {
                return Err(FolderError::io("lock", &lock_path(dir), e));
            }
            Err(TryLockError::WouldBlock) => {
                let refuse = match busy {
                    Busy::Refuse => true,
                    Busy::Wait(limit) => started.elapsed() >= limit,
                };
                if refuse {
                    return Err(FolderError::Busy {
                        dir: dir.to_path_buf(),
                        holder: holder(dir),
                    });
                }
                if !said {
                    note!(
                        "note: waiting for {}, which is writing {}",
                        holder(dir),
                        dir.display()
                    );
                    said = true;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
    }
}

/// Which files a set holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetKind {
    /// A complete run: [`COMPLETE`].
    Complete,
    /// A diverged flight: [`PARTIAL`], beside the last complete run's files.
    Partial,
    /// A wing-beat trace: [`WINGBEAT`].
    WingBeat,
}

/// A run's output set being written: a fresh folder in `DIR/.vinsect/sets/` that no
/// reader sees until [`Staging::publish`]. Dropped unpublished, it is removed.
#[derive(Debug)]
pub struct Staging {
    out: PathBuf,
    /// How the caller names the output folder in messages (`--out`, `dir`).
    flag: &'static str,
    path: PathBuf,
    name: String,
    published: bool,
    _writer: File,
}

static SERIAL: AtomicU64 = AtomicU64::new(0);

impl Staging {
    /// A fresh set in output folder `out` (created if missing), named `flag` (the CLI's
    /// `--out`, Python's `dir`) in the message of [`Staging::publish`]'s check of the
    /// folder's kind.
    pub fn new(out: &Path, flag: &'static str) -> Result<Self, FolderError> {
        // Created under the folder's lock, so that another run's clean-up (also under the
        // lock) never sees it before its writer holds it.
        let _lock = FolderLock::exclusive(out, "run", Busy::Wait(RUN_LOCK_WAIT))?;
        let sets = out.join(META).join(SETS);
        fs::create_dir_all(&sets).map_err(|e| FolderError::io("create", &sets, e))?;
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let name = format!(
            "{nanos}-{}-{}",
            std::process::id(),
            SERIAL.fetch_add(1, Ordering::Relaxed)
        );
        let path = sets.join(&name);
        fs::create_dir(&path).map_err(|e| FolderError::io("create", &path, e))?;
        let writer_path = path.join(WRITER);
        let writer =
            File::create(&writer_path).map_err(|e| FolderError::io("create", &writer_path, e))?;
        // Marks the set as being written for the clean-up of other runs; where locks are
        // not supported, the clean-up spares sets with this file younger than a day.
        let _ = writer.try_lock();
        Ok(Self {
            out: out.to_path_buf(),
            flag,
            path,
            name,
            published: false,
            _writer: writer,
        })
    }

    /// The path of file `name` of the set.
    pub fn path(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Creates file `name` of the set.
    pub fn create(&self, name: &str) -> Result<File, FolderError> {
        let p = self.path(name);
        File::create(&p).map_err(|e| FolderError::io("create", &p, e))
    }

    /// Writes file `name` of the set (to disk: fsynced).
    pub fn write(&self, name: &str, text: &str) -> Result<(), FolderError> {
        write_synced(&self.path(name), text)
    }

    /// Removes file `name` of the set, if it is there.
    pub fn remove(&self, name: &str) -> Result<(), FolderError> {
        match fs::remove_file(self.path(name)) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => {
                Err(FolderError::io("remove", &self.path(name), e))
            }
            _ => Ok(()),
        }
    }

    /// Renames file `from` of the set to `to`.
    pub fn rename(&self, from: &str, to: &str) -> Result<(), FolderError> {
        fs::rename(self.path(from), self.path(to))
            .map_err(|e| FolderError::io("rename", &self.path(from), e))
    }

    /// Makes the set the one the output folder shows, as a whole: see the module's doc.
    pub fn publish(mut self, kind: SetKind) -> Result<(), FolderError> {
        let _lock = FolderLock::exclusive(&self.out, "run", Busy::Wait(RUN_LOCK_WAIT))?;
        // Checked again under the lock: another kind of output may have arrived meanwhile.
        match kind {
            SetKind::Complete | SetKind::Partial => Outputs::Run,
            SetKind::WingBeat => Outputs::WingBeat,
        }
        .check(&self.out, self.flag)?;
        let meta = self.out.join(META);
        let current = meta.join(CURRENT);
        let io = |what: &'static str, p: &Path| {
            let p = p.to_path_buf();
            move |e| FolderError::io(what, &p, e)
        };
        let shown: Vec<&str> = if kind == SetKind::WingBeat {
            WINGBEAT.to_vec()
        } else {
            COMPLETE.iter().chain(&PARTIAL).copied().collect()
        };
        // A folder where one of the shown names goes cannot be replaced: found before the
        // switch, so that the failure leaves the folder as it was (after it, the names
        // already linked would show the new set and the rest the old one).
        for name in &shown {
            let visible = self.out.join(name);
            let touched = kind != SetKind::Partial || self.path(name).exists();
            if touched && fs::symlink_metadata(&visible).is_ok_and(|m| m.is_dir()) {
                return Err(io("replace", &visible)(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "it is a folder",
                )));
            }
        }
        if kind == SetKind::Partial {
            // The last complete run's files stay visible beside the partial ones.
            for name in COMPLETE {
                let old = current.join(name);
                if old.is_file() {
                    let new = self.path(name);
                    fs::hard_link(&old, &new)
                        .or_else(|_| fs::copy(&old, &new).map(|_| ()))
                        .map_err(io("keep", &old))?;
                }
            }
        }
        let _ = fs::remove_file(self.path.join(WRITER));
        if let Ok(d) = File::open(&self.path) {
            let _ = d.sync_all();
        }
        let target = Path::new(SETS).join(&self.name);
        let next = meta.join(format!("{CURRENT}.next-{}", std::process::id()));
        let _ = fs::remove_file(&next);
        match symlink(&target, &next) {
            Ok(()) => {
                // The switch: one rename replaces the link, and with it the whole set.
                fs::rename(&next, &current).map_err(io("replace", &current))?;
                self.published = true;
                for name in shown {
                    let visible = self.out.join(name);
                    let in_set = self.path(name).exists();
                    if in_set {
                        let link = Path::new(META).join(CURRENT).join(name);
                        ensure_link(&self.out, name, &link).map_err(io("link", &visible))?;
                    } else if kind != SetKind::Partial || is_symlink(&visible) {
                        // Absent from the shown set (a dangling link reads as absent):
                        // stale partial files go, and so do links of ours.
                        match fs::remove_file(&visible) {
                            Err(e) if e.kind() != io::ErrorKind::NotFound => {
                                return Err(io("remove", &visible)(e));
                            }
                            _ => {}
                        }
                    }
                }
            }
            // No symbolic links here: replace the files one by one (under the lock).
            Err(e) if e.kind() == io::ErrorKind::Unsupported => {
                let names: &[&str] = match kind {
                    SetKind::Complete => &COMPLETE,
                    SetKind::Partial => &PARTIAL,
                    SetKind::WingBeat => &WINGBEAT,
                };
                for name in names {
                    let visible = self.out.join(name);
                    if !self.path(name).exists() {
                        // A file the set may lack (the substeps): none is shown.
                        let _ = fs::remove_file(&visible);
                        continue;
                    }
                    fs::rename(self.path(name), &visible).map_err(io("replace", &visible))?;
                }
                if kind == SetKind::Complete {
                    for name in PARTIAL {
                        let _ = fs::remove_file(self.out.join(name));
                    }
                }
            }
            Err(e) => return Err(io("link", &next)(e)),
        }
        self.clean_up();
        Ok(())
    }

    /// Removes every set but the shown one and those still being written.
    fn clean_up(&self) {
        let sets = self.out.join(META).join(SETS);
        let shown = fs::read_link(self.out.join(META).join(CURRENT))
            .ok()
            .and_then(|t| t.file_name().map(|n| n.to_string_lossy().into_owned()));
        let Ok(entries) = fs::read_dir(&sets) else {
            return;
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if Some(&name) == shown.as_ref() {
                continue;
            }
            if being_written(&entry.path().join(WRITER)) {
                continue;
            }
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.published {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

/// The least a [`WriteBehind`] file puts on disk at once (B).
const WRITE_BEHIND_MIN: u64 = 1 << 16;

/// A set's file put on disk while it is written (write-behind): once the bytes written
/// since the last sync reach a quarter of those already synced (and at least 64 KiB), the
/// writing thread syncs the file's data (`fdatasync`). A file of n bytes costs about
/// log(n / 64 KiB) / log 1.25 syncs on the thread that writes it (a run's CSV writer,
/// beside the flight), and the fsync before publishing (which waits for the disk on the
/// run's way out) has at most about a fifth of the file left to write.
#[derive(Debug)]
pub struct WriteBehind {
    file: File,
    synced: u64,
    pending: u64,
    syncs: u32,
}

impl WriteBehind {
    /// Writes `file` behind.
    pub fn new(file: File) -> Self {
        Self {
            file,
            synced: 0,
            pending: 0,
            syncs: 0,
        }
    }

    /// The data syncs made so far, and the bytes they put on disk.
    pub fn synced(&self) -> (u32, u64) {
        (self.syncs, self.synced)
    }

    /// Puts the rest of the file and its metadata on disk (`fsync`).
    pub fn sync_all(&self) -> io::Result<()> {
        self.file.sync_all()
    }
}

impl Write for WriteBehind {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.pending += n as u64;
        if self.pending >= WRITE_BEHIND_MIN.max(self.synced / 4) {
            self.file.sync_data()?;
            self.synced += self.pending;
            self.pending = 0;
            self.syncs += 1;
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// Writes the files of a table output (name, contents) into `dir` (created if missing),
/// each replaced atomically: every file is first written beside its target under a
/// temporary name unique to the call (threads saving into one folder do not share one),
/// and only when all are written are they renamed over the old ones, in order. A target
/// that cannot be replaced (a folder in its place) is found before any rename, so that
/// failure leaves the earlier outputs whole; a failure removes every temporary file, and a
/// file already renamed stays (list the file that makes a folder's pair consistent last).
/// The caller holds the folder's lock ([`FolderLock`]), so no other vinsect writes there
/// meanwhile. `vinsect sweep`, `vinsect envelope` and Python's table saves write here.
pub fn write_atomically(dir: &Path, files: &[(&str, &str)]) -> Result<(), FolderError> {
    static CALLS: AtomicU64 = AtomicU64::new(0);
    fs::create_dir_all(dir).map_err(|e| FolderError::io("create the output folder", dir, e))?;
    for (name, _) in files {
        let target = dir.join(name);
        if target.is_dir() {
            return Err(FolderError::io(
                "replace",
                &target,
                io::Error::other("it is a folder"),
            ));
        }
    }
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let pid = std::process::id();
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    let cleanup = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = fs::remove_file(tmp);
        }
    };
    for (name, text) in files {
        let tmp = dir.join(format!(".{name}.tmp-{pid}-{call}"));
        staged.push((tmp.clone(), dir.join(name)));
        if let Err(e) = fs::write(&tmp, text) {
            cleanup(&staged);
            return Err(FolderError::io("write", &tmp, e));
        }
    }
    for (k, (tmp, target)) in staged.iter().enumerate() {
        if let Err(e) = fs::rename(tmp, target) {
            cleanup(&staged[k..]);
            return Err(FolderError::io("replace", target, e));
        }
    }
    Ok(())
}

/// Removes the temporary files of [`write_atomically`] that a killed process left in
/// `dir` (the caller holds the folder's lock: none is in use).
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.contains(".tmp-") {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// Creates (or replaces) the file at `path` with `text`, fsynced. For a set's file from
/// another thread ([`Staging::path`]).
pub fn write_synced(path: &Path, text: &str) -> Result<(), FolderError> {
    let mut f = File::create(path).map_err(|e| FolderError::io("create", path, e))?;
    f.write_all(text.as_bytes())
        .and_then(|()| f.sync_all())
        .map_err(|e| FolderError::io("write", path, e))
}

/// Whether the set whose writer file is `writer` is still being written: its writer holds
/// the file locked (a killed writer's lock is gone).
fn being_written(writer: &Path) -> bool {
    let Ok(f) = OpenOptions::new().read(true).write(true).open(writer) else {
        return false;
    };
    match f.try_lock() {
        Ok(()) => false,
        Err(TryLockError::WouldBlock) => true,
        // Locks unsupported: spare sets younger than a day.
        Err(TryLockError::Error(_)) => f
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_none_or(|age| age < Duration::from_secs(86_400)),
    }
}

fn is_symlink(p: &Path) -> bool {
    fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink())
}

/// Makes `out/name` a symbolic link to `target` (relative to `out`), replacing whatever
/// is there in one rename.
fn ensure_link(out: &Path, name: &str, target: &Path) -> io::Result<()> {
    let visible = out.join(name);
    if fs::read_link(&visible).is_ok_and(|t| t == target) {
        return Ok(());
    }
    let tmp = out.join(format!(".{name}.link-{}", std::process::id()));
    let _ = fs::remove_file(&tmp);
    symlink(target, &tmp)?;
    fs::rename(&tmp, &visible).inspect_err(|_| {
        let _ = fs::remove_file(&tmp);
    })
}

#[cfg(unix)]
fn symlink(target: &Path, link: &Path) -> io::Result<()> {
    std::os::unix::fs::symlink(target, link)
}

#[cfg(not(unix))]
fn symlink(_target: &Path, _link: &Path) -> io::Result<()> {
    Err(io::Error::from(io::ErrorKind::Unsupported))
}

#[cfg(test)]
mod tests {
    use std::io::{BufWriter, Write};

    use super::{FolderError, SetKind, Staging, WRITE_BEHIND_MIN, WriteBehind, write_atomically};

    /// A table output's files replace the old ones together; a folder where the second
    /// goes is found before any rename, so the first keeps its old contents (not the new
    /// file beside an old one), the error names the folder, and no temporary file stays.
    #[test]
    fn a_folder_in_a_tables_place_fails_before_any_file_is_replaced() {
        let dir = tempfile::tempdir().unwrap();
        write_atomically(
            dir.path(),
            &[("sweep.toml", "old\n"), ("sweep.csv", "old\n")],
        )
        .unwrap();
        write_atomically(
            dir.path(),
            &[("sweep.toml", "new\n"), ("sweep.csv", "new\n")],
        )
        .unwrap();
        let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
        assert_eq!(
            (read("sweep.toml"), read("sweep.csv")),
            ("new\n".into(), "new\n".into())
        );
        std::fs::remove_file(dir.path().join("sweep.csv")).unwrap();
        std::fs::create_dir(dir.path().join("sweep.csv")).unwrap();
        let e = write_atomically(
            dir.path(),
            &[("sweep.toml", "newer\n"), ("sweep.csv", "newer\n")],
        )
        .unwrap_err();
        assert!(e.to_string().ends_with("sweep.csv: it is a folder"), "{e}");
        assert_eq!(read("sweep.toml"), "new\n");
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp-")), "{names:?}");
    }

    /// The kind of the folder is checked again when a set is published (another command
    /// may have written there since the set was begun): the folder is refused then too,
    /// named as the caller names it, and nothing of the set shows.
    #[test]
    fn publishing_into_a_folder_of_another_kind_is_refused_by_the_callers_name() {
        for flag in ["--out", "dir"] {
            let dir = tempfile::tempdir().unwrap();
            let set = Staging::new(dir.path(), flag).unwrap();
            set.write("summary.json", "{}\n").unwrap();
            // A sweep wrote its table meanwhile.
            std::fs::write(dir.path().join("sweep.csv"), "a\n").unwrap();
            match set.publish(SetKind::Complete) {
                Err(FolderError::OtherKind(message)) => assert!(
                    message.starts_with(&format!("invalid value for {flag}: ")),
                    "{message}"
                ),
                other => panic!("{flag}: {other:?}"),
            }
            assert!(!dir.path().join("summary.json").exists());
        }
    }

    /// Written behind through a 64 KiB buffer, a 4 MiB file has exactly the bytes written,
    /// its data were synced on the geometric schedule (each sync at least a quarter of
    /// what was synced before it, so few of them), and what is left for the last fsync is
    /// at most about a fifth of the file.
    #[test]
    fn write_behind_keeps_the_bytes_and_syncs_geometrically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.csv");
        let text: Vec<u8> = (0..4u32 << 20).map(|i| b'a' + (i % 26) as u8).collect();
        let mut w = BufWriter::with_capacity(
            1 << 16,
            WriteBehind::new(std::fs::File::create(&path).unwrap()),
        );
        for chunk in text.chunks(977) {
            w.write_all(chunk).unwrap();
        }
        let behind = w.into_inner().unwrap();
        let (syncs, synced) = behind.synced();
        behind.sync_all().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), text);
        let n = text.len() as u64;
        assert!(
            synced >= WRITE_BEHIND_MIN && synced <= n,
            "synced {synced} of {n}"
        );
        assert!(
            (n - synced) * 4 <= n,
            "left for the last fsync: {} of {n}",
            n - synced
        );
        // From 64 KiB to 4 MiB by factors of at least 1.25: at most 1 + log(64) / log(1.25).
        assert!((2..=20).contains(&syncs), "{syncs} syncs");
    }
}
