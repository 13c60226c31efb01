//! The core's layers, as lib.rs declares them, hold in the sources: a module uses only the
//! layers declared before it. Reads `src/lib.rs` (its `//! layers:` line and its `pub mod`
//! items) and every source file under `src/`, and names each use that points the wrong way.

use std::path::{Path, PathBuf};

/// A use of `crate::<used>` in `file` (line `line`) by a module of layer `user`.
#[derive(Debug, PartialEq)]
struct WrongWay {
    file: String,
    line: usize,
    user: String,
    used: String,
}

/// The layer order of lib.rs: the names after `//! layers:`, comma separated.
fn declared_layers(lib_rs: &str) -> Vec<String> {
    let line = lib_rs
        .lines()
        .find_map(|l| l.trim().strip_prefix("//! layers:"))
        .expect("lib.rs declares its layers on a `//! layers: a, b, c` line");
    line.split(',').map(|s| s.trim().to_string()).collect()
}

/// The `pub mod NAME;` items of lib.rs.
fn declared_modules(lib_rs: &str) -> Vec<String> {
    lib_rs
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').trim().to_string())
        .collect()
}

/// The first-level module names after `crate::` on one line of code: `crate::a::b` gives `a`,
/// `crate::{a, b::c}` gives `a` and `b`.
fn crate_uses(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        // `gearscope_core::` or `my_crate::` are not this crate's path.
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 0;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(first_ident(&item));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                if depth == 0 || c != '{' {
                    item.push(c);
                }
            }
            if !item.trim().is_empty() {
                out.push(first_ident(&item));
            }
        } else {
            out.push(first_ident(rest));
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

fn first_ident(s: &str) -> String {
    s.trim()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// Every use in `files` (path relative to `src/`, text) of a layer declared after the user's.
/// Comment lines are skipped: a doc link is no dependency.
fn wrong_way_uses(layers: &[String], files: &[(String, String)]) -> Vec<WrongWay> {
    let rank = |m: &str| layers.iter().position(|l| l == m);
    let mut found = Vec::new();
    for (path, text) in files {
        let user = path
            .split('/')
            .next()
            .unwrap_or(path)
            .trim_end_matches(".rs")
            .to_string();
        let Some(user_rank) = rank(&user) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            for used in crate_uses(code) {
                if rank(&used).is_some_and(|r| r > user_rank) {
                    found.push(WrongWay {
                        file: path.clone(),
                        line: n + 1,
                        user: user.clone(),
                        used,
                    });
                }
            }
        }
    }
    found
}

fn sources(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, root, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p.strip_prefix(root).expect("under src/");
            let rel = rel.to_string_lossy().replace('\\', "/");
            out.push((
                rel,
                std::fs::read_to_string(&p).expect("a UTF-8 source file"),
            ));
        }
    }
}

#[test]
fn every_module_uses_only_layers_declared_before_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let layers = declared_layers(&lib);
    let mut modules = declared_modules(&lib);
    let mut listed = layers.clone();
    modules.sort();
    listed.sort();
    assert_eq!(
        listed, modules,
        "the `//! layers:` line of lib.rs names every `pub mod` of lib.rs once"
    );
    let mut files = Vec::new();
    sources(&src, &src, &mut files);
    assert!(
        files.len() > 20,
        "read the core's sources ({} files)",
        files.len()
    );
    let wrong = wrong_way_uses(&layers, &files);
    let report: Vec<String> = wrong
        .iter()
        .map(|w| {
            format!(
                "src/{}:{}: `{}` uses `crate::{}`, a layer declared after it",
                w.file, w.line, w.user, w.used
            )
        })
        .collect();
    assert!(
        report.is_empty(),
        "layers of lib.rs: {}\n{}",
        layers.join(" → "),
        report.join("\n")
    );
}

#[test]
fn a_use_of_a_later_layer_is_found() {
    let layers: Vec<String> = ["params", "model", "kernel", "solver"]
        .map(String::from)
        .to_vec();
    let files = vec![
        (
            "model/mod.rs".to_string(),
            "use crate::params::Params;\n/// [`crate::solver::x`] is a doc link\nuse crate::kernel::{ModelLanes};\n"
                .to_string(),
        ),
        (
            "kernel/mod.rs".to_string(),
            "fn f() { let b = crate::model::divergence_bound(p); }\n".to_string(),
        ),
        (
            "params/mod.rs".to_string(),
            "use crate::{files, solver::State};\nuse gearscope_core::kernel::X;\n".to_string(),
        ),
    ];
    let found = wrong_way_uses(&layers, &files);
    assert_eq!(
        found,
        vec![
            WrongWay {
                file: "model/mod.rs".into(),
                line: 3,
                user: "model".into(),
                used: "kernel".into(),
            },
            WrongWay {
                file: "params/mod.rs".into(),
                line: 1,
                user: "params".into(),
                used: "solver".into(),
            },
        ]
    );
}
