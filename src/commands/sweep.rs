//! `gearscope sweep`: ω or any parameter swept, on one machine or in shards: `sweep --shard
//! K/N` writes a cost-balanced share of the points, each file's rows of them, to OUT.shards;
//! `gearscope merge` writes OUT from the shards as one set, the bytes one run writes.

use super::common::run_rules;
use super::shards::{claim_lock, parse_shard, refuse_foreign, refuse_live_shards, write_atomic};
use crate::cli::SweepArgs;
use crate::EXIT_DIVERGED;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{canonical_path, LockGuard, WritePolicy};
use gearscope_core::params::Params;
use gearscope_core::sweep::run_sweep;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub(crate) fn sweep(a: SweepArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let spec = sweep_spec_of(&a, &p)?;
    // Every check before any work (and before anything is created on disk).
    spec.validate(&p)?;
    if let Some(shard) = &a.shard {
        return sweep_shard(&a, &p, &spec, shard);
    }
    // The output set is opened (and locked) before the work, so a second sweep into the same
    // directory is refused at once.
    let set = gearscope_core::files::OutputSet::create(&a.out, a.output.policy(), "sweep.json")?;
    let bar = super::progress::bar(spec.points as u64, "points");
    let start = std::time::Instant::now();
    let points = run_sweep(&p, &spec, None, &|| bar.inc(1))?;
    bar.finish_and_clear();
    gearscope_core::output::write_sweep(set, &spec, &points)?;
    let diverged = points.iter().filter(|x| x.diverged.is_some()).count();
    eprintln!(
        "{} points of {} in {:.2} s -> {}{}",
        points.len(),
        spec.param,
        start.elapsed().as_secs_f64(),
        a.out.display(),
        if diverged > 0 {
            format!(" ({diverged} diverged: marked in points.csv, without statistics, and left out of the other files)")
        } else {
            String::new()
        }
    );
    Ok(if diverged > 0 {
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    })
}

pub(crate) const SWEEP_SPEC_FILE: &str = "sweep-spec.json";

/// The shards of a sweep into OUT live beside it, in OUT.shards (OUT itself is written whole
/// by the merge, as one set).
pub(crate) fn shards_dir(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    out.with_file_name(format!("{name}.shards"))
}

pub(crate) fn sweep_part_path(dir: &Path, k: usize, n: usize) -> PathBuf {
    dir.join(format!("part-{k}-of-{n}.json"))
}

#[derive(serde::Serialize, serde::Deserialize)]
struct SweepSpecFile {
    spec: gearscope_core::sweep::SweepSpec,
    params_toml: String,
    id: String,
    version: String,
    /// The sweep's output directory (written by the merge), and whether it may replace one
    /// there (the `--force` of the command that claimed the shards).
    out: PathBuf,
    #[serde(default)]
    replace_out: bool,
}

/// One shard's points: each file's rows of these points, and their diverged points.
#[derive(serde::Serialize, serde::Deserialize)]
struct SweepPart {
    id: String,
    shard: usize,
    of: usize,
    indices: Vec<usize>,
    tables: Vec<gearscope_core::output::SweepTable>,
    /// The points' full spectra, in `indices` order, when the spec asks for them.
    #[serde(default)]
    spectra: Option<Vec<gearscope_core::output::PointSpectra>>,
    diverged: Vec<(usize, serde_json::Value)>,
    elapsed_s: f64,
}

/// A part on disk: the part's JSON as one string, with its FNV-1a 64 and the spec id, so that
/// a part changed or damaged on disk is told from a sound one and never merged.
#[derive(serde::Serialize, serde::Deserialize)]
struct SweepPartFile {
    id: String,
    fnv1a64: String,
    part: String,
}

fn part_file_bytes(part: &SweepPart) -> Result<Vec<u8>> {
    let part_text = serde_json::to_string(part)?;
    let file = SweepPartFile {
        id: part.id.clone(),
        fnv1a64: format!(
            "{:016x}",
            gearscope_core::files::Fnv1a64::of(part_text.as_bytes())
        ),
        part: part_text,
    };
    Ok(serde_json::to_vec(&file)?)
}

/// The part in a part file's bytes, or what is wrong with it.
fn read_part(bytes: &[u8]) -> std::result::Result<SweepPart, String> {
    let unreadable = |e: serde_json::Error| {
        format!(
            "not a part this version writes (at line {}, column {})",
            e.line(),
            e.column()
        )
    };
    let file: SweepPartFile = serde_json::from_slice(bytes).map_err(unreadable)?;
    let sum = gearscope_core::files::Fnv1a64::of(file.part.as_bytes());
    if format!("{sum:016x}") != file.fnv1a64 {
        return Err("its checksum does not match: changed or damaged".into());
    }
    let part: SweepPart = serde_json::from_str(&file.part).map_err(unreadable)?;
    if part.id != file.id {
        return Err("its two spec ids differ: changed or damaged".into());
    }
    Ok(part)
}

