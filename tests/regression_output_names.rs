//! Issue #20.12, output names: `figure --out x.PDF` reported "-> x.PDF" but wrote x.pdf;
//! `simulate --out x.csv/` failed only after the whole run ("moving into place … Not a
//! directory"); the window created a missing export folder anywhere, parents and all
//! (`export.dir=/nonexistent/dir`). Now the real names are reported, a file path that names a
//! directory is refused before any work, and only the last folder of export.dir is created.
mod common;
use common::{file_names, gearscope_line, gui_export, s, temp_dir};

#[test]
fn a_figure_reports_the_files_it_wrote() {
    let d = temp_dir("names-pdf");
    let (code, _, err) = gearscope_line("figure gears --out", &[s(&d.join("x.PDF"))]);
    assert_eq!(code, 0, "{err}");
    let mut names = file_names(&d);
    names.sort();
    assert_eq!(names, ["x.csv", "x.json", "x.pdf"]);
    assert!(
        err.contains(s(&d.join("x.pdf"))) && !err.contains("x.PDF"),
        "{err}"
    );
}

#[test]
fn a_file_path_that_names_a_directory_is_refused_before_any_work() {
    let d = temp_dir("names-slash");
    for (line, path) in [
        ("simulate --omega 2000 --t-end 0.01 --out", "x.csv/"),
        ("simulate --omega 2000 --t-end 0.01 --summary", "s.json/"),
        ("simulate --omega 2000 --t-end 0.01 --out", "x.csv/."),
        ("figure gears --out", "g.svg/"),
    ] {
        let target = format!("{}/{path}", s(&d));
        let (code, _, err) = gearscope_line(line, &[&target]);
        assert_eq!(code, 1, "{line} {path}: {err}");
        assert!(err.contains("names a directory"), "{line} {path}: {err}");
        assert!(file_names(&d).is_empty(), "{line} {path}: nothing written");
    }
}

#[test]
fn the_window_creates_only_the_last_folder_of_export_dir() {
    let d = temp_dir("names-export-dir");
    let missing = d.join("missing");
    let (ok, err) = gui_export(&d, &missing.join("dir"));
    assert!(!ok, "{err}");
    assert!(
        err.contains("export failed") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!missing.exists(), "{} was created", missing.display());
    // A folder inside one that exists is made, as before.
    let (ok, err) = gui_export(&d, &d.join("exports"));
    assert!(ok, "{err}");
    assert!(d.join("exports/window.png").is_file(), "{err}");
}
