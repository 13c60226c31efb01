//! Spectra, impact classes and period detection on synthetic data with known answers.
use gearscope_core::analysis::{
    detect_period, order_label, Impact, Motion, Spectrum, SteadyWindow, TimeGrid,
};

#[test]
fn fft_amplitude_and_frequency_of_sinusoids() {
    // 1000 samples over 0.1 s: 10 Hz bins. 1.5 + 2 sin(2π 50 t + 0.3) + 0.25 cos(2π 120 t).
    let n = 1000;
    let dt = 1e-4;
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            1.5 + 2.0 * (2.0 * std::f64::consts::PI * 50.0 * t + 0.3).sin()
                + 0.25 * (2.0 * std::f64::consts::PI * 120.0 * t).cos()
        })
        .collect();
    let s = Spectrum::of(&x, dt);
    assert!((s.df - 10.0).abs() < 1e-12);
    assert!((s.amplitude[0] - 1.5).abs() < 1e-12);
    assert!((s.at(50.0) - 2.0).abs() < 1e-12);
    assert!((s.at(120.0) - 0.25).abs() < 1e-12);
    assert!(s.at(70.0).abs() < 1e-12);
    let peaks = s.peaks(2, 10.0, 50.0);
    assert!(
        (peaks[0].frequency_hz - 50.0).abs() < 1e-9 && (peaks[1].frequency_hz - 120.0).abs() < 1e-9
    );
}

#[test]
fn odd_length_spectrum_keeps_amplitudes() {
    let n = 999;
    let dt = 1.0 / 999.0;
    let x: Vec<f64> = (0..n)
        .map(|i| 0.7 * (2.0 * std::f64::consts::PI * 7.0 * i as f64 * dt).sin())
        .collect();
    let s = Spectrum::of(&x, dt);
    assert!((s.at(7.0) - 0.7).abs() < 1e-12);
}

#[test]
fn order_labels() {
    let (fr, fm) = (10.0, 500.0); // z1 = 50
    assert_eq!(order_label(10.0, fr, fm), "f_r");
    assert_eq!(order_label(500.0, fr, fm), "f_m");
    assert_eq!(order_label(1000.0, fr, fm), "2f_m");
    assert_eq!(order_label(520.0, fr, fm), "f_m+2f_r");
    assert_eq!(order_label(490.0, fr, fm), "f_m-f_r");
    assert_eq!(order_label(30.0, fr, fm), "3f_r");
}

#[test]
fn impact_classes_at_their_boundaries() {
    let b = 5e-5;
    let eps = 1e-12;
    // Conventional: by δmin alone.
    assert_eq!(Impact::conventional(b + eps, b), Impact::None);
    assert_eq!(Impact::conventional(b, b), Impact::Single);
    assert_eq!(Impact::conventional(0.0, b), Impact::Single);
    assert_eq!(Impact::conventional(-b, b), Impact::Single);
    assert_eq!(Impact::conventional(-b - eps, b), Impact::Double);
    // Paper's literal definition: a loaded pair in permanent contact is "single-sided".
    assert_eq!(Impact::paper(b - eps, -b + eps, b), Impact::None);
    assert_eq!(Impact::paper(2.0 * b, 1.5 * b, b), Impact::Single);
    assert_eq!(Impact::paper(b - eps, -2.0 * b, b), Impact::Single);
    assert_eq!(Impact::paper(b + eps, -b - eps, b), Impact::Double);
}

#[test]
fn period_detection() {
    let scale = [1.0];
    let pts = |seq: &[f64]| seq.iter().map(|&x| vec![x]).collect::<Vec<_>>();
    assert_eq!(
        detect_period(&pts(&[1.0; 12]), &scale, 1e-3, 6),
        Motion::Periodic(1)
    );
    let p3: Vec<f64> = (0..12).map(|i| [0.1, 0.5, 0.9][i % 3]).collect();
    assert_eq!(
        detect_period(&pts(&p3), &scale, 1e-3, 6),
        Motion::Periodic(3)
    );
    let irrational: Vec<f64> = (0..40).map(|i| (i as f64 * 2f64.sqrt()).fract()).collect();
    assert_eq!(
        detect_period(&pts(&irrational), &scale, 1e-3, 16),
        Motion::Aperiodic
    );
}

#[test]
fn time_grid_puts_revolutions_and_common_periods_on_steps() {
    for omega in [200.0, 850.0, 3850.0, 6000.0] {
        let g = TimeGrid::new(
            omega,
            2.5e-7,
            50,
            75,
            2.0 * std::f64::consts::PI * 31535.0,
            false,
        );
        assert!(
            g.dt <= 2.5e-7 && g.dt > 2.5e-7 * (1.0 - 1.0 / 800.0),
            "dt {}",
            g.dt
        );
        let rev = g.steps_per_rev() as f64 * g.dt;
        assert!((rev - 2.0 * std::f64::consts::PI / omega).abs() < 1e-15);
        assert_eq!(g.revs_per_common_period, 3);
        // At least 4 samples per mesh-mode period and 16 per mesh period.
        let sample = g.dt * g.stride as f64;
        assert!(sample <= 1.0 / (4.0 * 31535.0) + 1e-15);
        assert!(sample <= 2.0 * std::f64::consts::PI / omega / (16.0 * 50.0) + 1e-15);
        let w = SteadyWindow::new(&g, (0.1f64).max(10.0 * g.common_period()), 0.6);
        assert!(w.common_periods >= 4);
        assert_eq!(w.steps() % g.steps_per_common_period(), 0);
        assert!(w.start_step as f64 >= 0.6 * w.total_steps as f64 - 1.0);
    }
}

#[test]
fn cluster_count() {
    use gearscope_core::analysis::count_clusters;
    let pts: Vec<Vec<f64>> = [0.1, 0.5, 0.1000001, 0.9, 0.5, 0.9]
        .iter()
        .map(|&x| vec![x])
        .collect();
    assert_eq!(count_clusters(&pts, &[1.0], 1e-3), 3);
    assert_eq!(count_clusters(&pts, &[1.0], 0.5), 2);
    assert_eq!(count_clusters(&pts, &[1.0], 0.9), 1);
}