fn sweep_id(spec: &gearscope_core::sweep::SweepSpec, p: &Params) -> String {
    let text = serde_json::json!({
        "spec": spec,
        "params": p.to_toml_string(),
        "version": env!("CARGO_PKG_VERSION"),
    })
    .to_string();
    format!(
        "{:016x}",
        gearscope_core::files::Fnv1a64::of(text.as_bytes())
    )
}

pub(crate) fn sweep_spec_of(
    a: &crate::cli::SweepArgs,
    p: &Params,
) -> Result<gearscope_core::sweep::SweepSpec> {
    use gearscope_core::sweep::SweepSpec;
    Ok(SweepSpec {
        down: a.down,
        continue_state: a.continue_state,
        waterfall_max_mesh_order: a.max_mesh_order,
        full_spectra: a.full_spectra,
        ..run_rules(&a.run, p, SweepSpec::new(&a.param, a.from, a.to, a.points))?
    })
}

/// Makes `dir` the shard directory of this sweep, under its claim, which it returns (as
/// [`super::map::claim_dir`] for maps; unlike it, a spec file that cannot be read counts as
/// none, one that does not parse as another sweep's). `force` replaces another sweep's shards,
/// never while one of them runs, removing only the files shards write; a directory with
/// files but no spec file is refused.
pub(crate) fn claim_sweep_dir(
    dir: &Path,
    out: &Path,
    spec: &gearscope_core::sweep::SweepSpec,
    p: &Params,
    force: bool,
) -> Result<LockGuard> {
    let id = sweep_id(spec, p);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let claim = claim_lock(dir)?;
    let path = dir.join(SWEEP_SPEC_FILE);
    if let Ok(text) = std::fs::read_to_string(&path) {
        let old: Option<SweepSpecFile> = serde_json::from_str(&text).ok();
        match old {
            Some(old) if old.id == id => return Ok(claim),
            _ if force => {
                refuse_live_shards(dir, dir)?;
                clear_sweep_shards(dir)?;
            }
            _ => bail!(
                "{} holds the shards of another sweep: choose another --out, or pass --force to replace them",
                dir.display()
            ),
        }
    } else {
        refuse_foreign(dir, SWEEP_SPEC_FILE, "sweep's shard directory")?;
    }
    let file = SweepSpecFile {
        spec: spec.clone(),
        params_toml: p.to_toml_string(),
        id,
        version: env!("CARGO_PKG_VERSION").into(),
        out: out.to_path_buf(),
        replace_out: force,
    };
    write_atomic(&path, serde_json::to_string_pretty(&file)?.as_bytes())?;
    Ok(claim)
}

/// Removes what the shards of a sweep write into their directory (for `--force` over another
/// sweep's shards); a user's own files stay.
fn clear_sweep_shards(dir: &Path) -> Result<()> {
    for e in std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .flatten()
    {
        let name = e.file_name().to_string_lossy().into_owned();
        let shards = name == SWEEP_SPEC_FILE
            || name == "merged.json"
            || (name.starts_with("part-") && name.ends_with(".json"))
            || name.starts_with(".lock-");
        if shards {
            std::fs::remove_file(e.path())
                .with_context(|| format!("removing {}", e.path().display()))?;
        }
    }
    Ok(())
}

