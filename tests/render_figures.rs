//! The real wgpu path on whatever adapter is present (Mesa lavapipe in CI): every figure kind
//! renders at draft quality, and synthetic scenes match committed reference images.
//!
//! Reference tolerance: a pixel differs when any channel differs by more than
//! `CHANNEL_TOLERANCE`; at most `MAX_DIFFERING_SHARE` of the pixels may differ. On failure the
//! rendered image and a difference image are written to `target/render-diff/`. To accept a
//! deliberate change, run with `GEARSCOPE_BLESS=1` and look at the new references.
mod common;
#[path = "render_figures/vector.rs"]
mod vector;

use gearscope::figures::{
    build, render_figure, FigureData, FigureKind, FigureSettings, ImageFormat,
};
use gearscope_core::files::WritePolicy;
use gearscope_render::scene::{
    Band, Cloud, GearsView, Line, Marker, Panel, PanelKind, Plot2d, Scene, SceneRenderer,
    Waterfall3d,
};
use gearscope_render::{
    GearPair, GearPose, GearStyle, GpuContext, OffscreenTarget, OrbitCamera, PassFormat,
};
use std::path::{Path, PathBuf};

const CHANNEL_TOLERANCE: u8 = 40;
const MAX_DIFFERING_SHARE: f64 = 0.005;

fn gpu() -> GpuContext {
    common::private_runtime_dir();
    match GpuContext::new_headless() {
        Ok(g) => g,
        Err(e) => panic!("{e}"),
    }
}

fn renderer(gpu: &GpuContext) -> SceneRenderer {
    // One sample: the references must not depend on the adapter's MSAA support.
    SceneRenderer::new(gpu, PassFormat::figure(1), 4).expect("renderer")
}

/// Share of pixels that are not the background and the number of distinct colours.
fn ink(img: &image::RgbaImage) -> (f64, usize) {
    let bg = *img.get_pixel(0, 0);
    let mut colours = std::collections::HashSet::new();
    let mut inked = 0usize;
    for p in img.pixels() {
        if *p != bg {
            inked += 1;
        }
        if colours.len() < 5000 {
            colours.insert(p.0);
        }
    }
    (
        inked as f64 / (img.width() * img.height()) as f64,
        colours.len(),
    )
}

#[test]
fn every_figure_renders_at_draft_quality() {
    let gpu = gpu();
    let mut r = renderer(&gpu);
    let p = common::defaults();
    let settings = FigureSettings {
        omega: 3000.0,
        ..FigureSettings::default()
    };
    let mut data = FigureData::new(&p, settings);
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-figures-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    let size = [480, 300];
    for kind in FigureKind::ALL {
        let fig = build(kind, &mut data).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
        let stem = dir.join(kind.name());
        let png = stem.with_extension("png");
        render_figure(
            Some((&gpu, &mut r)),
            &fig,
            &data,
            size,
            None,
            &[ImageFormat::Png],
        )
        .and_then(|files| files.write(&stem, WritePolicy { force: true }))
        .unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
        vector::check_figure_formats(&mut r, &gpu, &fig, &data, &dir);
        let img = image::open(&png).expect("png").to_rgba8();
        assert_eq!([img.width(), img.height()], size, "{}", kind.name());
        let (share, colours) = ink(&img);
        assert!(
            share > 0.03 && colours > 20,
            "{} looks blank: {share:.3} inked, {colours} colours",
            kind.name()
        );
        let csv = std::fs::read_to_string(png.with_extension("csv")).expect("csv");
        assert!(csv.lines().count() > 1, "{} has no data", kind.name());
        // Tidy: one header of distinct names, then rows of its width (what pandas and Excel
        // read without options).
        let header: Vec<&str> = csv.lines().next().unwrap_or("").split(',').collect();
        let distinct: std::collections::HashSet<&&str> = header.iter().collect();
        assert_eq!(distinct.len(), header.len(), "{}: {header:?}", kind.name());
        for line in csv.lines().skip(1) {
            assert_eq!(
                line.split(',').count(),
                header.len(),
                "{}: {line}",
                kind.name()
            );
        }
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(png.with_extension("json")).expect("json"),
        )
        .expect("json");
        assert!(meta["adapter"].as_str().is_some_and(|a| !a.is_empty()));
        assert_eq!(meta["figure"], kind.name());
    }
    // Text at the printed sizes (under 6 pt, off the canvas, over other text or the data) is
    // checked on every figure laid out for one and two columns in tests/referee.rs.
}

