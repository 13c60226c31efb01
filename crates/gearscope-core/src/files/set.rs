//! Sets of files written as one unit (a sweep's directory, `figure all`): [`OutputSet`], its
//! manifest and its lock.

use super::*;
use std::io::Read;
use std::time::{Duration, Instant};

/// FNV-1a, 64 bits: the manifest's checksum (tells a torn or mixed set from a complete one; not
/// a cryptographic hash).
#[derive(Clone, Copy)]
pub struct Fnv1a64(pub u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Fnv1a64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a64 {
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub fn of(bytes: &[u8]) -> u64 {
        let mut h = Fnv1a64::default();
        h.update(bytes);
        h.0
    }
}

/// One file of a set, as the manifest lists it.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ManifestEntry {
    pub name: String,
    pub bytes: u64,
    /// FNV-1a 64 of the content, 16 hex digits.
    pub fnv1a64: String,
}

struct Hashing<W: Write> {
    inner: W,
    hash: Fnv1a64,
    bytes: u64,
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hash.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// A directory of outputs written as one unit. Its files go into `.NAME.tmp-PID` beside the
/// target; [`OutputSet::commit`] writes the manifest last and renames the directory into place
/// (an existing target, allowed by `--force`, is moved aside first and removed after). While
/// the set is open, `.NAME.lock` holds the writer's pid.
pub struct OutputSet {
    target: PathBuf,
    tmp_dir: PathBuf,
    lock: PathBuf,
    manifest_name: String,
    force: bool,
    entries: Vec<ManifestEntry>,
    done: bool,
}

/// With `--force`, only a directory that is a previous set (its manifest lists every file in
/// it) or an empty one is replaced: `--out $HOME --force` must not delete a home directory.
fn replaceable(dir: &Path, manifest_name: &str) -> Result<(), FileError> {
    let present: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| FileError::io("reading", dir, e))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if present.is_empty() {
        return Ok(());
    }
    let listed: Vec<String> = std::fs::read_to_string(dir.join(manifest_name))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            v["files"].as_array().map(|f| {
                f.iter()
                    .filter_map(|e| e["name"].as_str().map(String::from))
                    .collect()
            })
        })
        .unwrap_or_default();
    match present
        .iter()
        .find(|n| *n != manifest_name && !listed.contains(n))
    {
        None if !listed.is_empty() => Ok(()),
        other => Err(FileError::NotASet {
            path: dir.display().to_string(),
            manifest: manifest_name.into(),
            example: other.cloned().unwrap_or_else(|| manifest_name.into()),
        }),
    }
}

impl OutputSet {
    /// Opens the set for `dir` (creating its parent directories), after the checks of
    /// `policy` and the lock; removes what earlier killed runs into `dir` left behind.
    pub fn create(
        dir: &Path,
        policy: WritePolicy,
        manifest_name: &str,
    ) -> Result<OutputSet, FileError> {
        // One canonical place (`./set1/../set1` is `set1`): the lock, the temporary and the old
        // set are named from it, and stay reachable while the target is moved aside.
        let target = follow_links(dir)?;
        if std::fs::metadata(&target).is_ok_and(|m| !m.is_dir()) {
            return Err(FileError::NotADirectory {
                path: dir.display().to_string(),
            });
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| FileError::Io {
                action: "writing into",
                path: dir.display().to_string(),
                reason: "the path has no final directory name".into(),
            })?;
        let parent = parent_of(&target);
        std::fs::create_dir_all(&parent).map_err(|e| FileError::io("creating", &parent, e))?;
        let lock = parent.join(format!(".{name}.lock"));
        take_lock(&lock, dir)?;
        // From here on the lock is ours: remove it on every error path.
        let opened = (|| {
            // What a killed run left is put back or removed first, so that the checks see
            // what is really there (an old set put back is refused now, not after the work).
            remove_leftovers(&parent, &name);
            match std::fs::metadata(&target) {
                Ok(_) if !policy.force => {
                    return Err(FileError::Exists {
                        path: dir.display().to_string(),
                    })
                }
                Ok(_) => replaceable(&target, manifest_name)?,
                Err(_) => {}
            }
            let tmp_dir = parent.join(format!(".{name}.tmp-{}", std::process::id()));
            create_registered(&tmp_dir, || std::fs::create_dir(&tmp_dir))
                .map_err(|e| FileError::io("creating a temporary directory for", dir, e))?;
            Ok(tmp_dir)
        })();
        match opened {
            Ok(tmp_dir) => Ok(OutputSet {
                target,
                tmp_dir,
                lock,
                manifest_name: manifest_name.into(),
                force: policy.force,
                entries: Vec::new(),
                done: false,
            }),
            Err(e) => {
                let _ = std::fs::remove_file(&lock);
                unregister(&lock);
                Err(e)
            }
        }
    }

