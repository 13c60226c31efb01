//! Issue #12.6: two windows exporting into one folder at once both reported `window.png` and
//! one file was lost (the free name was looked up, then written); a failed export in a script
//! exited 0; a script step past `--frames` was silently never applied.
mod common;
use common::{file_names, gui_export, run_gui, s, temp_dir};

#[test]
fn two_windows_exporting_into_one_folder_lose_nothing() {
    let d = temp_dir("gui-race");
    let exports = d.join("exports");
    std::fs::create_dir_all(&exports).unwrap();
    let script_dir = format!(
        "frame=5:export.dir={},export.width=320,export.height=200",
        s(&exports)
    );
    let spawn = |tag: &str| {
        let d = d.join(tag);
        std::fs::create_dir_all(&d).unwrap();
        let script_dir = script_dir.clone();
        std::thread::spawn(move || {
            let mut args = vec!["--no-state", "--frames", "50", "--script", &script_dir];
            let steps: Vec<String> = (30..35)
                .map(|f| format!("frame={f}:export=window"))
                .collect();
            for st in &steps {
                args.push("--script");
                args.push(st);
            }
            run_gui(&d, &args)
        })
    };
    let (a, b) = (spawn("a"), spawn("b"));
    for out in [a.join().unwrap(), b.join().unwrap()] {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let mut names = file_names(&exports);
    names.sort();
    assert_eq!(names.len(), 10, "two windows × five exports: {names:?}");
    for n in &names {
        let img = image::open(exports.join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
        assert_eq!((img.width(), img.height()), (320, 200), "{n}");
    }
}

#[test]
fn a_failed_scripted_export_fails_the_run() {
    let d = temp_dir("gui-export-fails");
    let not_a_dir = d.join("a-file");
    std::fs::write(&not_a_dir, "x").unwrap();
    let (ok, err) = gui_export(&d, &not_a_dir.join("sub"));
    // gearscope exits 1; xvfb-run passes that on, or a code of its own when its cleanup of
    // its temporary directory fails at the same time (seen: 5).
    assert!(!ok, "{err}");
    assert!(
        err.contains("error: the script did not run as written")
            && err.contains("export failed")
            && err.contains("frame 10"),
        "{err}"
    );
}

#[test]
fn script_steps_beyond_the_last_frame_are_refused_before_the_window_opens() {
    let d = temp_dir("gui-late-step");
    let (code, _, err) = common::gearscope(&[
        "gui",
        "--no-state",
        "--frames",
        "10",
        "--script",
        "frame=20:omega=3000",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("frame=20") && err.contains("--frames 10"),
        "{err}"
    );
    let _ = d;
}
