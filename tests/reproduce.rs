//! `gearscope reproduce`: every figure of the paper (2–11) gets its statements compared, and
//! the committed `docs/REPRODUCTION.md` is exactly what the command writes (the document is
//! generated, never edited by hand).
mod common;

use gearscope::figures::Quality;
use gearscope::reproduce::{compare, markdown, Verdict};

#[test]
fn the_committed_report_is_what_reproduce_writes() {
    let p = common::defaults();
    let reports = compare(&p, Quality::Paper).expect("compare");
    let figures: Vec<u32> = reports.iter().map(|r| r.figure).collect();
    assert_eq!(figures, (2..=11).collect::<Vec<_>>());
    for r in &reports {
        assert!(!r.rows.is_empty(), "Fig. {} has no statement", r.figure);
        for row in &r.rows {
            assert!(
                !row.paper.is_empty() && !row.gearscope.is_empty(),
                "Fig. {}: {row:?}",
                r.figure
            );
        }
    }
    // Both outcomes occur: the comparison can fail as well as pass.
    let verdicts: Vec<Verdict> = reports
        .iter()
        .flat_map(|r| r.rows.iter().map(|row| row.verdict))
        .collect();
    assert!(verdicts.contains(&Verdict::Agree) && verdicts.contains(&Verdict::Differ));
    let text = markdown(
        &reports,
        Quality::Paper,
        "gearscope reproduce --quality paper",
        true,
    );
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/REPRODUCTION.md"))
            .expect("docs/REPRODUCTION.md");
    assert!(
        committed == text,
        "docs/REPRODUCTION.md is out of date: regenerate it with `gearscope reproduce --out docs/REPRODUCTION.md --force`"
    );
}
