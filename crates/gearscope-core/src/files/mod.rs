//! Writing outputs so that nothing is lost and nothing wrong is written.
//!
//! One policy for every command ([`WritePolicy`]):
//! - a regular file is written to a temporary sibling, flushed, fsynced and renamed over the
//!   target, so a reader sees the old file or the new one, never a half-written one;
//! - an existing regular file is replaced only with `--force`; without it the write is refused
//!   before any work, naming the file;
//! - a target that exists and is not a regular file (a FIFO, a character device, a socket) is
//!   written in place, never replaced; a directory is refused;
//! - a symbolic link is followed: the file it points to is written (atomically, beside it);
//! - every output is first resolved to one canonical place ([`canonical_path`]): two
//!   spellings of one file (`./d/../d`, a link above it) share one lock, temporary and old-set
//!   name;
//! - the outputs of one command must be distinct files ([`check_distinct`]);
//! - while a file is written, `.NAME.lock` beside it holds the writer's pid: a second writer
//!   is refused, so the files of one command move into place as one unit;
//! - a set of files that belongs together (a sweep's directory) is an [`OutputSet`]: written
//!   into a fresh temporary directory beside the target, a manifest with every file's size and
//!   checksum written last, then renamed into place; a lock file with the owner's pid refuses a
//!   second writer; what a killed run leaves behind is removed by the next run.
//!
//! Every temporary file and directory is registered while it exists, so an interrupted
//! command (Ctrl-C) removes them: [`remove_temporaries`].

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

mod set;

pub use set::{
    lock_holder, take_lock, take_lock_waiting, Fnv1a64, LockGuard, ManifestEntry, OutputSet,
};

/// What may happen to existing outputs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WritePolicy {
    /// Replace existing regular files and output directories.
    pub force: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{path} exists: pass --force to replace it")]
    Exists { path: String },
    #[error("{path} is a directory, not a file")]
    IsDirectory { path: String },
    #[error("{path} exists and is not a directory")]
    NotADirectory { path: String },
    #[error(
        "{path} is not an earlier output of this command (no {manifest} lists `{example}`), so \
         --force does not replace it: choose a new directory, or empty it yourself"
    )]
    NotASet {
        path: String,
        manifest: String,
        example: String,
    },
    #[error("{path}: the directory {dir} does not exist")]
    NoParent { path: String, dir: String },
    #[error("{first} and {second} are the same file ({path}): give them different paths")]
    Collision {
        first: String,
        second: String,
        path: String,
    },
    #[error(
        "{path} is being written by another gearscope (pid {pid}, lock {lock}); wait for it, or \
         remove the lock if that process is gone"
    )]
    Locked {
        path: String,
        pid: String,
        lock: String,
    },
    #[error(
        "{lock}, the lock of {path}, is not a regular file: gearscope never opens it (a FIFO \
         would hang the run); remove it"
    )]
    LockNotAFile { lock: String, path: String },
    #[error("{path} ends in `/`, `.` or `..`, so it names a directory: give a file name")]
    NotAFileName { path: String },
    #[error("{action} {path}: {reason}")]
    Io {
        action: &'static str,
        path: String,
        reason: String,
    },
}

impl FileError {
    fn io(action: &'static str, path: &Path, e: std::io::Error) -> FileError {
        FileError::Io {
            action,
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }
}

/// Whether the process of a lock or temporary name still runs (Linux: /proc).
fn pid_alive(pid: &str) -> bool {
    pid.parse::<u32>()
        .is_ok_and(|p| p == std::process::id() || Path::new(&format!("/proc/{p}")).exists())
}

// --- temporaries removed on interruption ------------------------------------------------------

static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn register(p: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.push(p.to_path_buf());
    }
}

/// Creates the temporary `p` with `create` and registers it in one step: the interrupt
/// handler takes the same lock, so it never runs between the two and leaves `p` behind
/// (regression_sweep_output_sets: an interrupt just after a set's directory appeared).
pub(crate) fn create_registered<T>(
    p: &Path,
    create: impl FnOnce() -> std::io::Result<T>,
) -> std::io::Result<T> {
    let mut list = TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    let made = create();
    if made.is_ok() {
        list.push(p.to_path_buf());
    }
    made
}

fn unregister(p: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.retain(|x| x != p);
    }
}

/// Registers a file that is removed if the command is interrupted before
/// [`forget_temporary`] (e.g. a reserved export name not yet written).
pub fn register_temporary(p: &Path) {
    register(p);
}

/// The file is finished: an interrupt leaves it.
pub fn forget_temporary(p: &Path) {
    unregister(p);
}

/// Removes every temporary file and directory that is still registered (for an interrupt
/// handler: the command is about to exit without finishing its outputs).
pub fn remove_temporaries() {
    let list = match TEMPORARIES.lock() {
        Ok(mut t) => std::mem::take(&mut *t),
        Err(_) => return,
    };
    for p in list {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(&p);
        } else {
            let _ = std::fs::remove_file(&p);
        }
    }
}