    /// The directory the set will have once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes the file `name` of the set.
    pub fn write<F>(&mut self, name: &str, fill: F) -> Result<(), FileError>
    where
        F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
    {
        let path = self.tmp_dir.join(name);
        let shown = self.target.join(name);
        let result = (|| -> std::io::Result<(u64, u64)> {
            let file = File::create(&path)?;
            let mut w = Hashing {
                inner: BufWriter::with_capacity(1 << 16, file),
                hash: Fnv1a64::default(),
                bytes: 0,
            };
            fill(&mut w)?;
            let file = w.inner.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            Ok((w.bytes, w.hash.0))
        })();
        let (bytes, hash) = result.map_err(|e| FileError::io("writing", &shown, e))?;
        self.entries.retain(|e| e.name != name);
        self.entries.push(ManifestEntry {
            name: name.into(),
            bytes,
            fnv1a64: format!("{hash:016x}"),
        });
        Ok(())
    }

    /// The files written so far.
    pub fn entries(&self) -> &[ManifestEntry] {
        &self.entries
    }

    /// Writes the manifest last (the caller's JSON with `"files"` added: every file with its
    /// size and checksum) and moves the set into place. Under the lock, a target that appeared
    /// meanwhile is refused without `--force`; with it, the old set is moved aside, the new one
    /// in, the old one removed (put back if the move fails).
    pub fn commit(mut self, mut manifest: serde_json::Value) -> Result<(), FileError> {
        let manifest_name = self.manifest_name.clone();
        let files = serde_json::to_value(&self.entries).unwrap_or_default();
        if let Some(obj) = manifest.as_object_mut() {
            obj.insert("files".into(), files);
        }
        let text = serde_json::to_string_pretty(&manifest).map_err(|e| FileError::Io {
            action: "writing",
            path: self.target.join(&manifest_name).display().to_string(),
            reason: e.to_string(),
        })?;
        self.write(&manifest_name, |w| w.write_all(text.as_bytes()))?;
        let parent = parent_of(&self.target);
        let name = self
            .target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        // The renames happen with the registry held: an interrupt waits for them.
        let mut registry = TEMPORARIES.lock().ok();
        let exists = self.target.exists();
        if exists && !self.force {
            return Err(FileError::Exists {
                path: self.target.display().to_string(),
            });
        }
        if exists {
            replaceable(&self.target, &manifest_name)?;
            std::fs::rename(&self.target, &old)
                .map_err(|e| FileError::io("moving aside", &self.target, e))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp_dir, &self.target) {
            if exists {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(FileError::io("moving into place", &self.target, e));
        }
        if let Some(r) = registry.as_mut() {
            r.retain(|x| x != &self.tmp_dir && x != &self.lock);
        }
        drop(registry);
        if exists {
            let _ = std::fs::remove_dir_all(&old);
        }
        if let Ok(d) = File::open(&parent) {
            let _ = d.sync_all();
        }
        self.done = true;
        let _ = std::fs::remove_file(&self.lock);
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.tmp_dir);
            unregister(&self.tmp_dir);
            let _ = std::fs::remove_file(&self.lock);
            unregister(&self.lock);
        }
    }
}

/// An empty lock older than this was left by a writer stopped between creating it and
/// writing its pid (a writer writes its pid at once).
const EMPTY_LOCK_STALE: Duration = Duration::from_secs(10);

/// Who holds a lock file, read without ever blocking.
enum Holder {
    /// Nobody: there is no lock file.
    Free,
    /// A process that runs (its pid), or one that cannot be told ("?": an empty lock that may
    /// be being written this instant, or one that cannot be read).
    Live(String),
    /// A process that is gone, and why it is known to be.
    Gone(String),
}