// --- reference images -----------------------------------------------------------------------

/// A scene of one panel, `kind`, over the whole image, with no figure legend.
fn one_panel_scene(title: &str, note: &str, kind: PanelKind) -> Scene {
    Scene {
        legend: Vec::new(),
        title: title.into(),
        note: note.into(),
        panels: vec![Panel {
            area: [0.0, 0.0, 1.0, 1.0],
            kind,
        }],
    }
}

fn plot_scene() -> Scene {
    let sine: Vec<[f32; 2]> = (0..=400)
        .map(|i| {
            let t = i as f64 / 400.0 * 0.01;
            [
                t as f32,
                (8e-5 * (2.0 * std::f64::consts::PI * 300.0 * t).sin()) as f32,
            ]
        })
        .collect();
    let dots: Vec<[f32; 2]> = (0..30)
        .map(|i| {
            [
                i as f32 * 0.01 / 30.0,
                (6e-5 * ((i * 7 % 11) as f64 / 5.0 - 1.0)) as f32,
            ]
        })
        .collect();
    one_panel_scene(
        "Reference: lines, band, points",
        "synthetic data",
        PanelKind::Plot(Plot2d {
            x_range: [0.0, 0.01],
            y_range: [-1e-4, 1e-4],
            bands: vec![Band {
                y0: -5e-5,
                y1: 5e-5,
                color: [0.85, 0.87, 0.92, 1.0],
            }],
            lines: vec![Line {
                points: sine,
                color: [0.8, 0.1, 0.1, 1.0],
                width_px: 2.0,
            }],
            clouds: vec![Cloud {
                points: dots,
                color: [0.1, 0.3, 0.8, 1.0],
                diameter_px: 6.0,
                shape: gearscope_render::scene::MarkerShape::Circle,
            }],
            markers: vec![Marker {
                x: 0.005,
                label: "mid".into(),
                color: [0.4, 0.4, 0.4, 1.0],
            }],
            legend: vec![("legend".into(), [0.1, 0.3, 0.8, 1.0])],
            ..Plot2d::new("δ(t) with ±b", "time t [s]", "δ [m]")
        }),
    )
}

fn waterfall_scene() -> Scene {
    let (np, nf) = (20, 64);
    let mut heights = Vec::with_capacity(np * nf);
    for i in 0..np {
        for j in 0..nf {
            let f = j as f64 / (nf - 1) as f64;
            let peak = 0.2 + 0.6 * i as f64 / (np - 1) as f64;
            heights.push(((-((f - peak) / 0.08).powi(2)).exp() * 0.9 + 0.05) as f32);
        }
    }
    one_panel_scene(
        "Reference: waterfall",
        "",
        PanelKind::Waterfall(Waterfall3d {
            title: "moving peak".into(),
            x_label: "f [Hz]".into(),
            y_label: "A [m]".into(),
            z_label: "ω [rad/s]".into(),
            x_range: [0.0, 1000.0],
            y_range: [-8.0, -4.0],
            y_log: true,
            z_range: [200.0, 6000.0],
            heights,
            n_params: np,
            n_freqs: nf,
            order_lines: vec![(
                vec![[0.2, 0.0, 0.0], [0.8, 0.0, 1.0]],
                "f_m".into(),
                [0.85, 0.1, 0.1, 0.9],
            )],
            camera: OrbitCamera::default(),
            fit_camera: false,
            colour_bar: None,
        }),
    )
}