/// `sweep --shard K/N`: computes shard K's points and writes its part.
pub(crate) fn sweep_shard(
    a: &crate::cli::SweepArgs,
    p: &Params,
    spec: &gearscope_core::sweep::SweepSpec,
    shard: &str,
) -> Result<ExitCode> {
    let (k, n) = parse_shard(shard)?;
    if spec.continue_state {
        bail!("a sweep with --continue-state is one chain of states and cannot be split into shards: leave out --shard, or map with --continuation");
    }
    // One canonical place: `./s/../s` and `s` share one shard directory, `s.shards`.
    let out = canonical_path(&a.out)?;
    if let Some(parent) = out.parent() {
        if !parent.is_dir() {
            bail!(
                "{}: the directory {} does not exist",
                out.display(),
                parent.display()
            );
        }
    }
    let dir = shards_dir(&out);
    // A shard never replaces the shards of another sweep (its siblings may be writing);
    // `slurm sweep --force` claims the directory before any shard starts.
    let claimed = dir.join(SWEEP_SPEC_FILE).exists();
    let claim = claim_sweep_dir(&dir, &out, spec, p, a.output.force && !claimed)?;
    // One process per shard, its lock taken under the claim: a replacement of the shards sees
    // it once the claim is let go.
    let lock = LockGuard::take(&dir.join(format!(".lock-{k}-of-{n}.pid")), &dir)?;
    drop(claim);
    let cases = spec.point_cases(p)?;
    // Longest run first to the least loaded shard (ties: lower index), the same everywhere.
    let cost: Vec<f64> = cases.iter().map(|c| spec.case_steps(c)).collect();
    let mut order: Vec<usize> = (0..cases.len()).collect();
    order.sort_by(|&x, &y| cost[y].total_cmp(&cost[x]).then(x.cmp(&y)));
    let mut load = vec![0.0f64; n];
    let mut mine = Vec::new();
    for i in order {
        let s = (0..n)
            .min_by(|&x, &y| load[x].total_cmp(&load[y]).then(x.cmp(&y)))
            .unwrap_or(0);
        load[s] += cost[i];
        if s == k {
            mine.push(i);
        }
    }
    mine.sort_unstable();
    let bar = super::progress::bar(mine.len() as u64, "points");
    let start = std::time::Instant::now();
    let my_cases: Vec<_> = mine.iter().map(|&i| cases[i].clone()).collect();
    let points: Result<Vec<_>, _> =
        gearscope_core::sweep::run_independent(spec, &my_cases, None, &|| bar.inc(1))
            .into_iter()
            .collect();
    bar.finish_and_clear();
    let result = points.map_err(anyhow::Error::from).and_then(|points| {
        let tables = gearscope_core::output::sweep_tables(spec, &points)?;
        let diverged = mine
            .iter()
            .zip(&points)
            .filter_map(|(&i, pt)| {
                gearscope_core::output::sweep_diverged(std::slice::from_ref(pt))
                    .pop()
                    .map(|d| (i, d))
            })
            .collect();
        let part = SweepPart {
            id: sweep_id(spec, p),
            shard: k,
            of: n,
            indices: mine.clone(),
            tables,
            spectra: gearscope_core::output::sweep_spectra(spec, &points),
            diverged,
            elapsed_s: start.elapsed().as_secs_f64(),
        };
        write_atomic(&sweep_part_path(&dir, k, n), &part_file_bytes(&part)?)
    });
    drop(lock);
    result?;
    eprintln!(
        "shard {k}/{n}: {} points in {:.2} s -> {}; when every shard is done, run `gearscope merge {}`",
        mine.len(),
        start.elapsed().as_secs_f64(),
        sweep_part_path(&dir, k, n).display(),
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Joins a sweep's shards (in `dir`) into its output set, the files one run writes; returns
/// the diverged points.
pub(crate) fn merge_sweep(dir: &Path) -> Result<usize> {
    // Under the directory's claim, as a map's merge: a shard run with --force clearing the
    // directory meanwhile would otherwise race the merge's own clean-up of damaged parts.
    let _claim = claim_lock(dir)?;
    let path = dir.join(SWEEP_SPEC_FILE);
    let file: SweepSpecFile = serde_json::from_str(
        &std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?,
    )
    .with_context(|| format!("{} is not a sweep spec of this version", path.display()))?;
    let p = Params::from_toml_str(&file.params_toml)?;
    // Say what differs: the version, or (same version) the id the file names.
    if file.version != env!("CARGO_PKG_VERSION") {
        bail!(
            "{} was written by gearscope {}; this is {}: rerun the shards with this version",
            path.display(),
            file.version,
            env!("CARGO_PKG_VERSION")
        );
    }
    let id = sweep_id(&file.spec, &p);
    if id != file.id {
        bail!(
            "{}: its spec and parameters have the id {id}, not the {} it names (the file was changed): rerun the shards",
            path.display(),
            file.id
        );
    }
    let mut ns = std::collections::BTreeSet::new();
    for e in std::fs::read_dir(dir)?.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if let Some(n) = name
            .strip_prefix("part-")
            .and_then(|r| r.strip_suffix(".json"))
            .and_then(|r| r.split_once("-of-"))
            .and_then(|(_, n)| n.parse::<usize>().ok())
        {
            ns.insert(n);
        }
    }
    let n = match ns.len() {
        0 => bail!("{} holds no shards yet", dir.display()),
        1 => ns.iter().next().copied().unwrap_or(1),
        _ => bail!(
            "{} holds shards of different counts ({ns:?}): remove the stale ones",
            dir.display()
        ),
    };
    let points = file.spec.points;
    let mut tables: Vec<gearscope_core::output::SweepTable> = Vec::new();
    let mut filled = vec![false; points];
    let mut diverged: Vec<(usize, serde_json::Value)> = Vec::new();
    let mut spectra: Vec<Option<gearscope_core::output::PointSpectra>> = vec![None; points];
    let mut missing = Vec::new();
    let mut damaged = Vec::new();
    for k in 0..n {
        let path = sweep_part_path(dir, k, n);
        let text = match std::fs::read(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                missing.push(k);
                continue;
            }
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        let part = match read_part(&text) {
            Ok(part) => part,
            Err(why) => {
                // Dropped, so that a rerun of the shard (or `slurm sweep --missing-only`)
                // computes it again.
                let _ = std::fs::remove_file(&path);
                damaged.push(format!("{k} ({}: {why}; removed)", path.display()));
                continue;
            }
        };
        if part.id != file.id {
            bail!(
                "shard {k}/{n} belongs to another sweep (spec id {}, this one {}): rerun it",
                part.id,
                file.id
            );
        }
        if tables.is_empty() {
            tables = part
                .tables
                .iter()
                .map(|t| gearscope_core::output::SweepTable {
                    name: t.name.clone(),
                    header: t.header.clone(),
                    blocks: vec![String::new(); points],
                })
                .collect();
        }
        if part.tables.len() != tables.len() {
            bail!("shard {k}/{n} has other files than the first shard");
        }
        for (t, pt) in tables.iter_mut().zip(part.tables) {
            if t.name != pt.name || t.header != pt.header {
                bail!("shard {k}/{n} has other files than the first shard");
            }
            for (&i, b) in part.indices.iter().zip(pt.blocks) {
                if let Some(slot) = t.blocks.get_mut(i) {
                    *slot = b;
                }
            }
        }
        if file.spec.full_spectra {
            let blocks = part.spectra.unwrap_or_default();
            if blocks.len() != part.indices.len() {
                bail!("shard {k}/{n} lacks its points' spectra: rerun it");
            }
            for (&i, b) in part.indices.iter().zip(blocks) {
                if let Some(slot) = spectra.get_mut(i) {
                    *slot = Some(b);
                }
            }
        }
        for &i in &part.indices {
            if let Some(f) = filled.get_mut(i) {
                *f = true;
            }
        }
        diverged.extend(part.diverged);
    }
    if !missing.is_empty() || !damaged.is_empty() {
        bail!(
            "the sweep in {} is not complete: shards missing: [{}] ({} of {n}); damaged: [{}] ({} of {n}); rerun them with --shard K/{n} (or `gearscope slurm sweep ... --missing-only`)",
            dir.display(),
            gearscope_core::params::echo_indices(&missing),
            missing.len(),
            gearscope_core::params::echo_list(&damaged),
            damaged.len()
        );
    }
    if let Some(i) = filled.iter().position(|f| !f) {
        bail!("point {i} is in no shard: the shards do not cover the sweep");
    }
    diverged.sort_by_key(|(i, _)| *i);
    let diverged: Vec<serde_json::Value> = diverged.into_iter().map(|(_, d)| d).collect();
    // An output the shards' own earlier merge wrote (the checksum of its sweep.json is in the
    // marker) is replaced; anything else, such as a sweep written there since, only with the
    // --force the shards were claimed with.
    let marker = dir.join("merged.json");
    let manifest_sum = |out: &Path| {
        std::fs::read(out.join("sweep.json"))
            .ok()
            .map(|b| format!("{:016x}", gearscope_core::files::Fnv1a64::of(&b)))
    };
    let earlier = std::fs::read_to_string(&marker)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|m| {
            m["id"] == file.id.as_str()
                && m["sweep_json_fnv1a64"].as_str().is_some()
                && m["sweep_json_fnv1a64"].as_str().map(String::from) == manifest_sum(&file.out)
        });
    if !earlier && !file.replace_out && file.out.exists() {
        bail!(
            "{} exists and is not this sweep's earlier merge (it was written since, by another run): the merge does not replace it; move it away or remove it, then merge again",
            file.out.display()
        );
    }
    let set = gearscope_core::files::OutputSet::create(
        &file.out,
        WritePolicy {
            force: file.replace_out || earlier,
        },
        "sweep.json",
    )?;
    let spectra: Option<Vec<_>> = if file.spec.full_spectra {
        spectra.into_iter().collect()
    } else {
        None
    };
    gearscope_core::output::write_sweep_tables(
        set,
        &file.spec,
        &tables,
        spectra.as_deref(),
        &diverged,
    )?;
    write_atomic(
        &marker,
        serde_json::json!({
            "id": file.id,
            "out": file.out,
            "sweep_json_fnv1a64": manifest_sum(&file.out),
        })
        .to_string()
        .as_bytes(),
    )?;
    eprintln!("{points} points from {n} shards -> {}", file.out.display());
    Ok(diverged.len())
}
