//! Issue #20.2: `map` wrote over a user's files without --force: a directory holding the
//! user's own `map.csv` (and no map) got the map's files, `map.csv` replaced. The policy of
//! sweeps holds for maps, and for a sweep's shard directory: a directory is written into only
//! when it is new, empty or an earlier output of the same kind; one that holds other files is
//! refused, with or without --force, and a map still resumes into its own directory.
mod common;
use common::{assert_none_left, file_names, gearscope_into, temp_dir};
use std::path::Path;

const MAP: &str = "map --x omega --x-from 1000 --x-to 3000 --nx 2 \
                   --y mesh.b --y-from 2e-5 --y-to 6e-5 --ny 2 --t-min 0.005 --periods 0 \
                   --no-figures --no-lyapunov";

fn map_into(dir: &Path, extra: &[&str]) -> (i32, String) {
    gearscope_into(MAP, dir, extra)
}

#[test]
fn a_map_never_writes_into_a_directory_of_the_users() {
    let d = temp_dir("foreign-map");
    for (name, force) in [("map.csv", false), ("map.csv", true), ("notes.txt", true)] {
        let dir = d.join(format!("{name}-{force}"));
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join(name), "the user's\n").unwrap();
        let extra: &[&str] = if force { &["--force"] } else { &[] };
        let (code, err) = map_into(&dir, extra);
        assert_eq!(code, 1, "{name}, --force {force}: {err}");
        assert!(
            err.contains("not an earlier map") && err.contains(name),
            "{name}: {err}"
        );
        assert_eq!(
            std::fs::read_to_string(dir.join(name)).unwrap(),
            "the user's\n"
        );
        assert_eq!(file_names(&dir), [name], "nothing was added");
    }
    assert_none_left(&d, "", |n| n.starts_with('.'));
}

#[test]
fn a_map_writes_into_a_new_or_empty_directory_and_resumes_its_own() {
    let d = temp_dir("own-map");
    let empty = d.join("empty");
    std::fs::create_dir(&empty).unwrap();
    for dir in [d.join("new"), empty] {
        let (code, err) = map_into(&dir, &[]);
        assert_eq!(code, 0, "{}: {err}", dir.display());
        let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 4);
        // Its own earlier output: resumed (nothing left to compute), the same bytes.
        let (code, err) = map_into(&dir, &[]);
        assert_eq!(code, 0, "{err}");
        assert_eq!(std::fs::read_to_string(dir.join("map.csv")).unwrap(), csv);
    }
}

#[test]
fn a_sweep_shard_never_writes_into_a_directory_of_the_users() {
    let d = temp_dir("foreign-shards");
    let out = d.join("s");
    let shards = d.join("s.shards");
    std::fs::create_dir(&shards).unwrap();
    std::fs::write(shards.join("mine.txt"), "keep").unwrap();
    let (code, err) = gearscope_into(
        "sweep --from 1000 --to 2000 --points 3 --no-lyapunov --t-min 0.02 --periods 2",
        &out,
        &["--shard", "0/1", "--force"],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("mine.txt"), "{err}");
    assert_eq!(file_names(&shards), ["mine.txt"], "nothing was added");
}