fn holder(lock: &Path, dir: &Path) -> Result<Holder, FileError> {
    let meta = match std::fs::symlink_metadata(lock) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Holder::Free),
        Err(e) => return Err(FileError::io("looking at the lock", lock, e)),
    };
    // Opening a FIFO for reading waits for a writer: anything but a regular file is refused
    // before it is opened.
    if !meta.file_type().is_file() {
        return Err(FileError::LockNotAFile {
            lock: lock.display().to_string(),
            path: dir.display().to_string(),
        });
    }
    let mut bytes = Vec::new();
    match File::open(lock).and_then(|f| f.take(64).read_to_end(&mut bytes)) {
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Holder::Free),
        Err(_) => return Ok(Holder::Live("?".into())),
    }
    let pid = String::from_utf8_lossy(&bytes).trim().to_string();
    if pid.is_empty() {
        let age = meta.modified().ok().and_then(|t| t.elapsed().ok());
        return Ok(match age {
            Some(age) if age >= EMPTY_LOCK_STALE => Holder::Gone(format!(
                "it is empty and {} s old: its writer stopped before it wrote its pid",
                age.as_secs()
            )),
            _ => Holder::Live("?".into()),
        });
    }
    Ok(if pid_alive(&pid) {
        Holder::Live(pid)
    } else {
        Holder::Gone(format!("its process {pid} is gone"))
    })
}

/// The pid of the live process that holds the lock file `lock` of `dir` ("?" when it cannot
/// be told), or None when the lock is free or its owner is gone; a lock that is not a regular
/// file is an error, never opened.
pub fn lock_holder(lock: &Path, dir: &Path) -> Result<Option<String>, FileError> {
    Ok(match holder(lock, dir)? {
        Holder::Live(pid) => Some(pid),
        Holder::Free | Holder::Gone(_) => None,
    })
}

/// Takes the lock file `lock` of `dir` (created exclusively, holding this process's id), or
/// says who holds it. A lock whose owner is gone (its pid no longer runs, or it is empty and
/// stale) is taken over, saying so; a lock that is not a regular file is refused. Removed with
/// the temporaries.
pub fn take_lock(lock: &Path, dir: &Path) -> Result<(), FileError> {
    for _ in 0..2 {
        match create_registered(lock, || {
            OpenOptions::new().write(true).create_new(true).open(lock)
        }) {
            Ok(mut f) => {
                let _ = write!(f, "{}", std::process::id());
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => match holder(lock, dir)? {
                Holder::Live(pid) => {
                    return Err(FileError::Locked {
                        path: dir.display().to_string(),
                        pid,
                        lock: lock.display().to_string(),
                    })
                }
                // Removed meanwhile: try again.
                Holder::Free => {}
                // A dead owner's lock is taken over by renaming it away: of two runs that
                // found it, only one rename succeeds; the other finds the new lock.
                Holder::Gone(why) => {
                    let stale = lock.with_extension(format!("stale-{}", std::process::id()));
                    if std::fs::rename(lock, &stale).is_ok() {
                        // Another run may have taken the stale lock over between our look and
                        // the rename: what moved is then its live lock, and it goes back.
                        if let Ok(Holder::Live(pid)) = holder(&stale, dir) {
                            let _ = std::fs::rename(&stale, lock);
                            return Err(FileError::Locked {
                                path: dir.display().to_string(),
                                pid,
                                lock: lock.display().to_string(),
                            });
                        }
                        let _ = std::fs::remove_file(&stale);
                        eprintln!("note: {} was stale ({why}): taken over", lock.display());
                    }
                }
            },
            Err(e) => return Err(FileError::io("creating the lock", lock, e)),
        }
    }
    Err(FileError::Locked {
        path: dir.display().to_string(),
        pid: "?".into(),
        lock: lock.display().to_string(),
    })
}

/// [`take_lock`], waiting up to `patience` while a live process holds it: for locks that are
/// held only for a moment (a directory's claim), so that runs starting together all go on.
pub fn take_lock_waiting(
    lock: &Path,
    dir: &Path,
    patience: Duration,
) -> Result<LockGuard, FileError> {
    let start = Instant::now();
    loop {
        match LockGuard::take(lock, dir) {
            Err(FileError::Locked { .. }) if start.elapsed() < patience => {
                std::thread::sleep(Duration::from_millis(20));
            }
            other => return other,
        }
    }
}

/// A lock file taken with [`take_lock`], removed when dropped.
#[derive(Debug)]
pub struct LockGuard {
    path: PathBuf,
}

impl LockGuard {
    pub fn take(lock: &Path, dir: &Path) -> Result<LockGuard, FileError> {
        take_lock(lock, dir)?;
        Ok(LockGuard {
            path: lock.to_path_buf(),
        })
    }
}

impl Drop for LockGuard {
    fn drop(&mut self) {
        // Only our own lock: never one another run holds.
        let regular = std::fs::symlink_metadata(&self.path).is_ok_and(|m| m.is_file());
        let ours = regular
            && std::fs::read_to_string(&self.path)
                .is_ok_and(|pid| pid.trim() == std::process::id().to_string());
        if ours {
            let _ = std::fs::remove_file(&self.path);
        }
        unregister(&self.path);
    }
}
