//! `gearscope sweep`: ω or any parameter swept, on one machine or in shards: `sweep --shard
//! K/N` writes a cost-balanced share of the points, each file's rows of them, to OUT.shards;
//! `gearscope merge` writes OUT from the shards as one set, the bytes one run writes.

use super::common::run_rules;
use super::shards::{parse_shard, write_atomic};
use crate::cli::SweepArgs;
use crate::EXIT_DIVERGED;
use anyhow::{bail, Context, Result};
use gearscope_core::files::WritePolicy;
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
    let bar = indicatif::ProgressBar::new(spec.points as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} points ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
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

/// Makes `dir` the shard directory of this sweep (as [`super::map::claim_dir`] for maps; unlike
/// it, a spec file that cannot be read counts as none, one that does not parse as another
/// sweep's, and `force` removes the whole directory).
pub(crate) fn claim_sweep_dir(
    dir: &Path,
    out: &Path,
    spec: &gearscope_core::sweep::SweepSpec,
    p: &Params,
    force: bool,
) -> Result<()> {
    let id = sweep_id(spec, p);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(SWEEP_SPEC_FILE);
    if let Ok(text) = std::fs::read_to_string(&path) {
        let old: Option<SweepSpecFile> = serde_json::from_str(&text).ok();
        match old {
            Some(old) if old.id == id => return Ok(()),
            _ if force => {
                std::fs::remove_dir_all(dir)
                    .with_context(|| format!("removing {}", dir.display()))?;
                std::fs::create_dir_all(dir)?;
            }
            _ => bail!(
                "{} holds the shards of another sweep: choose another --out, or pass --force to replace them",
                dir.display()
            ),
        }
    }
    let file = SweepSpecFile {
        spec: spec.clone(),
        params_toml: p.to_toml_string(),
        id,
        version: env!("CARGO_PKG_VERSION").into(),
        out: out.to_path_buf(),
        replace_out: force,
    };
    write_atomic(&path, serde_json::to_string_pretty(&file)?.as_bytes())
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
    let out = std::path::absolute(&a.out).with_context(|| format!("{}", a.out.display()))?;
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
    claim_sweep_dir(&dir, &out, spec, p, a.output.force && !claimed)?;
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
    let lock = dir.join(format!(".lock-{k}-of-{n}.pid"));
    gearscope_core::files::take_lock(&lock, &dir)?;
    let bar = indicatif::ProgressBar::new(mine.len() as u64);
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
        write_atomic(&sweep_part_path(&dir, k, n), &serde_json::to_vec(&part)?)
    });
    let _ = std::fs::remove_file(&lock);
    gearscope_core::files::forget_temporary(&lock);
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
    let path = dir.join(SWEEP_SPEC_FILE);
    let file: SweepSpecFile = serde_json::from_str(
        &std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?,
    )
    .with_context(|| format!("{} is not a sweep spec of this version", path.display()))?;
    let p = Params::from_toml_str(&file.params_toml)?;
    if sweep_id(&file.spec, &p) != file.id || file.version != env!("CARGO_PKG_VERSION") {
        bail!(
            "{} was written by gearscope {}; this is {}: rerun the shards with this version",
            path.display(),
            file.version,
            env!("CARGO_PKG_VERSION")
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
    for k in 0..n {
        let Ok(text) = std::fs::read(sweep_part_path(dir, k, n)) else {
            missing.push(k.to_string());
            continue;
        };
        let part: SweepPart =
            serde_json::from_slice(&text).with_context(|| format!("reading shard {k}/{n}"))?;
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
    if !missing.is_empty() {
        bail!(
            "the sweep in {} is not complete: shards missing: [{}] (of {n}); rerun them with --shard K/{n} (or `gearscope slurm sweep ... --missing-only`)",
            dir.display(),
            missing.join(", ")
        );
    }
    if let Some(i) = filled.iter().position(|f| !f) {
        bail!("point {i} is in no shard: the shards do not cover the sweep");
    }
    diverged.sort_by_key(|(i, _)| *i);
    let diverged: Vec<serde_json::Value> = diverged.into_iter().map(|(_, d)| d).collect();
    // An output the shards' own earlier merge wrote is replaced; anything else only with the
    // --force the shards were claimed with.
    let marker = dir.join("merged.json");
    let earlier = std::fs::read_to_string(&marker).is_ok_and(|t| t.contains(&file.id));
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
        serde_json::json!({ "id": file.id, "out": file.out })
            .to_string()
            .as_bytes(),
    )?;
    eprintln!("{points} points from {n} shards -> {}", file.out.display());
    Ok(diverged.len())
}
