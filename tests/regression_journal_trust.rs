//! Regression (#20, class 5): map journals and shard parts are checked, not trusted. A journal
//! copied from a map of another range used to be taken as done cells (map.csv then
//! contradicted map.json); a `NaN` typed into a journal row went into map.csv; a changed sweep
//! part went into the merged files. Now each journal row carries the spec id and a checksum,
//! each part its id and a checksum: a bad record is dropped and computed again, and the run
//! says so.
mod common;
use common::{gearscope_into, gearscope_stderr, s, single_and_shards, temp_dir};
use std::path::Path;

/// A 2 × 2 map with short runs, its x range ending at `x_to`.
fn map(dir: &Path, x_to: &str) -> (i32, String) {
    let line = format!(
        "map --x omega --x-from 1000 --x-to {x_to} --nx 2 --y mesh.b --y-from 2e-5 --y-to 6e-5 \
         --ny 2 --t-min 0.005 --periods 0 --no-lyapunov --no-figures"
    );
    gearscope_into(&line, dir, &[])
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_journal_of_a_map_of_another_range_is_not_taken_as_done_cells() {
    let tmp = temp_dir("journal-foreign");
    let (a, b) = (tmp.join("a"), tmp.join("b"));
    let (code, err) = map(&a, "2000");
    assert_eq!(code, 0, "{err}");
    let (code, err) = map(&b, "3000");
    assert_eq!(code, 0, "{err}");
    let csv = read(&b.join("map.csv"));
    // A's journal in B's place, as a user copying parts between directories leaves it.
    let journal = b.join("parts/cells-0-of-1.csv");
    std::fs::copy(a.join("parts/cells-0-of-1.csv"), &journal).unwrap();
    std::fs::remove_file(b.join("parts/done-0-of-1.json")).unwrap();
    std::fs::remove_file(b.join("map.csv")).unwrap();
    let (code, err) = map(&b, "3000");
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("4 rows dropped") && err.contains("parts/cells-0-of-1.csv"),
        "the run says what it dropped, and from which file: {err}"
    );
    assert_eq!(
        read(&b.join("map.csv")),
        csv,
        "every cell computed again: map.csv is B's, not A's cells under B's header"
    );
}

#[test]
fn a_nan_typed_into_a_journal_row_never_reaches_map_csv() {
    let dir = temp_dir("journal-nan");
    let (code, err) = map(&dir, "2000");
    assert_eq!(code, 0, "{err}");
    let csv = read(&dir.join("map.csv"));
    let journal = dir.join("parts/cells-0-of-1.csv");
    let text = read(&journal);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<&str> = lines[1].split(',').collect();
    fields[13] = "NaN"; // delta_max
    let changed = fields.join(",");
    lines[1] = changed;
    std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
    std::fs::remove_file(dir.join("map.csv")).unwrap();
    // The merge of a complete shard refuses the row, names the shard and its file.
    let (code, err) = gearscope_stderr(&["merge", s(&dir), "--no-figures"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("1 damaged") && err.contains("parts/cells-0-of-1.csv"),
        "{err}"
    );
    assert!(!dir.join("map.csv").exists(), "nothing is written");
    assert!(
        !dir.join("parts/done-0-of-1.json").exists(),
        "the shard is not complete any more: its done marker is gone"
    );
    // Rerun: only that cell is computed again, and map.csv is the one of before.
    let (code, err) = map(&dir, "2000");
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("1 rows dropped"), "{err}");
    assert!(
        err.contains("1 cells in"),
        "only the dropped cell ran: {err}"
    );
    let again = read(&dir.join("map.csv"));
    assert!(!again.contains("NaN") && !again.contains("inf"), "{again}");
    assert_eq!(again, csv);
}

/// A 6-point sweep with short runs.
const SWEEP: &str =
    "sweep --param omega --from 1000 --to 3000 --points 6 --t-min 0.005 --periods 0 --no-lyapunov";

#[test]
fn a_sweep_part_changed_on_disk_is_not_merged() {
    let tmp = temp_dir("part-changed");
    let (single, sharded) = (tmp.join("single"), tmp.join("sharded"));
    single_and_shards(SWEEP, &single, &sharded, 2);
    // Every b of shard 0's rows changed (5e-5 → 7e-5), as an editor or a bad disk would.
    let part = tmp.join("sharded.shards/part-0-of-2.json");
    let bytes = std::fs::read(&part).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.contains("5e-5,"), "the part holds the rows' b");
    std::fs::write(&part, text.replace("5e-5,", "7e-5,")).unwrap();
    let (code, err) = gearscope_stderr(&["merge", s(&sharded)]);
    assert_eq!(code, 1, "a changed part is not merged: {err}");
    assert!(
        err.contains("damaged") && err.contains("part-0-of-2.json"),
        "{err}"
    );
    assert!(!sharded.exists(), "nothing is written");
    // Rerun the shard, merge: the files of one run.
    let (code, err) = gearscope_into(SWEEP, &sharded, &["--shard", "0/2"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = gearscope_stderr(&["merge", s(&sharded)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        read(&sharded.join("points.csv")),
        read(&single.join("points.csv"))
    );
}