// --- targets ------------------------------------------------------------------------------------

/// Where a write lands once links are followed.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Target {
    /// A regular file (or none yet): written atomically.
    Regular(PathBuf),
    /// A FIFO, device or socket: written in place.
    Special(PathBuf),
}

/// `path` as one canonical place: absolute, every `.` and `..` resolved and every symbolic
/// link above the final name followed (the final name itself is kept, link or not), so that
/// `./set1/../set1`, `set1/` and a link to its parent all give one path. What does not exist
/// yet is resolved by name (it will be created so).
pub fn canonical_path(path: &Path) -> Result<PathBuf, FileError> {
    let abs = std::path::absolute(path).map_err(|e| FileError::io("resolving", path, e))?;
    let mut comps: Vec<Component> = abs.components().collect();
    // A final `..` has no name: it names the directory it resolves to.
    let name = match comps.last() {
        Some(Component::Normal(n)) => Some(n.to_os_string()),
        _ => None,
    };
    if name.is_some() {
        comps.pop();
    }
    let mut out = PathBuf::new();
    for c in comps {
        match c {
            Component::CurDir => {}
            // `out` holds no link, so its parent is the physical `..`.
            Component::ParentDir => {
                out.pop();
            }
            Component::Normal(n) => {
                out.push(n);
                if std::fs::symlink_metadata(&out).is_ok_and(|m| m.file_type().is_symlink()) {
                    out = std::fs::canonicalize(&out)
                        .map_err(|e| FileError::io("following the link", &out, e))?;
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    Ok(match name {
        Some(n) => out.join(n),
        None => out,
    })
}

/// `path` resolved ([`canonical_path`]) with symbolic links followed to the file they name
/// (which need not exist yet): where a write lands, one path whatever the spelling.
pub fn follow_links(path: &Path) -> Result<PathBuf, FileError> {
    let mut p = canonical_path(path)?;
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to =
                    std::fs::read_link(&p).map_err(|e| FileError::io("reading link", &p, e))?;
                // An absolute `to` replaces the parent in `join`.
                p = canonical_path(&parent_of(&p).join(to))?;
            }
            _ => return Ok(p),
        }
    }
    Err(FileError::Io {
        action: "following links of",
        path: path.display().to_string(),
        reason: "too many levels of symbolic links".into(),
    })
}

fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Refuses a file path that names a directory by its spelling (`x.csv/`, `d/.`, `..`): the
/// final rename would fail only after the work.
pub fn check_file_name(path: &Path) -> Result<(), FileError> {
    let text = path.to_string_lossy();
    let last = path.components().next_back();
    if text.ends_with('/')
        || text.ends_with("/.")
        || text == "."
        || !matches!(last, Some(Component::Normal(_)))
    {
        return Err(FileError::NotAFileName {
            path: path.display().to_string(),
        });
    }
    Ok(())
}

fn classify(path: &Path, policy: WritePolicy) -> Result<Target, FileError> {
    check_file_name(path)?;
    // A pipe, device or socket (also behind a link, as /dev/stdout is) is written as named:
    // its link target may be no path at all (`pipe:[N]`).
    if let Ok(m) = std::fs::metadata(path) {
        if !m.is_dir() && !m.is_file() {
            return Ok(Target::Special(path.to_path_buf()));
        }
    }
    let real = follow_links(path)?;
    match std::fs::metadata(&real) {
        Ok(m) if m.is_dir() => Err(FileError::IsDirectory {
            path: path.display().to_string(),
        }),
        Ok(m) if m.is_file() => {
            if policy.force {
                Ok(Target::Regular(real))
            } else {
                Err(FileError::Exists {
                    path: path.display().to_string(),
                })
            }
        }
        Ok(_) => Ok(Target::Special(real)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let dir = parent_of(&real);
            if dir.is_dir() {
                Ok(Target::Regular(real))
            } else {
                Err(FileError::NoParent {
                    path: path.display().to_string(),
                    dir: dir.display().to_string(),
                })
            }
        }
        Err(e) => Err(FileError::io("looking at", path, e)),
    }
}

/// Checks, before any work, that `path` may be written under `policy` (the same checks as
/// [`AtomicFile::create`], without creating anything).
pub fn check_writable(path: &Path, policy: WritePolicy) -> Result<(), FileError> {
    // A file another run is writing is refused now, not after this run's work.
    if let Target::Regular(real) = classify(path, policy)? {
        let name = real
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let lock = parent_of(&real).join(format!(".{name}.lock"));
        if let Some(pid) = set::lock_holder(&lock, path)? {
            return Err(FileError::Locked {
                path: path.display().to_string(),
                pid,
                lock: lock.display().to_string(),
            });
        }
    }
    Ok(())
}

/// `path` made absolute and lexically normal (`.` and `..` resolved), links followed.
fn identity(path: &Path) -> PathBuf {
    let p = follow_links(path).unwrap_or_else(|_| path.to_path_buf());
    let abs = if p.is_absolute() {
        p
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    // Two names of one existing directory (links above the file) are one directory.
    match (out.parent(), out.file_name()) {
        (Some(dir), Some(name)) => std::fs::canonicalize(dir)
            .map(|d| d.join(name))
            .unwrap_or(out),
        _ => out,
    }
}

/// The outputs of one command, each `(what, path)` such as `("--out", ...)`, must be distinct
/// files: refuses the first pair that names one file twice.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> Result<(), FileError> {
    for (i, (a, pa)) in outputs.iter().enumerate() {
        for (b, pb) in &outputs[i + 1..] {
            let id = identity(pa);
            if id == identity(pb) {
                return Err(FileError::Collision {
                    first: format!("{a} {}", pa.display()),
                    second: format!("{b} {}", pb.display()),
                    path: id.display().to_string(),
                });
            }
        }
    }
    Ok(())
}

// --- one file -----------------------------------------------------------------------------------

/// An output file being written: into a registered temporary sibling that [`commit`] renames
/// over the target (or, for a FIFO or device, straight into it). Dropped without `commit`, it
/// leaves the target as it was and removes the temporary file.
///
/// [`commit`]: AtomicFile::commit
pub struct AtomicFile {
    target: PathBuf,
    tmp: Option<PathBuf>,
    writer: Option<BufWriter<File>>,
    /// Replace an existing target at commit (else a target that appeared meanwhile, e.g. from
    /// a concurrent run, is refused, not replaced).
    replace: bool,
    /// `.NAME.lock` beside a regular target, from create to commit: a second run into the
    /// same file is refused, so two runs never mix their files (dropped after the fields
    /// above, so after the temporary is gone).
    _lock: Option<LockGuard>,
}

impl AtomicFile {
    pub fn create(path: &Path, policy: WritePolicy) -> Result<AtomicFile, FileError> {
        match classify(path, policy)? {
            Target::Special(real) => {
                let file = OpenOptions::new()
                    .write(true)
                    .open(&real)
                    .map_err(|e| FileError::io("opening", path, e))?;
                Ok(AtomicFile {
                    target: path.to_path_buf(),
                    tmp: None,
                    writer: Some(BufWriter::with_capacity(1 << 16, file)),
                    replace: true,
                    _lock: None,
                })
            }
            Target::Regular(real) => {
                let name = real
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let lock = LockGuard::take(&parent_of(&real).join(format!(".{name}.lock")), path)?;
                remove_stale_temporaries(&parent_of(&real), &name);
                let tmp = parent_of(&real).join(format!(".{name}.tmp-{}", std::process::id()));
                let file = create_registered(&tmp, || {
                    OpenOptions::new()
                        .write(true)
                        .create(true)
                        .truncate(true)
                        .open(&tmp)
                })
                .map_err(|e| FileError::io("creating a temporary file for", path, e))?;
                Ok(AtomicFile {
                    target: real,
                    tmp: Some(tmp),
                    writer: Some(BufWriter::with_capacity(1 << 16, file)),
                    replace: policy.force,
                    _lock: Some(lock),
                })
            }
        }
    }

    fn writer(&mut self) -> std::io::Result<&mut BufWriter<File>> {
        self.writer
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the file was already committed"))
    }

    /// Flushes and fsyncs the data (still under its temporary name).
    fn finish_data(&mut self) -> Result<(), FileError> {
        if let Some(w) = self.writer.take() {
            let done = w.into_inner().map_err(|e| e.into_error()).and_then(|file| {
                if self.tmp.is_some() {
                    file.sync_all()
                } else {
                    Ok(())
                }
            });
            done.map_err(|e| FileError::io("writing", &self.target, e))?;
        }
        Ok(())
    }

    /// Moves the finished data into place: replacing the target only when `--force` allowed
    /// it (a hard link, which fails on an existing name, when it did not). Holds the registry
    /// of temporaries meanwhile, so an interrupt does not remove a file being moved.
    fn move_into_place(&mut self) -> Result<(), FileError> {
        let Some(tmp) = self.tmp.take() else {
            return Ok(());
        };
        let mut registry = TEMPORARIES.lock().ok();
        let moved = if self.replace {
            std::fs::rename(&tmp, &self.target)
        } else {
            match std::fs::hard_link(&tmp, &self.target) {
                Err(e) if e.kind() != std::io::ErrorKind::AlreadyExists => {
                    // A file system without hard links: check, then rename (a narrow race).
                    if self.target.exists() {
                        Err(std::io::Error::from(std::io::ErrorKind::AlreadyExists))
                    } else {
                        std::fs::rename(&tmp, &self.target)
                    }
                }
                other => other,
            }
        };
        let _ = std::fs::remove_file(&tmp);
        if let Some(r) = registry.as_mut() {
            r.retain(|x| x != &tmp);
        }
        moved.map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                FileError::Exists {
                    path: self.target.display().to_string(),
                }
            } else {
                FileError::io("moving into place", &self.target, e)
            }
        })
    }

    /// Flushes and fsyncs the data and moves it into place.
    pub fn commit(mut self) -> Result<(), FileError> {
        self.finish_data()?;
        self.move_into_place()
    }
}

