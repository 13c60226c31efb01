//! Regression: map parts that do not fit the run. A map run as N shards into a directory that
//! holds parts of another shard count is refused before any work (it used to compute every
//! cell and then fail to merge); a journal row of a cell the grid does not have is ignored on
//! resume (it used to index past the grid).
mod common;
use common::gearscope_into;
use std::path::PathBuf;

fn tmpdir(name: &str) -> PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-parts-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

const MAP: &str = "map --x omega --x-from 1000 --x-to 5000 --nx 3 \
                   --y mesh.b --y-from 2e-5 --y-to 6e-5 --ny 2 --t-min 0.005 --periods 0 \
                   --no-figures --no-lyapunov";

fn run(dir: &std::path::Path, extra: &[&str]) -> (i32, String) {
    gearscope_into(MAP, dir, extra)
}

#[test]
fn parts_of_another_shard_count_are_refused_before_any_work() {
    let dir = tmpdir("count");
    let (code, err) = run(&dir, &["--shard", "0/2"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = run(&dir, &["--shard", "0/3"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("a map in 2 shards"), "{err}");
    assert!(
        !dir.join("parts/cells-0-of-3.csv").exists(),
        "no work was done"
    );
    let (code, err) = run(&dir, &[]);
    assert_eq!(code, 1, "the single run too: {err}");
}

#[test]
fn a_journal_row_outside_the_grid_is_ignored_on_resume() {
    let dir = tmpdir("outside");
    let (code, err) = run(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    let journal = dir.join("parts/cells-0-of-1.csv");
    let text = std::fs::read_to_string(&journal).unwrap();
    // Cell 99 of a 6-cell grid, with the header's number of fields.
    let first = text.lines().nth(1).unwrap();
    let stray = format!("99{}", &first[first.find(',').unwrap()..]);
    std::fs::write(&journal, format!("{text}{stray}\n")).unwrap();
    std::fs::remove_file(dir.join("parts/done-0-of-1.json")).unwrap();
    let (code, err) = run(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("map.csv")).unwrap(), csv);
}
