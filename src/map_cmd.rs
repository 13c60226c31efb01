//! `gearscope map`, `merge`, `slurm map` and `slurm sweep`: regime maps and sweeps on one
//! machine, in shards, and as Slurm job arrays.
//!
//! A map directory holds `map-spec.json` (the spec, the parameters and their identity),
//! `parts/` (per shard K of N: `cells-K-of-N.csv`, the journal of finished cells, and
//! `done-K-of-N.json` once the shard is complete) and, once every shard is done, the results:
//! `map.csv`, `map.json` and the PNG figures. A single-machine map is shard 0 of 1 followed by
//! the merge, so both paths write the same bytes.

use crate::cli::{MapArgs, MergeArgs, SlurmArgs, SlurmMapArgs, SlurmSweepArgs};
use anyhow::{bail, Context, Result};
use gearscope_core::files::{commit_all, AtomicFile, WritePolicy};
use gearscope_core::map::{self, MapAxis, MapSpec};
use gearscope_core::params::Params;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const SPEC_FILE: &str = "map-spec.json";

/// The spec file's content: what makes two runs the same map.
#[derive(serde::Serialize, serde::Deserialize)]
struct SpecFile {
    spec: MapSpec,
    params_toml: String,
    id: String,
    version: String,
}

/// "K/N" with 0 <= K < N.
fn parse_shard(s: &str) -> Result<(usize, usize)> {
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

fn spec_of(a: &MapArgs, p: &Params) -> Result<MapSpec> {
    let run = crate::run_rules(
        &a.run,
        p,
        gearscope_core::sweep::SweepSpec::new(gearscope_core::sweep::OMEGA, 1.0, 1.0, 1),
    )?;
    Ok(MapSpec {
        x: MapAxis {
            key: a.x.clone(),
            from: a.x_from,
            to: a.x_to,
            n: a.nx,
            log: a.x_log,
        },
        y: MapAxis {
            key: a.y.clone(),
            from: a.y_from,
            to: a.y_to,
            n: a.ny,
            log: a.y_log,
        },
        continuation: a.continuation,
        run,
    })
}

fn part_path(dir: &Path, what: &str, k: usize, n: usize, ext: &str) -> PathBuf {
    dir.join("parts").join(format!("{what}-{k}-of-{n}.{ext}"))
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path, WritePolicy { force: true })?;
    f.write_all(bytes)
        .with_context(|| format!("writing {}", path.display()))?;
    f.commit()?;
    Ok(())
}

/// Reads the directory's spec file, if any.
fn read_spec_file(dir: &Path) -> Result<Option<SpecFile>> {
    let path = dir.join(SPEC_FILE);
    match std::fs::read_to_string(&path) {
        Ok(text) => Ok(Some(serde_json::from_str(&text).with_context(|| {
            format!("{} is not a map spec of this version", path.display())
        })?)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
    }
}

/// Everything a map directory holds (for --force over a map of another spec).
fn clear_map_dir(dir: &Path) -> Result<()> {
    let _ = std::fs::remove_dir_all(dir.join("parts"));
    for name in [
        SPEC_FILE,
        "map.csv",
        "map.json",
        "map-impact.png",
        "map-motion.png",
        "map-lle.png",
        "map-rms.png",
    ] {
        match std::fs::remove_file(dir.join(name)) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(e).with_context(|| format!("removing {}", dir.join(name).display()))
            }
        }
    }
    Ok(())
}

/// Makes `dir` the directory of this map: creates it with its spec file, or checks that the
/// spec file there is this map's. A map of another spec is refused, or with `force` removed.
fn claim_dir(dir: &Path, spec: &MapSpec, p: &Params, id: &str, force: bool) -> Result<()> {
    std::fs::create_dir_all(dir.join("parts"))
        .with_context(|| format!("creating {}", dir.join("parts").display()))?;
    match read_spec_file(dir)? {
        Some(old) if old.id == id => return Ok(()),
        Some(old) if force => {
            eprintln!("{} held a map of another spec ({}): replaced", dir.display(), old.id);
            clear_map_dir(dir)?;
            std::fs::create_dir_all(dir.join("parts"))?;
        }
        Some(old) => bail!(
            "{} holds a map of another spec (id {}, this one {}; have the spec or the parameters changed?): choose a new directory, or replace it with `map --force` (without --shard) or `slurm map --force`",
            dir.display(),
            old.id,
            id
        ),
        None => {}
    }
    let file = SpecFile {
        spec: spec.clone(),
        params_toml: p.to_toml_string(),
        id: id.to_string(),
        version: env!("CARGO_PKG_VERSION").into(),
    };
    write_atomic(
        &dir.join(SPEC_FILE),
        serde_json::to_string_pretty(&file)?.as_bytes(),
    )
}

