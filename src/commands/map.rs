//! `gearscope map`: regime maps on one machine and in shards (their merge: [`super::merge`];
//! sweeps in shards: [`super::sweep`]; on Slurm: [`super::slurm`]).
//!
//! A map directory holds `map-spec.json` (the spec, the parameters and their identity),
//! `parts/` (per shard K of N: `cells-K-of-N.csv`, the journal of finished cells, and
//! `done-K-of-N.json` once the shard is complete) and, once every shard is done, the results:
//! `map.csv`, `map.json` and the PNG figures. A single-machine map is shard 0 of 1 followed by
//! the merge, so both paths write the same bytes.

use super::common::run_rules;
use super::shards::{claim_lock, parse_shard, refuse_foreign, refuse_live_shards, write_atomic};
use crate::cli::MapArgs;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{commit_all, follow_links, AtomicFile, LockGuard, WritePolicy};
use gearscope_core::map::{self, MapAxis, MapSpec};
use gearscope_core::output::map_table;
use gearscope_core::params::{echo_indices, echo_list, Params};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub(crate) const SPEC_FILE: &str = "map-spec.json";

/// The spec file's content: what makes two runs the same map.
#[derive(serde::Serialize, serde::Deserialize)]
struct SpecFile {
    spec: MapSpec,
    params_toml: String,
    id: String,
    version: String,
}

