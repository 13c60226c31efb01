//! The `gearscope` command line: parses the arguments and runs the command (one a file, in
//! [`commands`]).

use clap::Parser;
use std::process::ExitCode;

mod cli;
mod commands;

use cli::{Cli, Command, GuiArgs};

/// Exit codes (README "Exit codes"): 0 done, 1 bad input or a refused/failed write, 2 a usage
/// error of the command line, 3 a run diverged (its outputs hold no numbers for it), 130
/// interrupted.
const EXIT_BAD_INPUT: u8 = 1;
const EXIT_USAGE: u8 = 2;
pub(crate) const EXIT_DIVERGED: u8 = 3;
const EXIT_INTERRUPTED: u8 = 130;

/// A message of at most a few lines: a value echoed from a huge input is cut, not printed whole.
fn clip_message(m: &str) -> String {
    const MAX: usize = 2000;
    if m.len() <= MAX {
        return m.to_string();
    }
    let mut end = MAX;
    while !m.is_char_boundary(end) {
        end -= 1;
    }
    format!("{} … ({} more bytes)", &m[..end], m.len() - end)
}

/// Batch runs allocate and free a few-MB sample buffer per case. glibc maps such blocks
/// afresh each time and returns freed heap to the kernel, so every case paid ~1,000 page
/// faults: a tenth of a sweep's CPU time went to the kernel. Keep them in the heap instead.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn mallopt(param: std::ffi::c_int, value: std::ffi::c_int) -> std::ffi::c_int;
        }
        const M_TRIM_THRESHOLD: std::ffi::c_int = -1;
        const M_MMAP_THRESHOLD: std::ffi::c_int = -3;
        // SAFETY: mallopt only sets allocator tunables; called before any worker thread.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 32 << 20);
            mallopt(M_TRIM_THRESHOLD, 1 << 30);
        }
    }
}

fn main() -> ExitCode {
    // Ctrl-C or a termination signal: remove the temporary files of unfinished outputs (the
    // targets keep what they held), then exit.
    let _ = ctrlc::set_handler(|| {
        gearscope_core::files::remove_temporaries();
        eprintln!("gearscope: interrupted; unfinished outputs removed");
        std::process::exit(i32::from(EXIT_INTERRUPTED));
    });
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            // A value that does not parse is bad input (1), like an out-of-range one; a flag
            // that does not exist or is missing is a usage error (2).
            return if e.kind() == clap::error::ErrorKind::ValueValidation {
                ExitCode::from(EXIT_BAD_INPUT)
            } else if e.use_stderr() {
                ExitCode::from(EXIT_USAGE)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let command = cli.command.unwrap_or(Command::Gui(GuiArgs::default()));
    // The batch runs: many cases, each with its own sample buffer.
    if matches!(command, Command::Sweep(_) | Command::Map(_)) {
        keep_freed_memory();
    }
    // The commands that may draw get a private XDG runtime directory for the GPU's drivers,
    // set before any work and removed when this guard drops, at the end of main.
    let may_draw = match &command {
        Command::Gui(_) | Command::Figure(_) => true,
        Command::Bench(a) => a.figures,
        Command::Map(a) => !a.no_figures,
        Command::Merge(a) => !a.no_figures,
        Command::Basins(a) => !a.no_figures,
        _ => false,
    };
    let _runtime_dir = may_draw.then(commands::common::quiet_xdg_runtime_dir);
    let result = match command {
        Command::Gui(a) => commands::gui::gui(a),
        Command::Simulate(a) => commands::simulate::simulate(a),
        Command::Sweep(a) => commands::sweep::sweep(a),
        Command::Params(a) => commands::params::print_params(a),
        Command::Modes(a) => commands::modes::modes(a),
        Command::Stiffness(a) => commands::mesh::stiffness(a),
        Command::Geometry(a) => commands::mesh::geometry(a),
        Command::SdofOf(a) => commands::mesh::sdof_of(a),
        Command::Orbit(a) => commands::orbit::orbit(a),
        Command::Basins(a) => commands::basins::basins(a),
        Command::Continue(a) => commands::orbit::continue_branch(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Figure(a) => commands::figure::figure(a),
        Command::Reproduce(a) => commands::reproduce::reproduce(a),
        Command::Map(a) => commands::map::map(a),
        Command::Merge(a) => commands::merge::merge(a),
        Command::Slurm(cli::SlurmCommand::Map(a)) => commands::slurm::slurm_map(a),
        Command::Slurm(cli::SlurmCommand::Sweep(a)) => commands::slurm::slurm_sweep(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", clip_message(&format!("{e:#}")));
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}