pub(crate) fn map(a: MapArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let spec = spec_of(&a, &p)?;
    let (k, n) = match &a.shard {
        Some(s) => parse_shard(s)?,
        None => (0, 1),
    };
    // Every check before anything is created on disk.
    spec.validate(&p, a.force)?;
    let id = spec.id(&p);
    let dir = &a.out;
    if dir.exists() && !dir.is_dir() {
        bail!("{} exists and is not a directory", dir.display());
    }
    if let Some(parent) = dir.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !parent.is_dir() {
            bail!(
                "{}: the directory {} does not exist",
                dir.display(),
                parent.display()
            );
        }
    }
    // A shard never replaces what is there: its siblings may be writing into the directory
    // (`slurm map` and a single run claim it before any work).
    claim_dir(dir, &spec, &p, &id, a.force && n == 1)?;
    if let Some(m) = shard_count(dir)?.filter(|&m| m != n) {
        bail!(
            "{} holds the parts of a map in {m} shards: run this one as --shard K/{m}, or remove {}",
            dir.display(),
            dir.join("parts").display()
        );
    }
    // One process per shard: a second one into the same shard is refused.
    let lock = part_path(dir, ".lock", k, n, "pid");
    gearscope_core::files::take_lock(&lock, dir)?;
    let result = run_shard(&p, &spec, &id, dir, k, n);
    let _ = std::fs::remove_file(&lock);
    gearscope_core::files::forget_temporary(&lock);
    let diverged = result?;
    if n > 1 {
        // A complete shard succeeded, diverged cells or not (they are results of the map):
        // its job must count as done so that a dependent merge runs, and the merge reports
        // them.
        eprintln!(
            "shard {k}/{n} complete ({diverged} diverged cells) -> {}; when every shard is, run `gearscope merge {}`",
            part_path(dir, "cells", k, n, "csv").display(),
            dir.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    merge_dir(dir, a.no_figures)?;
    Ok(if diverged > 0 {
        ExitCode::from(crate::EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    })
}

/// Computes the missing cells of shard k of n; returns the number of diverged cells.
fn run_shard(
    p: &Params,
    spec: &MapSpec,
    id: &str,
    dir: &Path,
    k: usize,
    n: usize,
) -> Result<usize> {
    let journal = part_path(dir, "cells", k, n, "csv");
    let done_path = part_path(dir, "done", k, n, "json");
    let header = spec.header();
    let existing = match std::fs::read_to_string(&journal) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", journal.display())),
    };
    let have = map::journal_rows(spec, &existing);
    let mut done_cells = vec![false; spec.cells()];
    for (c, _) in &have {
        done_cells[*c] = true;
    }
    let mine = map::shard_units(spec, p, n).swap_remove(k);
    let total: usize = mine.iter().map(|u| u.len()).sum();
    let todo: Vec<Vec<usize>> = mine
        .into_iter()
        .filter(|u| !u.iter().all(|&c| done_cells[c]))
        .collect();
    let todo_cells: usize = todo.iter().map(|u| u.len()).sum();
    // The journal again with its whole rows only (a torn last line from a kill dropped), then
    // appended to batch by batch.
    {
        let mut text = String::with_capacity(existing.len());
        text.push_str(&header);
        text.push('\n');
        for (_, r) in &have {
            text.push_str(r);
            text.push('\n');
        }
        write_atomic(&journal, text.as_bytes())?;
    }
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&journal)
        .with_context(|| format!("opening {}", journal.display()))?;
    if todo_cells < total {
        eprintln!(
            "resuming: {} of {} cells of shard {k}/{n} already done",
            total - todo_cells,
            total
        );
    }
    let bar = indicatif::ProgressBar::new(todo_cells as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} cells ({per_sec}, {eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let mut diverged = have.iter().filter(|(_, r)| r.ends_with(",true")).count();
    map::run_units(p, spec, &todo, None, &|| bar.inc(1), &mut |rows| {
        let mut text = String::new();
        for (_, r) in rows {
            text.push_str(r);
            text.push('\n');
            diverged += usize::from(r.ends_with(",true"));
        }
        file.write_all(text.as_bytes())
            .and_then(|_| file.sync_data())
            .map_err(|e| map::MapError::Parts(format!("writing {}: {e}", journal.display())))
    })?;
    bar.finish_and_clear();
    let elapsed = start.elapsed().as_secs_f64();
    let done = serde_json::json!({
        "id": id,
        "shard": k,
        "of": n,
        "cells": total,
        "computed_now": todo_cells,
        "elapsed_s": elapsed,
        "threads": rayon::current_num_threads(),
        "version": env!("CARGO_PKG_VERSION"),
        "commit": crate::figures_commit(),
        "host": std::env::var("HOSTNAME").unwrap_or_default(),
    });
    write_atomic(&done_path, serde_json::to_string_pretty(&done)?.as_bytes())?;
    eprintln!(
        "{todo_cells} cells in {elapsed:.2} s ({:.3} s a cell on {} threads)",
        elapsed / todo_cells.max(1) as f64,
        rayon::current_num_threads()
    );
    Ok(diverged)
}

pub(crate) fn merge(a: MergeArgs) -> Result<ExitCode> {
    // A map directory, a sweep's shard directory, or a sweep's output (its shards beside it).
    let diverged = if a.dir.join(SPEC_FILE).exists() {
        merge_dir(&a.dir, a.no_figures)?
    } else if a.dir.join(SWEEP_SPEC_FILE).exists() {
        merge_sweep(&a.dir)?
    } else if shards_dir(&a.dir).join(SWEEP_SPEC_FILE).exists() {
        merge_sweep(&shards_dir(&a.dir))?
    } else {
        bail!(
            "{} holds no map ({SPEC_FILE}) and no sweep shards ({SWEEP_SPEC_FILE})",
            a.dir.display()
        );
    };
    Ok(if diverged > 0 {
        ExitCode::from(crate::EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    })
}

/// The shards a directory's parts name: Some(N) when they agree on one N.
fn shard_count(dir: &Path) -> Result<Option<usize>> {
    let mut ns = std::collections::BTreeSet::new();
    let parts = dir.join("parts");
    let entries = match std::fs::read_dir(&parts) {
        Ok(e) => e,
        Err(_) => return Ok(None),
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if let Some(rest) = name
            .strip_prefix("cells-")
            .or_else(|| name.strip_prefix("done-"))
        {
            let stem = rest.rsplit_once('.').map_or(rest, |(s, _)| s);
            if let Some((_, n)) = stem.split_once("-of-") {
                if let Ok(n) = n.parse::<usize>() {
                    ns.insert(n);
                }
            }
        }
    }
    if ns.len() > 1 {
        bail!(
            "{} holds parts of different shard counts ({:?}): remove the stale ones",
            parts.display(),
            ns
        );
    }
    Ok(ns.into_iter().next())
}

/// Joins the parts of `dir` into map.csv, map.json and the figures; returns the diverged
/// cells.
fn merge_dir(dir: &Path, no_figures: bool) -> Result<usize> {
    let Some(file) = read_spec_file(dir)? else {
        bail!("{} holds no map ({} is missing)", dir.display(), SPEC_FILE);
    };
    let p = Params::from_toml_str(&file.params_toml)
        .with_context(|| format!("the parameters in {}", dir.join(SPEC_FILE).display()))?;
    let spec = file.spec;
    if spec.id(&p) != file.id || file.version != env!("CARGO_PKG_VERSION") {
        bail!(
            "{} was written by gearscope {} (spec id {}); this is {}: rerun the map with this version",
            dir.join(SPEC_FILE).display(),
            file.version,
            file.id,
            env!("CARGO_PKG_VERSION")
        );
    }
    let Some(n) = shard_count(dir)? else {
        bail!("{} holds no parts yet", dir.join("parts").display());
    };
    let mut missing = Vec::new();
    let mut unfinished = Vec::new();
    let mut rows = Vec::new();
    let mut timings = Vec::new();
    for k in 0..n {
        let journal = part_path(dir, "cells", k, n, "csv");
        let done = part_path(dir, "done", k, n, "json");
        let done: Option<serde_json::Value> = std::fs::read_to_string(&done)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        match (&done, std::fs::read_to_string(&journal)) {
            (Some(d), Ok(text)) if d["id"] == file.id.as_str() => {
                rows.extend(map::journal_rows(&spec, &text).into_iter().map(|(_, r)| r));
                timings.push(d.clone());
            }
            (Some(d), _) if d["id"] != file.id.as_str() => bail!(
                "shard {k}/{n} belongs to another map (spec id {}, this one {}): rerun it",
                d["id"],
                file.id
            ),
            (None, Ok(text)) => unfinished.push(format!(
                "{k} ({} cells so far)",
                map::journal_rows(&spec, &text).len()
            )),
            _ => missing.push(k.to_string()),
        }
    }
    if !missing.is_empty() || !unfinished.is_empty() {
        bail!(
            "the map in {} is not complete: shards missing: [{}]; unfinished or failed: [{}] (of {n}); rerun them with --shard K/{n} (or `gearscope slurm map ... --missing-only`)",
            dir.display(),
            missing.join(", "),
            unfinished.join(", ")
        );
    }
    let csv = map::merge_rows(&spec, rows)?;
    let (impacts, diverged) = map::impact_counts(&spec, &csv);
    let meta = serde_json::json!({
        "spec": spec,
        "id": file.id,
        "params": p,
        "version": env!("CARGO_PKG_VERSION"),
        "commit": crate::figures_commit(),
        "cells": spec.cells(),
        "diverged": diverged,
        "impact_counts": { "none": impacts[0], "single": impacts[1], "double": impacts[2] },
        "shards": timings,
        "cell_seconds_total": timings.iter().filter_map(|t| t["elapsed_s"].as_f64()).sum::<f64>(),
        "impact_definition": gearscope_core::analysis::IMPACT_DEFINITION_NOTE,
        "columns": "cell = iy*nx + ix; rms_* about the mean over the steady window; delta_amplitude_* from its spectrum; empty where a cell diverged",
    });
    let file = |name: &str, bytes: &[u8]| -> Result<AtomicFile> {
        let path = dir.join(name);
        let mut f = AtomicFile::create(&path, WritePolicy { force: true })?;
        f.write_all(bytes)
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(f)
    };
    commit_all(vec![
        file("map.csv", csv.as_bytes())?,
        file("map.json", serde_json::to_string_pretty(&meta)?.as_bytes())?,
    ])?;
    // The figures after the results are on disk: a renderer that fails loses no cell.
    if !no_figures {
        let figures = render_map_figures(&spec, &csv).with_context(|| {
            format!(
                "{} and map.json are written; rendering the figures failed (rerun `gearscope merge {}` where a renderer works, or pass --no-figures)",
                dir.join("map.csv").display(),
                dir.display()
            )
        })?;
        let pngs = figures
            .iter()
            .map(|(name, png)| file(&format!("{name}.png"), png))
            .collect::<Result<Vec<_>>>()?;
        commit_all(pngs)?;
    }
    eprintln!(
        "{} cells ({} none, {} single, {} double impact{}) -> {}",
        spec.cells(),
        impacts[0],
        impacts[1],
        impacts[2],
        if diverged > 0 {
            format!(", {diverged} diverged")
        } else {
            String::new()
        },
        dir.join("map.csv").display()
    );
    Ok(diverged)
}

/// The map figures as PNG bytes, at 1280×900.
fn render_map_figures(spec: &MapSpec, csv: &str) -> Result<Vec<(&'static str, Vec<u8>)>> {
    use gearscope::figures::scene::{render_scene, SceneRenderer};
    let gpu = gearscope_render::GpuContext::new_headless()?;
    let format = gearscope_render::PassFormat::figure(gpu.recommended_sample_count());
    let mut renderer = SceneRenderer::new(&gpu, format, 1)?;
    gearscope::figures::map::map_scenes(spec, csv)
        .into_iter()
        .map(|(name, scene)| {
            let img = render_scene(&gpu, &mut renderer, &scene, [1280, 900])?;
            Ok((name, gearscope_render::encode_png(&img)?))
        })
        .collect()
}

pub(crate) fn slurm_map(a: SlurmMapArgs) -> Result<ExitCode> {
    let m = &a.map;
    if m.shard.is_some() {
        bail!("`slurm map` makes the shards itself: leave out --shard");
    }
    check_array(&a.slurm)?;
    let p = m.params.load()?;
    let spec = spec_of(m, &p)?;
    spec.validate(&p, m.force)?;
    let n = a.slurm.array;
    let dir = std::path::absolute(&m.out).with_context(|| format!("{}", m.out.display()))?;
    // The directory is claimed before any task starts, so the tasks never race to replace a
    // map of another spec.
    if !a.slurm.dry_run {
        claim_dir(&dir, &spec, &p, &spec.id(&p), m.force)?;
    }
    let finished = |k: usize| part_path(&dir, "done", k, n, "json").exists();
    let merge_args = format!(
        "merge {}{}",
        shell_quote(&dir.display().to_string()),
        if m.no_figures { " --no-figures" } else { "" }
    );
    let todo: Vec<usize> = (0..n)
        .filter(|&k| !(a.slurm.missing_only && finished(k)))
        .collect();
    if todo.is_empty() {
        eprintln!("every shard of {n} has finished: merging");
        merge_dir(&dir, m.no_figures)?;
        return Ok(ExitCode::SUCCESS);
    }
    submit_array(
        &a.slurm,
        "map",
        &dir,
        &dir.join("slurm"),
        &todo,
        &merge_args,
    )
}

pub(crate) fn slurm_sweep(a: SlurmSweepArgs) -> Result<ExitCode> {
    let w = &a.sweep;
    if w.shard.is_some() {
        bail!("`slurm sweep` makes the shards itself: leave out --shard");
    }
    if w.continue_state {
        bail!("a sweep with --continue-state is one chain of states and cannot be split into shards: run it as one job, or map with --continuation");
    }
    check_array(&a.slurm)?;
    let p = w.params.load()?;
    let spec = sweep_spec_of(w, &p)?;
    spec.validate(&p)?;
    let n = a.slurm.array;
    let out = std::path::absolute(&w.out).with_context(|| format!("{}", w.out.display()))?;
    let shards = shards_dir(&out);
    if !a.slurm.dry_run {
        claim_sweep_dir(&shards, &out, &spec, &p, w.output.force)?;
    }
    let finished = |k: usize| sweep_part_path(&shards, k, n).exists();
    let merge_args = format!("merge {}", shell_quote(&shards.display().to_string()));
    let todo: Vec<usize> = (0..n)
        .filter(|&k| !(a.slurm.missing_only && finished(k)))
        .collect();
    if todo.is_empty() {
        eprintln!("every shard of {n} has finished: merging");
        merge_sweep(&shards)?;
        return Ok(ExitCode::SUCCESS);
    }
    submit_array(
        &a.slurm,
        "sweep",
        &out,
        &shards.join("slurm"),
        &todo,
        &merge_args,
    )
}

fn check_array(a: &SlurmArgs) -> Result<()> {
    if a.array == 0 || a.array > 100_000 {
        bail!(
            "`array` = {} is out of range: allowed 1 to 100000 tasks",
            a.array
        );
    }
    Ok(())
}

/// Writes the array script (`gearscope COMMAND … --out OUT --shard $SLURM_ARRAY_TASK_ID/N`,
/// the shards `todo` of N) and the merge script into `slurm_dir`, and submits them, the merge
/// after every task (`--dependency=afterok`); prints both job ids.
fn submit_array(
    a: &SlurmArgs,
    command: &str,
    out: &Path,
    slurm_dir: &Path,
    todo: &[usize],
    merge_args: &str,
) -> Result<ExitCode> {
    let n = a.array;
    let exe = std::env::current_exe().context("finding the gearscope binary")?;
    // The shard command: this command line without the slurm-only options.
    let args = args_for_shards(command);
    std::fs::create_dir_all(slurm_dir)
        .with_context(|| format!("creating {}", slurm_dir.display()))?;
    let q = |s: &str| shell_quote(s);
    let array = todo
        .iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let shard_script = format!(
        "#!/bin/sh\n# gearscope {command}, one shard per array task (written by `gearscope slurm {command}`)\n#SBATCH --job-name=gearscope-{command}\n#SBATCH --output={log}/shard-%a.out\n#SBATCH --cpus-per-task=1\n# As many threads as the task has CPUs.\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-1}}\"\nexec {exe} {command} {args} --out {out} --shard \"$SLURM_ARRAY_TASK_ID/{n}\"\n",
        log = q(&slurm_dir.display().to_string()),
        exe = q(&exe.display().to_string()),
        args = args.iter().map(|s| q(s)).collect::<Vec<_>>().join(" "),
        out = q(&out.display().to_string()),
    );
    let merge_script = format!(
        "#!/bin/sh\n# gearscope merge, after every shard (written by `gearscope slurm {command}`)\n#SBATCH --job-name=gearscope-merge\n#SBATCH --output={log}/merge.out\nexec {exe} {merge_args}\n",
        log = q(&slurm_dir.display().to_string()),
        exe = q(&exe.display().to_string()),
    );
    let shard_path = slurm_dir.join("shards.sbatch");
    let merge_path = slurm_dir.join("merge.sbatch");
    write_atomic(&shard_path, shard_script.as_bytes())?;
    write_atomic(&merge_path, merge_script.as_bytes())?;
    let extra: Vec<String> = a
        .sbatch_options
        .split_whitespace()
        .map(String::from)
        .collect();
    if a.dry_run {
        println!(
            "sbatch --parsable --array={array} {} {}",
            extra.join(" "),
            shard_path.display()
        );
        println!(
            "sbatch --parsable --dependency=afterok:JOBID {} {}",
            extra.join(" "),
            merge_path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let run = |args: Vec<String>| -> Result<String> {
        let out = std::process::Command::new("sbatch")
            .args(&args)
            .output()
            .context("running sbatch (is Slurm installed and on PATH?)")?;
        if !out.status.success() {
            bail!(
                "sbatch {} failed: {}",
                args.join(" "),
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        // --parsable prints "jobid[;cluster]".
        let text = String::from_utf8_lossy(&out.stdout);
        Ok(text.trim().split(';').next().unwrap_or("").to_string())
    };
    let mut shard_args = vec!["--parsable".to_string(), format!("--array={array}")];
    shard_args.extend(extra.iter().cloned());
    shard_args.push(shard_path.display().to_string());
    let job = run(shard_args)?;
    let mut merge = vec![
        "--parsable".to_string(),
        format!("--dependency=afterok:{job}"),
    ];
    merge.extend(extra.iter().cloned());
    merge.push(merge_path.display().to_string());
    let merge_job = run(merge)?;
    println!("{job} {merge_job}");
    eprintln!(
        "submitted shards {array} of {n} as job {job} and the merge as job {merge_job} (after all of them); logs in {}",
        slurm_dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The options of this command line (`gearscope slurm COMMAND ARGS`) for the shard command,
/// without `--out` and the slurm-only options.
fn args_for_shards(command: &str) -> Vec<String> {
    // A non-UTF-8 argument goes through lossily here, and is then refused by the shard's own
    // parsing, loudly, rather than panicking now.
    let argv: Vec<String> = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let start = argv
        .iter()
        .position(|a| a == "slurm")
        .and_then(|i| {
            argv[i..]
                .iter()
                .position(|a| a == command)
                .map(|j| i + j + 1)
        })
        .unwrap_or(argv.len());
    let mut out = Vec::new();
    let mut it = argv[start..].iter();
    while let Some(a) = it.next() {
        let (name, inline) = match a.split_once('=') {
            Some((n, _)) if n.starts_with("--") => (n, true),
            _ => (a.as_str(), false),
        };
        match name {
            "--out" | "--array" | "--sbatch-options" => {
                if !inline {
                    it.next();
                }
            }
            "--dry-run" | "--missing-only" => {}
            _ => out.push(a.clone()),
        }
    }
    out
}

// --- sweeps in shards -----------------------------------------------------------------------

const SWEEP_SPEC_FILE: &str = "sweep-spec.json";

/// The shards of a sweep into OUT live beside it, in OUT.shards (OUT itself is written whole
/// by the merge, as one set).
fn shards_dir(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    out.with_file_name(format!("{name}.shards"))
}

fn sweep_part_path(dir: &Path, k: usize, n: usize) -> PathBuf {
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

fn sweep_spec_of(
    a: &crate::cli::SweepArgs,
    p: &Params,
) -> Result<gearscope_core::sweep::SweepSpec> {
    use gearscope_core::sweep::SweepSpec;
    Ok(SweepSpec {
        down: a.down,
        continue_state: a.continue_state,
        waterfall_max_mesh_order: a.max_mesh_order,
        ..crate::run_rules(&a.run, p, SweepSpec::new(&a.param, a.from, a.to, a.points))?
    })
}

/// Makes `dir` the shard directory of this sweep (as [`claim_dir`] for maps).
fn claim_sweep_dir(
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
fn merge_sweep(dir: &Path) -> Result<usize> {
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
    gearscope_core::output::write_sweep_tables(set, &file.spec, &tables, &diverged)?;
    write_atomic(
        &marker,
        serde_json::json!({ "id": file.id, "out": file.out })
            .to_string()
            .as_bytes(),
    )?;
    eprintln!("{points} points from {n} shards -> {}", file.out.display());
    Ok(diverged.len())
}

/// `s` quoted for sh.
fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
