//! Issue #12.1: an output that exists and is not a regular file (a FIFO here; a device such as
//! /dev/null behaves alike) was replaced by a regular file through the rename of the atomic
//! write; a symbolic link was replaced instead of followed.
mod common;
use common::{assert_none_left, gearscope_line, mkfifo, on_thread, s, temp_dir};
use std::io::Read;
use std::os::unix::fs::FileTypeExt;

#[test]
fn a_fifo_given_as_summary_is_written_into_and_stays_a_fifo() {
    let d = temp_dir("fifo-summary");
    let fifo = d.join("summary.fifo");
    mkfifo(&fifo);
    let reader = on_thread(&fifo, |fifo| {
        let mut text = String::new();
        std::fs::File::open(fifo)
            .expect("open the FIFO for reading")
            .read_to_string(&mut text)
            .expect("read the FIFO");
        text
    });
    let (code, _, err) =
        gearscope_line("simulate --omega 1000 --t-end 0.005 --summary", &[s(&fifo)]);
    assert_eq!(code, 0, "{err}");
    let text = reader.join().expect("reader");
    let json: serde_json::Value = serde_json::from_str(&text).expect("the summary came through");
    assert!(json["delta_max"].is_number());
    let kind = std::fs::symlink_metadata(&fifo)
        .expect("still there")
        .file_type();
    assert!(kind.is_fifo(), "the FIFO was replaced by {kind:?}");
}

/// Review of #12: a link to a FIFO (as /dev/stdout is a link to a pipe) is written through.
#[test]
fn a_link_to_a_fifo_is_written_through() {
    let d = temp_dir("link-fifo");
    let fifo = d.join("pipe");
    mkfifo(&fifo);
    let link = d.join("out.json");
    std::os::unix::fs::symlink(&fifo, &link).unwrap();
    let reader = on_thread(&fifo, |fifo| {
        let mut text = String::new();
        let _ = std::fs::File::open(fifo).and_then(|mut f| f.read_to_string(&mut text));
        text
    });
    let (code, _, err) =
        gearscope_line("simulate --omega 1000 --t-end 0.005 --summary", &[s(&link)]);
    assert_eq!(code, 0, "{err}");
    assert!(reader.join().unwrap().contains("delta_max"));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn a_symlink_given_as_out_is_followed_not_replaced() {
    let d = temp_dir("symlink-out");
    let real = d.join("real.csv");
    std::fs::write(&real, "old\n").unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let (code, _, err) = gearscope_line(
        "simulate --omega 1000 --t-end 0.002 --out",
        &[s(&link), "--force"],
    );
    assert_eq!(code, 0, "{err}");
    let kind = std::fs::symlink_metadata(&link).unwrap().file_type();
    assert!(kind.is_symlink(), "the link was replaced by {kind:?}");
    let text = std::fs::read_to_string(&real).unwrap();
    assert!(
        text.starts_with("t,y1,"),
        "the file the link names holds the trajectory"
    );
    // No temporary file is left beside either.
    assert_none_left(&d, "", |n| n.contains(".tmp-"));
}

#[test]
fn an_existing_file_is_kept_unless_forced() {
    let d = temp_dir("existing");
    let out = d.join("t.csv");
    std::fs::write(&out, "keep me\n").unwrap();
    let (code, _, err) = gearscope_line("simulate --omega 1000 --t-end 0.002 --out", &[s(&out)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("t.csv") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me\n");
}