pub(crate) fn spec_of(a: &MapArgs, p: &Params) -> Result<MapSpec> {
    let run = run_rules(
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

pub(crate) fn part_path(dir: &Path, what: &str, k: usize, n: usize, ext: &str) -> PathBuf {
    dir.join("parts").join(format!("{what}-{k}-of-{n}.{ext}"))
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

/// Makes `dir` the directory of this map, under its claim ([`claim_lock`], returned: hold it
/// until the shard's own lock is taken): creates it with its spec file, or checks that the
/// spec file there is this map's. A map of another spec is refused, or with `force` replaced,
/// but never while a shard of it runs; a directory with files but no map is refused.
pub(crate) fn claim_dir(
    dir: &Path,
    spec: &MapSpec,
    p: &Params,
    id: &str,
    force: bool,
) -> Result<LockGuard> {
    let dir = &follow_links(dir)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let claim = claim_lock(dir)?;
    let write_spec = || -> Result<()> {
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
    };
    match read_spec_file(dir)? {
        Some(old) if old.id == id => {}
        Some(old) if force => {
            refuse_live_shards(dir, &dir.join("parts"))?;
            eprintln!("{} held a map of another spec ({}): replaced", dir.display(), old.id);
            clear_map_dir(dir)?;
            write_spec()?;
        }
        Some(old) => bail!(
            "{} holds a map of another spec (id {}, this one {}; have the spec or the parameters changed?): choose a new directory, or replace it with `map --force` (without --shard) or `slurm map --force`",
            dir.display(),
            old.id,
            id
        ),
        None => {
            refuse_foreign(dir, SPEC_FILE, "map")?;
            write_spec()?;
        }
    }
    // After the spec file: a kill in between leaves a map that resumes, not a foreign folder.
    std::fs::create_dir_all(dir.join("parts"))
        .with_context(|| format!("creating {}", dir.join("parts").display()))?;
    Ok(claim)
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
    // One canonical place, whatever the spelling (`./d/../d`).
    let dir = &follow_links(&a.out)?;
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
    let claim = claim_dir(dir, &spec, &p, &id, a.force && n == 1)?;
    if let Some(m) = shard_count(dir)?.filter(|&m| m != n) {
        bail!(
            "{} holds the parts of a map in {m} shards: run this one as --shard K/{m}, or remove {}",
            dir.display(),
            dir.join("parts").display()
        );
    }
    // One process per shard: a second one into the same shard is refused. Taken under the
    // claim, so that a replacement of the directory sees it once the claim is let go.
    let lock = LockGuard::take(&part_path(dir, ".lock", k, n, "pid"), dir)?;
    drop(claim);
    // A single run merges under its shard's lock, so the directory is not replaced meanwhile.
    let result = run_shard(&p, &spec, &id, dir, k, n).and_then(|diverged| {
        if n == 1 {
            merge_dir(dir, a.no_figures)?;
        }
        Ok(diverged)
    });
    drop(lock);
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
    // Bytes, not text: a journal damaged on disk (not UTF-8) loses its bad rows, not the run.
    let existing = match std::fs::read(&journal) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", journal.display())),
    };
    let map_table::JournalRead {
        cells: have,
        dropped,
    } = map_table::read_journal(spec, id, &existing);
    if dropped.total() > 0 {
        eprintln!(
            "{}: {} rows dropped, to be computed again: {dropped}",
            journal.display(),
            dropped.total()
        );
    }
    let mut done_cells = vec![false; spec.cells()];
    for c in &have {
        done_cells[c.cell] = true;
    }
    let mine = map::shard_units(spec, p, n).swap_remove(k);
    let total: usize = mine.iter().map(|u| u.len()).sum();
    let todo: Vec<Vec<usize>> = mine
        .into_iter()
        .filter(|u| !u.iter().all(|&c| done_cells[c]))
        .collect();
    let todo_cells: usize = todo.iter().map(|u| u.len()).sum();
    // The journal again with its sound rows only (a torn last line from a kill, and every
    // dropped row, left out), then appended to batch by batch.
    write_atomic(&journal, map_table::journal(spec, id, &have).as_bytes())?;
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
    let bar = super::progress::bar(todo_cells as u64, "cells");
    let start = std::time::Instant::now();
    let mut diverged = have.iter().filter(|c| c.diverged()).count();
    map::run_units(p, spec, &todo, None, &|| bar.inc(1), &mut |cells| {
        let mut text = String::new();
        for c in cells {
            text.push_str(&map_table::journal_row(c, id));
            text.push('\n');
            diverged += usize::from(c.diverged());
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
        "commit": figures_commit(),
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
pub(crate) fn merge_dir(dir: &Path, no_figures: bool) -> Result<usize> {
    // Under the directory's claim: a `map --force` of another spec waits, not clears it.
    let _claim = claim_lock(dir)?;
    let Some(file) = read_spec_file(dir)? else {
        bail!("{} holds no map ({} is missing)", dir.display(), SPEC_FILE);
    };
    let p = Params::from_toml_str(&file.params_toml)
        .with_context(|| format!("the parameters in {}", dir.join(SPEC_FILE).display()))?;
    let spec = file.spec;
    if file.version != env!("CARGO_PKG_VERSION") {
        bail!(
            "{} was written by gearscope {} (spec id {}); this is {}: rerun the map with this version",
            dir.join(SPEC_FILE).display(),
            file.version,
            file.id,
            env!("CARGO_PKG_VERSION")
        );
    }
    let id = spec.id(&p);
    if id != file.id {
        bail!(
            "{}: its spec and parameters have the id {id}, not the {} it names (the file was changed): rerun the map into a new directory",
            dir.join(SPEC_FILE).display(),
            file.id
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
        let done_path = part_path(dir, "done", k, n, "json");
        let done_bytes = std::fs::read(&done_path).ok();
        let done: Option<serde_json::Value> = done_bytes
            .as_deref()
            .and_then(|t| serde_json::from_slice(t).ok());
        // A done marker that is there but does not read is named, not taken for none.
        let done_note = match (&done_bytes, &done) {
            (Some(_), None) => format!("; {} does not read as a done marker", done_path.display()),
            _ => String::new(),
        };
        let bytes = match std::fs::read(&journal) {
            Ok(b) => Some(b),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(e).with_context(|| format!("reading {}", journal.display())),
        };
        match (&done, bytes) {
            (Some(d), _) if d["id"] != file.id.as_str() => bail!(
                "shard {k}/{n} belongs to another map (spec id {}, this one {}): rerun it",
                d["id"],
                file.id
            ),
            (Some(d), Some(bytes)) => {
                let read = map_table::read_journal(&spec, &file.id, &bytes);
                if read.dropped.total() == 0 {
                    rows.extend(read.cells);
                    timings.push(d.clone());
                } else {
                    // Not complete after all: without its done marker a rerun of the shard
                    // (or `slurm map --missing-only`) computes the dropped cells again.
                    let _ = std::fs::remove_file(&done_path);
                    unfinished.push(format!(
                        "{k} ({}: {}; its done marker removed)",
                        journal.display(),
                        read.dropped
                    ));
                }
            }
            (None, Some(bytes)) => unfinished.push(format!(
                "{k} ({} cells so far{done_note})",
                map_table::read_journal(&spec, &file.id, &bytes).cells.len()
            )),
            _ => missing.push(k),
        }
    }
    if !missing.is_empty() || !unfinished.is_empty() {
        bail!(
            "the map in {} is not complete: shards missing: [{}] ({} of {n}); unfinished or failed: [{}] ({} of {n}); rerun them with --shard K/{n} (or `gearscope slurm map ... --missing-only`)",
            dir.display(),
            echo_indices(&missing),
            missing.len(),
            echo_list(&unfinished),
            unfinished.len()
        );
    }
    let cells = map::merge_cells(&spec, rows)?;
    let (impacts, diverged) = map::impact_counts(&cells);
    let csv = map_table::table(&spec, &cells);
    let meta = serde_json::json!({
        "spec": spec,
        "id": file.id,
        "params": p,
        "version": env!("CARGO_PKG_VERSION"),
        "commit": figures_commit(),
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
        let figures = render_map_figures(&spec, &cells).with_context(|| {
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
fn render_map_figures(
    spec: &MapSpec,
    cells: &[map::MapCell],
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    use gearscope::figures::scene::{render_scene, SceneRenderer};
    let gpu = gearscope_render::GpuContext::new_headless()?;
    let format = gearscope_render::PassFormat::figure(gpu.recommended_sample_count());
    let mut renderer = SceneRenderer::new(&gpu, format, 1)?;
    gearscope::figures::map::map_scenes(spec, cells)
        .into_iter()
        .map(|(name, scene)| {
            let img = render_scene(&gpu, &mut renderer, &scene, [1280, 900])?;
            Ok((name, gearscope_render::encode_png(&img)?))
        })
        .collect()
}

/// The binary's commit (build.rs), for sidecars.
fn figures_commit() -> &'static str {
    gearscope::figures::COMMIT
}
