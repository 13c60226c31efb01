//! What the commands that run in shards share (`map --shard`, `sweep --shard`, `slurm`, and
//! their merges): the `--shard K/N` argument, the atomic write of their parts, spec files
//! and scripts, and the claim of their directory.

use anyhow::{anyhow, bail, Context, Result};
use gearscope_core::files::{
    follow_links, lock_holder, take_lock_waiting, AtomicFile, FileError, LockGuard, WritePolicy,
};
use std::io::Write;
use std::path::Path;
use std::time::Duration;

/// "K/N" with 0 <= K < N.
pub(crate) fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        anyhow::anyhow!(
            "`shard` = {s} is out of range: allowed K/N with whole numbers 0 <= K < N <= 100000 (K from 0), e.g. 3/8"
        )
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k >= n || n > 100_000 {
        return Err(bad());
    }
    Ok((k, n))
}

pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path, WritePolicy { force: true })?;
    f.write_all(bytes)
        .with_context(|| format!("writing {}", path.display()))?;
    f.commit()?;
    Ok(())
}

/// How long a run waits for the claim of a shard directory: it is held for a moment (the
/// checks, the spec file, a shard's own lock), and the tasks of an array start together.
const CLAIM_PATIENCE: Duration = Duration::from_secs(30);

/// The claim of the shard directory `dir` (a map's, or a sweep's OUT.shards): `.DIR.lock`
/// beside it, as an output set's. It is held while the directory is checked, replaced or
/// merged, and until a shard has taken its own lock, so that nobody replaces the directory of
/// running shards.
pub(crate) fn claim_lock(dir: &Path) -> Result<LockGuard> {
    let dir = follow_links(dir)?;
    let name = dir
        .file_name()
        .ok_or_else(|| anyhow!("{}: the path has no final directory name", dir.display()))?;
    let parent = dir.parent().unwrap_or(Path::new("/"));
    let lock = parent.join(format!(".{}.lock", name.to_string_lossy()));
    Ok(take_lock_waiting(&lock, &dir, CLAIM_PATIENCE)?)
}

/// Refuses when a live process holds a shard's lock (a `.lock-*` file in `locks`): the
/// directory `dir` of running shards is never replaced, with or without --force.
pub(crate) fn refuse_live_shards(dir: &Path, locks: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(locks) else {
        return Ok(());
    };
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().starts_with(".lock-") {
            if let Some(pid) = lock_holder(&e.path(), dir)? {
                return Err(FileError::Locked {
                    path: dir.display().to_string(),
                    pid,
                    lock: e.path().display().to_string(),
                }
                .into());
            }
        }
    }
    Ok(())
}

/// Refuses the directory `dir`, which holds no `spec_file`, unless it is empty: a user's files
/// are never written over or beside, with or without --force. What a killed write of the spec
/// file left, and an empty `parts` of an older version, do not count.
pub(crate) fn refuse_foreign(dir: &Path, spec_file: &str, what: &str) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let leftover = format!(".{spec_file}.");
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let empty_parts =
            name == "parts" && std::fs::read_dir(e.path()).is_ok_and(|mut d| d.next().is_none());
        if name.starts_with(&leftover) || empty_parts {
            continue;
        }
        bail!(
            "{} is not an earlier {what} (it has no {spec_file} and holds `{name}`), so it is not written into, with or without --force: choose a new or empty directory",
            dir.display()
        );
    }
    Ok(())
}