/// Commits several files as nearly one unit as files allow: every one is flushed and fsynced
/// first, and only when all are complete are they moved into place. Each file holds its lock
/// until all are moved, so a second run never moves one of its own between them.
pub fn commit_all(mut files: Vec<AtomicFile>) -> Result<(), FileError> {
    for f in &mut files {
        f.finish_data()?;
    }
    // A target that may not be replaced and appeared meanwhile stops the commit before any
    // file moves, not halfway.
    if let Some(f) = files
        .iter()
        .find(|f| !f.replace && f.tmp.is_some() && f.target.exists())
    {
        return Err(FileError::Exists {
            path: f.target.display().to_string(),
        });
    }
    for f in &mut files {
        f.move_into_place()?;
    }
    Ok(())
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer()?.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.writer()?.write_all(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer()?.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        self.writer = None;
        if let Some(tmp) = self.tmp.take() {
            let _ = std::fs::remove_file(&tmp);
            unregister(&tmp);
        }
    }
}

/// Writes `path` under `policy`: `fill` writes the content; on any error the target is left as
/// it was.
pub fn write_file<F>(path: &Path, policy: WritePolicy, fill: F) -> Result<(), FileError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let mut f = AtomicFile::create(path, policy)?;
    fill(&mut f).map_err(|e| FileError::io("writing", path, e))?;
    f.commit()
}

