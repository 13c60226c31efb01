//! A sweep's files hold what was computed: the waterfall CSV is tidy (one header, one value per
//! column, every row the same width), keeps each point's bins up to the frequency the waterfall
//! figure plots and no further, at the stated precision; the Arrow file holds every bin of
//! every spectrum and reads back to the computed amplitudes.

mod common;

use gearscope_core::output::{self, SPECTRA_ARROW, WATERFALL_CSV};
use gearscope_core::sweep::{run_sweep, SweepPoint, SweepSpec};

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The sweep's files in a fresh temporary directory (returned).
fn write_set(name: &str, spec: &SweepSpec, points: &[SweepPoint]) -> std::path::PathBuf {
    let dir = temp_dir(name).join("out");
    let set = gearscope_core::files::OutputSet::create(
        &dir,
        gearscope_core::files::WritePolicy::default(),
        "sweep.json",
    )
    .expect("output set");
    output::write_sweep(set, spec, points).expect("write");
    dir
}

fn small_omega_sweep() -> (SweepSpec, Vec<SweepPoint>) {
    let p = common::defaults();
    let mut spec = SweepSpec::omega_default(1000.0, 4000.0, 3);
    spec.t_min = 0.01;
    spec.periods = 3.0;
    spec.full_spectra = true;
    let points = run_sweep(&p, &spec, None, &|| {}).expect("sweep");
    (spec, points)
}

#[test]
fn waterfall_csv_is_tidy_cropped_to_the_plot_and_arrow_holds_every_bin() {
    let (spec, points) = small_omega_sweep();
    let dir = write_set("sweep-files", &spec, &points);

    // The CSV: one header without repeats, then rows of the same width.
    let text = std::fs::read_to_string(dir.join(WATERFALL_CSV)).expect("csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(
        header,
        [
            "omega",
            "frequency_hz",
            "amplitude_y1_m",
            "amplitude_theta1_rad",
            "amplitude_delta_m"
        ]
    );
    let mut rows_of: Vec<Vec<[f64; 5]>> = vec![Vec::new(); points.len()];
    for line in lines {
        let cols: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().expect("a number in every column"))
            .collect();
        assert_eq!(cols.len(), header.len(), "{line}");
        let i = points
            .iter()
            .position(|p| p.value == cols[0])
            .expect("the key is a sweep value, exactly");
        rows_of[i].push([cols[0], cols[1], cols[2], cols[3], cols[4]]);
    }
    let top_f_m = points.iter().map(|p| p.f_m).fold(0.0, f64::max);
    for (pt, rows) in points.iter().zip(&rows_of) {
        let sp = |sig| {
            &pt.spectra
                .iter()
                .find(|(s, _)| *s == sig)
                .expect("spectrum")
                .1
        };
        let delta = sp(gearscope_core::sim::Signal::Delta);
        // The ω waterfall plots every slice to 1.3 f_m of the top speed: a bin is kept iff
        // it lies at or below that (and within the computed spectrum).
        let f_plot = 1.3 * top_f_m;
        let expected_bins = (1..delta.amplitude.len())
            .filter(|&k| delta.frequency(k) <= f_plot * (1.0 + 1e-12))
            .count();
        assert_eq!(rows.len(), expected_bins, "point {}", pt.value);
        assert!(
            rows.len() < delta.amplitude.len() - 1 || delta.frequency(rows.len()) <= f_plot,
            "cropped where the plot ends"
        );
        for (k, r) in rows.iter().enumerate() {
            let bin = k + 1;
            assert!(
                (r[1] - delta.frequency(bin)).abs() <= 0.005 + 1e-9,
                "frequency"
            );
            let exact = delta.amplitude[bin];
            // Four significant digits: relative error ≤ 5e-4.
            assert!(
                (r[4] - exact).abs() <= 5.1e-4 * exact.abs() + 1e-300,
                "amplitude {} vs {exact}",
                r[4]
            );
        }
    }

    // The Arrow file: every bin of every point, amplitudes as f32 of the computed ones.
    let file = std::fs::File::open(dir.join(SPECTRA_ARROW)).expect("arrow file");
    let reader = arrow_ipc::reader::FileReader::try_new(file, None).expect("Arrow IPC file");
    let names: Vec<String> = reader
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    assert_eq!(
        names,
        [
            "omega",
            "frequency_hz",
            "order_fr",
            "amplitude_y1_m",
            "amplitude_theta1_rad",
            "amplitude_delta_m"
        ]
    );
    let mut key = Vec::new();
    let mut freq = Vec::new();
    let mut order = Vec::new();
    let mut amp_delta = Vec::new();
    for batch in reader {
        let batch = batch.expect("batch");
        let col = |i: usize| batch.column(i).clone();
        use arrow_array::cast::AsArray;
        use arrow_array::types::{Float32Type, Float64Type};
        key.extend(
            col(0)
                .as_primitive::<Float64Type>()
                .values()
                .iter()
                .copied(),
        );
        freq.extend(
            col(1)
                .as_primitive::<Float32Type>()
                .values()
                .iter()
                .copied(),
        );
        order.extend(
            col(2)
                .as_primitive::<Float32Type>()
                .values()
                .iter()
                .copied(),
        );
        amp_delta.extend(
            col(5)
                .as_primitive::<Float32Type>()
                .values()
                .iter()
                .copied(),
        );
    }
    let mut at = 0;
    for pt in &points {
        let delta = &pt
            .spectra
            .iter()
            .find(|(s, _)| *s == gearscope_core::sim::Signal::Delta)
            .expect("spectrum")
            .1;
        for bin in 1..delta.amplitude.len() {
            assert_eq!(key[at], pt.value);
            assert_eq!(freq[at], delta.frequency(bin) as f32);
            assert!(((order[at] as f64) - delta.frequency(bin) / pt.f_r).abs() < 1e-5 * bin as f64);
            assert_eq!(amp_delta[at], delta.amplitude[bin] as f32);
            at += 1;
        }
    }
    assert_eq!(at, key.len(), "no rows beyond the spectra");
    let _ = std::fs::remove_dir_all(dir.parent().expect("parent"));
}

#[test]
fn default_sweep_writes_no_arrow_file() {
    let (mut spec, points) = small_omega_sweep();
    spec.full_spectra = false;
    let dir = write_set("sweep-files-default", &spec, &points);
    assert!(dir.join(WATERFALL_CSV).exists());
    assert!(!dir.join(SPECTRA_ARROW).exists());
    let _ = std::fs::remove_dir_all(dir.parent().expect("parent"));
}
