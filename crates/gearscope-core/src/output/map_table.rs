//! `map.csv` and the map journals: the one place a map's cells become text, and text from disk
//! (a journal, a shard's part) becomes cells again. A row read back is the row written, byte
//! for byte: numbers are written as the shortest text that round-trips.
//!
//! A journal row is the `map.csv` row, the spec id and a checksum of both: a row of another
//! map, or one changed on disk, is told on reading, dropped and computed again
//! ([`read_journal`]).

use super::num;
use crate::analysis::{DeltaStats, Impact};
use crate::lyapunov::MotionClass;
use crate::map::{CellResult, MapCell, MapSpec, RMS_SIGNALS};

/// Fields of a row: cell, ix, iy, x, y, then 21 more up to `diverged` (a diverged cell
/// leaves all but that one empty).
const FIELDS: usize = 26;

/// The header of `map.csv` (x and y columns named by the spec's keys).
pub fn header(spec: &MapSpec) -> String {
    let rms: Vec<String> = RMS_SIGNALS
        .iter()
        .map(|s| format!("rms_{}", s.name()))
        .collect();
    format!(
        "cell,ix,iy,{},{},impact,impact_paper,motion,period,lle,lle_uncertainty,section_motion,poincare_clusters,delta_max,delta_min,delta_mean,delta_rms,separated_fraction,back_contact_fraction,{},delta_amplitude_fm,delta_amplitude_fr,diverged",
        spec.x.key,
        spec.y.key,
        rms.join(",")
    )
}

/// The number of fields of a row of `spec`'s table.
pub fn fields(spec: &MapSpec) -> usize {
    header(spec).split(',').count()
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), num)
}

/// One cell's row (no newline). A diverged cell has its coordinates, `diverged = true` and
/// empty results.
pub fn row(cell: &MapCell) -> String {
    let head = format!(
        "{},{},{},{},{}",
        cell.cell,
        cell.ix,
        cell.iy,
        num(cell.x),
        num(cell.y)
    );
    let Some(r) = &cell.result else {
        return format!("{head}{}true", ",".repeat(FIELDS - 5));
    };
    let s = &r.stats;
    let rms: Vec<String> = r.rms.iter().map(|v| opt(*v)).collect();
    format!(
        "{head},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},false",
        r.impact.as_str(),
        r.impact_paper.as_str(),
        r.motion.name(),
        r.motion.period().map_or(String::new(), |p| p.to_string()),
        opt(r.lle_per_s),
        opt(r.lle_uncertainty_per_s),
        r.section_motion,
        r.poincare_clusters,
        num(s.delta_max),
        num(s.delta_min),
        num(s.delta_mean),
        num(s.delta_rms),
        num(s.separated_fraction),
        num(s.back_contact_fraction),
        rms.join(","),
        opt(r.delta_amplitude_fm_m),
        opt(r.delta_amplitude_fr_m),
    )
}

/// `map.csv`: the header, then one row a cell, in the order given.
pub fn table(spec: &MapSpec, cells: &[MapCell]) -> String {
    let mut out = String::with_capacity((cells.len() + 1) * 300);
    out.push_str(&header(spec));
    out.push('\n');
    for c in cells {
        out.push_str(&row(c));
        out.push('\n');
    }
    out
}