/// Removes `.NAME.tmp-PID` files of processes that are gone (what a killed run left).
fn remove_stale_temporaries(parent: &Path, name: &str) {
    let Ok(list) = std::fs::read_dir(parent) else {
        return;
    };
    let prefix = format!(".{name}.tmp-");
    for entry in list.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if let Some(pid) = file.strip_prefix(&prefix) {
            if !pid_alive(pid) && entry.path().is_file() {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

/// Removes `.NAME.tmp-PID` and `.NAME.old-PID` of processes that are gone (a killed run's);
/// an old set whose replacement never arrived (killed between the two renames) is put back.
fn remove_leftovers(parent: &Path, name: &str) {
    let Ok(list) = std::fs::read_dir(parent) else {
        return;
    };
    let target = parent.join(name);
    for entry in list.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if let Some(pid) = file.strip_prefix(&format!(".{name}.old-")) {
            if !pid_alive(pid) {
                if !target.exists() && std::fs::rename(entry.path(), &target).is_ok() {
                    continue;
                }
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
        if let Some(pid) = file.strip_prefix(&format!(".{name}.tmp-")) {
            if !pid_alive(pid) {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
        if let Some(rest) = file.strip_prefix(&format!(".{name}.stale-")) {
            if !pid_alive(rest) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

/// Reserves a fresh set of names `dir/STEM.EXT` for every ext (else `dir/STEM-N.EXT`, N = 1,
/// 2, …): each file is created exclusively (empty), so two writers choosing at once never
/// choose the same name. Write them with `force` (over the reserved placeholders), then
/// [`forget_temporary`] each: until then an interrupt removes the placeholders.
pub fn reserve_fresh(dir: &Path, stem: &str, exts: &[&str]) -> Result<Vec<PathBuf>, FileError> {
    for n in 0u32..100_000 {
        let stem_n = if n == 0 {
            stem.to_string()
        } else {
            format!("{stem}-{n}")
        };
        let mut created = Vec::new();
        let mut taken = false;
        for ext in exts {
            let path = dir.join(format!("{stem_n}.{ext}"));
            match create_registered(&path, || {
                OpenOptions::new().write(true).create_new(true).open(&path)
            }) {
                Ok(_) => created.push(path),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    taken = true;
                    break;
                }
                Err(e) => {
                    for p in &created {
                        let _ = std::fs::remove_file(p);
                        unregister(p);
                    }
                    return Err(FileError::io("creating", &path, e));
                }
            }
        }
        if !taken {
            return Ok(created);
        }
        for p in &created {
            let _ = std::fs::remove_file(p);
            unregister(p);
        }
    }
    Err(FileError::Io {
        action: "choosing a fresh name in",
        path: dir.display().to_string(),
        reason: format!("{stem}-1 … {stem}-99999 are all taken"),
    })
}
