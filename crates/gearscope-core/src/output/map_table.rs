//! `map.csv` and the map journals: the one place a map's cells become text, and text from disk
//! (a journal, a shard's part) becomes cells again. A row read back is the row written, byte
//! for byte: numbers are written as the shortest text that round-trips.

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
    let number = |s: &str| s.parse::<f64>().ok();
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

/// The cells already in a journal's (or a finished `map.csv`'s) text: its whole rows after
/// the header, of cells this grid has.
pub fn read_cells(spec: &MapSpec, text: &str) -> Vec<MapCell> {
    let header = header(spec);
    let fields = header.split(',').count();
    let mut lines = text.split_inclusive('\n');
    if lines.next().map(|h| h.trim_end()) != Some(header.as_str()) {
        return Vec::new();
    }
    lines
        // A torn last line (a kill mid-write) has no newline: it does not count.
        .filter(|l| l.ends_with('\n'))
        .map(|l| l.trim_end_matches('\n'))
        .filter_map(|l| parse_row(l, fields))
        // A row of a cell this grid does not have is not this map's.
        .filter(|c| c.cell < spec.cells() && spec.cell_xy(c.cell) == (c.ix, c.iy))
        .collect()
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