/// The cell of a row of a table with `fields` fields, if the row is whole and every field
/// reads as what [`row`] writes there.
pub fn parse_row(row: &str, fields: usize) -> Option<MapCell> {
    let f: Vec<&str> = row.split(',').collect();
    if f.len() != fields || fields != FIELDS {
        return None;
    }
    // The writer writes finite numbers only: `NaN` or `inf` is no value of a cell.
    let number = |s: &str| s.parse::<f64>().ok().filter(|x| x.is_finite());
    let maybe = |s: &str| -> Option<Option<f64>> {
        if s.is_empty() {
            Some(None)
        } else {
            number(s).map(Some)
        }
    };
    let result = match f[fields - 1] {
        "true" => None,
        "false" => {
            let motion = MotionClass::from_name(f[7])?;
            if motion.period().map_or(String::new(), |p| p.to_string()) != f[8] {
                return None;
            }
            Some(CellResult {
                impact: Impact::from_name(f[5])?,
                impact_paper: Impact::from_name(f[6])?,
                motion,
                lle_per_s: maybe(f[9])?,
                lle_uncertainty_per_s: maybe(f[10])?,
                section_motion: f[11].to_string(),
                poincare_clusters: f[12].parse().ok()?,
                stats: DeltaStats {
                    delta_max: number(f[13])?,
                    delta_min: number(f[14])?,
                    delta_mean: number(f[15])?,
                    delta_rms: number(f[16])?,
                    separated_fraction: number(f[17])?,
                    back_contact_fraction: number(f[18])?,
                },
                rms: [maybe(f[19])?, maybe(f[20])?, maybe(f[21])?, maybe(f[22])?],
                delta_amplitude_fm_m: maybe(f[23])?,
                delta_amplitude_fr_m: maybe(f[24])?,
            })
        }
        _ => return None,
    };
    Some(MapCell {
        cell: f[0].parse().ok()?,
        ix: f[1].parse().ok()?,
        iy: f[2].parse().ok()?,
        x: number(f[3])?,
        y: number(f[4])?,
        result,
    })
}

/// The header of a map journal (`parts/cells-K-of-N.csv`): `map.csv`'s, then the spec id and
/// the checksum of each row.
pub fn journal_header(spec: &MapSpec) -> String {
    format!("{},spec_id,check", header(spec))
}

/// One cell's journal row (no newline): its `map.csv` row, the spec id `id`, and the FNV-1a 64
/// of the two (16 hex digits).
pub fn journal_row(cell: &MapCell, id: &str) -> String {
    let body = format!("{},{id}", row(cell));
    let check = crate::files::Fnv1a64::of(body.as_bytes());
    format!("{body},{check:016x}")
}

/// A journal: its header, then one row a cell, in the order given.
pub fn journal(spec: &MapSpec, id: &str, cells: &[MapCell]) -> String {
    let mut out = String::with_capacity((cells.len() + 1) * 340);
    out.push_str(&journal_header(spec));
    out.push('\n');
    for c in cells {
        out.push_str(&journal_row(c, id));
        out.push('\n');
    }
    out
}

/// The rows of a journal that were not taken, by why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Rows of another map: another spec id, under the header of another map or version, or
    /// of a cell whose place or values are not this grid's.
    pub foreign: usize,
    /// Rows that are not what was written: changed (the checksum differs), not UTF-8, a
    /// field of the wrong kind or a number that is not finite, or a cell given twice.
    pub damaged: usize,
}

impl Dropped {
    pub fn total(&self) -> usize {
        self.foreign + self.damaged
    }
}

impl std::fmt::Display for Dropped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} rows of another map (spec id, grid or version), {} damaged (changed, not UTF-8, \
             not finite or repeated)",
            self.foreign, self.damaged
        )
    }
}

/// What a journal holds: its cells that are sound and this map's, and what was dropped.
#[derive(Debug, Clone, Default)]
pub struct JournalRead {
    pub cells: Vec<MapCell>,
    pub dropped: Dropped,
}

