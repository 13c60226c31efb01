//! The commands, one a file; [`shards`] holds what the commands that run in shards share,
//! [`progress`] their progress bars, and [`common`] the helpers of several commands.

pub(crate) mod basins;
pub(crate) mod bench;
pub(crate) mod bench_mesh;
pub(crate) mod common;
pub(crate) mod figure;
pub(crate) mod gui;
pub(crate) mod map;
pub(crate) mod merge;
pub(crate) mod mesh;
pub(crate) mod modes;
pub(crate) mod orbit;
pub(crate) mod params;
pub(crate) mod progress;
pub(crate) mod reproduce;
pub(crate) mod shards;
pub(crate) mod simulate;
pub(crate) mod slurm;
pub(crate) mod sweep;
