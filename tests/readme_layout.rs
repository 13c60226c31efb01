//! README's "Layout" block stays true: every path it names exists, and every file and folder of
//! the core's `src/` and of the binary's `src/` is named in it.

use std::collections::BTreeSet;
use std::path::Path;

/// The paths of a Layout block: a line's first column (up to two spaces) is a path, or a
/// comma-separated list of them; a path indented by two spaces lies under the last unindented
/// folder. Lines indented further continue a description; paths with `…` are skipped.
fn layout_paths(block: &str) -> Vec<String> {
    let mut paths = Vec::new();
    let mut parent = String::new();
    for line in block.lines() {
        let indent = line.len() - line.trim_start().len();
        if indent > 2 {
            continue;
        }
        let indented = indent > 0;
        let column = line.trim_start().split("  ").next().unwrap_or("").trim();
        if column.is_empty() {
            continue;
        }
        for item in column.split(", ").map(str::trim) {
            if item.contains('…') || item.is_empty() {
                continue;
            }
            if indented {
                paths.push(format!("{parent}{item}"));
            } else {
                paths.push(item.to_string());
                if item.ends_with('/') {
                    parent = item.to_string();
                }
            }
        }
    }
    paths
}

/// The first fenced block after the `## Layout` heading.
fn layout_block(readme: &str) -> &str {
    let at = readme
        .find("\n## Layout")
        .expect("README has a `## Layout` section");
    let rest = &readme[at..];
    let open = rest
        .find("```")
        .expect("the Layout section has a fenced block")
        + 3;
    let body = &rest[open..];
    let body = &body[body.find('\n').map_or(0, |i| i + 1)..];
    &body[..body.find("```").expect("the block is closed")]
}

/// Entries of `dir` (relative to `root`) not named in `paths`, `except` excepted.
fn unlisted(root: &Path, dir: &str, paths: &BTreeSet<String>, except: &[&str]) -> Vec<String> {
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(root.join(dir)).expect("the folder exists") {
        let entry = entry.expect("a directory entry");
        let name = entry.file_name().to_string_lossy().into_owned();
        if except.contains(&name.as_str()) {
            continue;
        }
        let listed = if entry.path().is_dir() {
            format!("{dir}/{name}/")
        } else {
            format!("{dir}/{name}")
        };
        if !paths.contains(&listed) {
            missing.push(listed);
        }
    }
    missing.sort();
    missing
}

#[test]
fn readme_layout_names_existing_paths_and_every_source_folder() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let paths = layout_paths(layout_block(&readme));
    assert!(paths.len() > 20, "read the Layout block: {paths:?}");
    let gone: Vec<&String> = paths
        .iter()
        .filter(|p| !root.join(p.trim_end_matches('/')).exists())
        .collect();
    assert!(
        gone.is_empty(),
        "README Layout names paths that do not exist: {gone:?}"
    );
    let set: BTreeSet<String> = paths.into_iter().collect();
    let mut missing = unlisted(root, "crates/gearscope-core/src", &set, &["lib.rs"]);
    missing.extend(unlisted(root, "src", &set, &[]));
    assert!(
        missing.is_empty(),
        "README Layout does not name these (add a line for each): {missing:?}"
    );
}

#[test]
fn a_stale_layout_line_is_found() {
    let block = "crates/core/    the core\n  src/old.rs    gone\n                continued\nsrc/   x\n  a.rs, b/   two\nshaders/, assets/   y\n  src/…   skipped\n";
    assert_eq!(
        layout_paths(block),
        [
            "crates/core/",
            "crates/core/src/old.rs",
            "src/",
            "src/a.rs",
            "src/b/",
            "shaders/",
            "assets/",
        ]
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    assert!(!root.join("crates/core/src/old.rs").exists());
}