/// The cells of a journal's bytes that belong to the map `spec` of id `id`: its whole rows
/// after the header whose spec id is `id`, whose checksum matches, whose every field reads as
/// [`row`] writes it, and whose cell, place and x/y values are this grid's (each cell once).
/// A torn last line (a kill mid-write: no newline) is left out and not counted as dropped.
pub fn read_journal(spec: &MapSpec, id: &str, bytes: &[u8]) -> JournalRead {
    let mut read = JournalRead::default();
    let mut lines = bytes.split_inclusive(|&b| b == b'\n');
    let head = lines.next();
    let rows: Vec<&[u8]> = lines.filter_map(|l| l.strip_suffix(b"\n")).collect();
    let header = journal_header(spec);
    if head.and_then(|h| h.strip_suffix(b"\n")) != Some(header.as_bytes()) {
        read.dropped.foreign = rows.len();
        return read;
    }
    let (xs, ys) = (spec.x.values(), spec.y.values());
    let mut seen = vec![false; spec.cells()];
    for line in rows {
        let Ok(text) = std::str::from_utf8(line) else {
            read.dropped.damaged += 1;
            continue;
        };
        let Some((body, check)) = text.rsplit_once(',') else {
            read.dropped.damaged += 1;
            continue;
        };
        let Some((row_text, row_id)) = body.rsplit_once(',') else {
            read.dropped.damaged += 1;
            continue;
        };
        let sound = format!("{:016x}", crate::files::Fnv1a64::of(body.as_bytes())) == check;
        if sound && row_id != id {
            read.dropped.foreign += 1;
            continue;
        }
        let parsed = if sound {
            parse_row(row_text, FIELDS)
        } else {
            None
        };
        let Some(cell) = parsed else {
            read.dropped.damaged += 1;
            continue;
        };
        // The values to 1e-12: a log axis's powf may differ in its last bit on a shard's
        // machine; another range differs by far more.
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        let of_grid = cell.cell < spec.cells()
            && spec.cell_xy(cell.cell) == (cell.ix, cell.iy)
            && same(xs[cell.ix], cell.x)
            && same(ys[cell.iy], cell.y);
        if !of_grid {
            read.dropped.foreign += 1;
        } else if std::mem::replace(&mut seen[cell.cell], true) {
            read.dropped.damaged += 1;
        } else {
            read.cells.push(cell);
        }
    }
    read
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(result: Option<CellResult>) -> MapCell {
        MapCell {
            cell: 7,
            ix: 1,
            iy: 2,
            x: 1234.5,
            y: 3.0e-5,
            result,
        }
    }

    fn ran() -> CellResult {
        CellResult {
            impact: Impact::Double,
            impact_paper: Impact::Single,
            motion: MotionClass::Periodic(3),
            lle_per_s: Some(-12.25),
            lle_uncertainty_per_s: None,
            section_motion: "period-3 (3 clusters; 1e-9 spread)".into(),
            poincare_clusters: 3,
            stats: DeltaStats {
                delta_max: 1.0e-4,
                delta_min: -2.5e-5,
                delta_mean: 0.1 + 0.2,
                delta_rms: 1.0 / 3.0,
                separated_fraction: 0.0,
                back_contact_fraction: 5e-324,
            },
            rms: [Some(1e-6), None, Some(std::f64::consts::PI), Some(-0.0)],
            delta_amplitude_fm_m: Some(2.0e-6),
            delta_amplitude_fr_m: None,
        }
    }

    #[test]
    fn a_row_reads_back_as_the_cell_it_was_written_from() {
        for c in [cell(Some(ran())), cell(None)] {
            let text = row(&c);
            assert_eq!(parse_row(&text, 26), Some(c.clone()), "{text}");
            assert_eq!(row(&parse_row(&text, 26).unwrap()), text);
        }
    }

    fn spec(x_to: f64) -> MapSpec {
        use crate::map::{Continuation, MapAxis};
        let axis = |key: &str, from, to, n| MapAxis {
            key: key.into(),
            from,
            to,
            n,
            log: false,
        };
        MapSpec {
            x: axis("omega", 1000.0, x_to, 3),
            y: axis("mesh.b", 1e-5, 4e-5, 3),
            continuation: Continuation::None,
            run: crate::sweep::SweepSpec::new(crate::sweep::OMEGA, 1.0, 1.0, 1),
        }
    }

    /// Every cell of `spec`, with results.
    fn cells_of(spec: &MapSpec) -> Vec<MapCell> {
        (0..spec.cells())
            .map(|c| {
                let (ix, iy) = spec.cell_xy(c);
                MapCell {
                    cell: c,
                    ix,
                    iy,
                    x: spec.x.values()[ix],
                    y: spec.y.values()[iy],
                    result: (c != 4).then(ran),
                }
            })
            .collect()
    }

    #[test]
    fn a_journal_reads_back_whole_and_its_torn_last_line_is_left_out() {
        let spec = spec(3000.0);
        let cells = cells_of(&spec);
        let text = journal(&spec, "00000000000000aa", &cells);
        let read = read_journal(&spec, "00000000000000aa", text.as_bytes());
        assert_eq!(read.cells, cells);
        assert_eq!(read.dropped, Dropped::default());
        let torn = &text[..text.len() - 7];
        let read = read_journal(&spec, "00000000000000aa", torn.as_bytes());
        assert_eq!(read.cells, cells[..cells.len() - 1]);
        assert_eq!(read.dropped.total(), 0);
    }

    #[test]
    fn journal_rows_of_another_map_or_changed_on_disk_are_dropped() {
        let (id, spec) = ("00000000000000aa", spec(3000.0));
        let cells = cells_of(&spec);
        // Another range, written under the same header: every row is another map's.
        let other = spec_with_other_range();
        let text = journal(&other, "00000000000000bb", &cells_of(&other));
        let read = read_journal(&spec, id, text.as_bytes());
        assert!(read.cells.is_empty());
        assert_eq!(read.dropped.foreign, cells.len());
        // The right id on rows of another grid (forged, or an old bug): the rows whose x is
        // not this grid's (ix 1 and 2) are still another map's.
        let text = journal(&spec, id, &cells_of(&other));
        let read = read_journal(&spec, id, text.as_bytes());
        assert_eq!(
            (read.cells.len(), read.dropped.foreign),
            (3, cells.len() - 3)
        );
        // NaN typed into a row, a line that is not UTF-8, a cell given twice.
        let text = journal(&spec, id, &cells);
        let mut lines: Vec<Vec<u8>> = text.lines().map(|l| l.as_bytes().to_vec()).collect();
        lines[1] = String::from_utf8(lines[1].clone())
            .unwrap()
            .replacen(",1e-4,", ",NaN,", 1)
            .into_bytes();
        lines[2] = b"\xff\xfe,,,".to_vec();
        let again = lines[3].clone();
        lines.push(again);
        let mut bytes = lines.join(&b'\n');
        bytes.push(b'\n');
        let read = read_journal(&spec, id, &bytes);
        assert_eq!(
            read.dropped,
            Dropped {
                foreign: 0,
                damaged: 3
            }
        );
        assert_eq!(read.cells.len(), cells.len() - 2);
        // A row whose numbers are not finite is not read even with a matching checksum.
        let mut nan = cells[0].clone();
        if let Some(r) = nan.result.as_mut() {
            r.stats.delta_max = f64::NAN;
        }
        let text = journal(&spec, id, &[nan]);
        assert_eq!(read_journal(&spec, id, text.as_bytes()).dropped.damaged, 1);
        // Another header (another version's journal, or map.csv itself): nothing is taken.
        let read = read_journal(&spec, id, table(&spec, &cells).as_bytes());
        assert_eq!((read.cells.len(), read.dropped.foreign), (0, cells.len()));
    }

    fn spec_with_other_range() -> MapSpec {
        spec(5000.0)
    }

    #[test]
    fn a_row_with_a_field_of_the_wrong_kind_is_not_read() {
        let text = row(&cell(Some(ran())));
        let bad = text.replacen("double", "doubled", 1);
        assert_eq!(parse_row(&bad, 26), None);
        let torn = &text[..text.len() - 10];
        assert_eq!(parse_row(torn, 26), None);
        let wrong_period = text.replacen(",period-3,3,", ",period-3,4,", 1);
        assert_eq!(parse_row(&wrong_period, 26), None);
    }
}
