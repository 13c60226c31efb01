//! `gearscope slurm map` and `slurm sweep`: a map's or a sweep's shards as a Slurm job array
//! (`--shard $SLURM_ARRAY_TASK_ID/N`) and a merge job after all of them
//! (`--dependency=afterok`).

use super::map::{claim_dir, merge_dir, part_path, spec_of};
use super::shards::write_atomic;
use super::sweep::{claim_sweep_dir, merge_sweep, shards_dir, sweep_part_path, sweep_spec_of};
use crate::cli::{SlurmArgs, SlurmMapArgs, SlurmSweepArgs};
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::process::ExitCode;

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
    // One canonical place, whatever the spelling (`./d/../d`).
    let dir = gearscope_core::files::canonical_path(&m.out)?;
    // The directory is claimed before any task starts, so the tasks never race to replace a
    // map of another spec.
    if !a.slurm.dry_run {
        claim_dir(&dir, &spec, &p, &spec.id(&p), m.force)?;
    }
    let merge_args = format!(
        "merge {}{}",
        shell_quote(&dir.display().to_string()),
        if m.no_figures { " --no-figures" } else { "" }
    );
    submit_array(
        &a.slurm,
        "map",
        &dir,
        &dir.join("slurm"),
        &merge_args,
        |k| part_path(&dir, "done", k, n, "json").exists(),
        || merge_dir(&dir, m.no_figures),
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
    let out = gearscope_core::files::canonical_path(&w.out)?;
    let shards = shards_dir(&out);
    if !a.slurm.dry_run {
        claim_sweep_dir(&shards, &out, &spec, &p, w.output.force)?;
    }
    let merge_args = format!("merge {}", shell_quote(&shards.display().to_string()));
    submit_array(
        &a.slurm,
        "sweep",
        &out,
        &shards.join("slurm"),
        &merge_args,
        |k| sweep_part_path(&shards, k, n).exists(),
        || merge_sweep(&shards),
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
/// the shards of N still to run: with --missing-only, those not `finished`) and the merge
/// script into `slurm_dir`, and submits them, the merge after every task
/// (`--dependency=afterok`); prints both job ids. With no shard left to run it runs `merge`
/// here instead.
fn submit_array(
    a: &SlurmArgs,
    command: &str,
    out: &Path,
    slurm_dir: &Path,
    merge_args: &str,
    finished: impl Fn(usize) -> bool,
    merge: impl FnOnce() -> Result<usize>,
) -> Result<ExitCode> {
    let n = a.array;
    let todo: Vec<usize> = (0..n)
        .filter(|&k| !(a.missing_only && finished(k)))
        .collect();
    if todo.is_empty() {
        eprintln!("every shard of {n} has finished: merging");
        merge()?;
        return Ok(ExitCode::SUCCESS);
    }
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
    // The sbatch arguments of the shards, and of the merge after the shards' job.
    let shard_sbatch: Vec<String> = ["--parsable".to_string(), format!("--array={array}")]
        .into_iter()
        .chain(extra.iter().cloned())
        .chain([shard_path.display().to_string()])
        .collect();
    let merge_sbatch = |job: &str| -> Vec<String> {
        [
            "--parsable".to_string(),
            format!("--dependency=afterok:{job}"),
        ]
        .into_iter()
        .chain(extra.iter().cloned())
        .chain([merge_path.display().to_string()])
        .collect()
    };
    let line = |args: &[String]| args.iter().map(|s| q(s)).collect::<Vec<_>>().join(" ");
    if a.dry_run {
        // Each argument quoted for sh, so the lines run as printed (JOBID: the shards' job).
        println!("sbatch {}", line(&shard_sbatch));
        println!("sbatch {}", line(&merge_sbatch("JOBID")));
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
                line(&args),
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        // --parsable prints "jobid[;cluster]".
        let text = String::from_utf8_lossy(&out.stdout);
        Ok(text.trim().split(';').next().unwrap_or("").to_string())
    };
    let job = run(shard_sbatch)?;
    let merge_job = run(merge_sbatch(&job))?;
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