fn gears_scene() -> Scene {
    let pair = GearPair {
        z1: 20,
        z2: 30,
        module_m: 2e-3,
        pressure_angle_rad: 20f64.to_radians(),
    };
    one_panel_scene(
        "Reference: gears",
        "",
        PanelKind::Gears(GearsView {
            title: "z1 = 20, z2 = 30".into(),
            pair,
            pose: GearPose {
                phi1_rad: 0.05,
                phi2_rad: 0.05 * 20.0 / 30.0,
                ..Default::default()
            },
            style: GearStyle::default(),
            centre_m: [0.025, 0.0],
            width_m: 0.12,
            notes: vec!["contact: drive flank".into()],
        }),
    )
}

fn diff_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("render-diff")
}

fn compare_with_reference(name: &str, scene: &Scene) {
    let gpu = gpu();
    let mut r = renderer(&gpu);
    let size = [480, 300];
    let target = OffscreenTarget::with_format(&gpu, size, r.format()).expect("target");
    let img = r.render_to_image(&gpu, &target, scene).expect("render");
    let reference_path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference")
        .join(format!("{name}.png"));
    if std::env::var_os("GEARSCOPE_BLESS").is_some() {
        std::fs::create_dir_all(reference_path.parent().expect("dir")).expect("dir");
        img.save(&reference_path).expect("write reference");
        return;
    }
    let reference = image::open(&reference_path)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (run with GEARSCOPE_BLESS=1 to create it)",
                reference_path.display()
            )
        })
        .to_rgba8();
    assert_eq!(reference.dimensions(), img.dimensions());
    let mut diff = image::RgbaImage::new(size[0], size[1]);
    let mut differing = 0usize;
    for (x, y, p) in img.enumerate_pixels() {
        let q = reference.get_pixel(x, y);
        let d = (0..4).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
        if d > CHANNEL_TOLERANCE {
            differing += 1;
            diff.put_pixel(x, y, image::Rgba([255, 0, 0, 255]));
        } else {
            let g = 255 - d.saturating_mul(4);
            diff.put_pixel(x, y, image::Rgba([g, g, g, 255]));
        }
    }
    let share = differing as f64 / (size[0] * size[1]) as f64;
    if share > MAX_DIFFERING_SHARE {
        let dir = diff_dir();
        std::fs::create_dir_all(&dir).expect("diff dir");
        img.save(dir.join(format!("{name}-actual.png")))
            .expect("save");
        diff.save(dir.join(format!("{name}-diff.png")))
            .expect("save");
        panic!(
            "{name}: {:.2} % of pixels differ by more than {CHANNEL_TOLERANCE} (allowed {:.2} %); see {}",
            share * 100.0,
            MAX_DIFFERING_SHARE * 100.0,
            dir.display()
        );
    }
}

#[test]
fn plot_matches_reference() {
    compare_with_reference("plot", &plot_scene());
}

#[test]
fn waterfall_matches_reference() {
    compare_with_reference("waterfall", &waterfall_scene());
}

#[test]
fn gears_match_reference() {
    compare_with_reference("gears", &gears_scene());
}

#[test]
fn invalid_target_size_is_an_error() {
    let gpu = gpu();
    let r = renderer(&gpu);
    assert!(OffscreenTarget::with_format(&gpu, [0, 10], r.format()).is_err());
}

/// With λ1 measured, the bifurcation figure gains its strip: a third panel of λ1 per Tc with
/// one point per sweep point, coloured by motion type, and the exponents in the sidecar facts.
#[test]
fn bifurcation_figure_gains_a_lyapunov_strip() {
    let p = common::defaults();
    let settings = FigureSettings {
        lyapunov: true,
        ..FigureSettings::default()
    };
    let mut data = FigureData::new(&p, settings);
    let fig = build(FigureKind::BifurcationOmega, &mut data).expect("figure");
    assert_eq!(fig.scene.panels.len(), 3, "two diagrams and the strip");
    let facts = fig.facts["lyapunov"]
        .as_array()
        .expect("exponents in the facts");
    assert!(facts.len() > 10, "{} points with λ1", facts.len());
    // The chaotic band of the default set (README, docs/MOTION-RANGES.md) shows as λ1 > 0.
    assert!(facts.iter().any(|f| f["value"]
        .as_f64()
        .is_some_and(|w| (2600.0..4900.0).contains(&w))
        && f["motion"] == "chaotic"));
}
