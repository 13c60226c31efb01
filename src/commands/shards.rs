//! What the commands that run in shards share (`map --shard`, `sweep --shard`, `slurm`, and
//! their merges): the `--shard K/N` argument and the atomic write of their parts, spec files
//! and scripts.

use anyhow::{Context, Result};
use gearscope_core::files::{AtomicFile, WritePolicy};
use std::io::Write;
use std::path::Path;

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
