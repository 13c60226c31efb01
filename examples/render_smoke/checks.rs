//! Checks of the helpers and of pixel orientation and colours, before anything is timed.

use anyhow::Result;
use gearscope_render::*;

/// Checks of the helpers and of pixel orientation/colour on a tiny target (density path
/// with per-point colours, a line); fails the run when something is off.
pub fn self_check(gpu: &GpuContext) -> Result<()> {
    use anyhow::ensure;
    for (v, step, want) in [
        (1e-5, 1e-5, "1e-5"),
        (2.5e-5, 5e-6, "2.5e-5"),
        (-2e-5, 1e-5, "-2e-5"),
        (0.02, 0.01, "0.02"),
        (-0.0, 0.01, "0"),
        (2000.0, 1000.0, "2000"),
        (1.5e6, 5e5, "1.5e6"),
    ] {
        let got = format_tick(v, step);
        ensure!(got == want, "format_tick({v}, {step}) = {got}, want {want}");
    }
    let ticks = nice_ticks(0.0, 0.1, 5);
    ensure!(
        ticks.len() == 6 && (ticks[1] - 0.02).abs() < 1e-12,
        "nice_ticks(0, 0.1, 5) = {ticks:?}"
    );
    // Involute outline: star-shaped (non-decreasing polar angle), between root and tip.
    let gear = GearGeometry {
        teeth: 50,
        module_m: 0.8e-3,
        pressure_angle_rad: 20f64.to_radians(),
    };
    let outline = gear.outline_m(8);
    let mut last = f64::NEG_INFINITY;
    for p in &outline {
        let mut a = p[1].atan2(p[0]);
        while a < last - 1e-9 {
            a += std::f64::consts::TAU;
        }
        ensure!(a >= last - 1e-9, "gear outline not star-shaped at {p:?}");
        let r = p[0].hypot(p[1]);
        ensure!(
            r >= gear.root_radius_m() - 1e-12 && r <= gear.tip_radius_m() + 1e-12,
            "outline radius {r} outside root..tip"
        );
        last = a;
    }

    // Pixels: data [-1, 1]², red points in the top-left quadrant, blue in the bottom-right,
    // a green line at y = −0.5 (data), on a 64×64 single-sample target.
    let size = [64, 64];
    let target = OffscreenTarget::new(gpu, size, 1)?;
    for cpu_splat in [true, false] {
        let format = target.format();
        let mut points = PointRenderer::new(&gpu.device, format)?;
        points.set_density_threshold(0);
        points.set_cpu_splat(cpu_splat);
        let mut lines = LineRenderer::new(&gpu.device, format)?;
        let view = PlotView::new(Viewport::full(size), [-1.0, 1.0], [-1.0, 1.0]);
        let mut pts = Vec::new();
        let mut cols = Vec::new();
        for i in 0..400 {
            let u = -0.9 + 0.8 * f32::from(i as u16 % 20) / 19.0;
            let v = 0.1 + 0.8 * f32::from(i as u16 / 20) / 19.0;
            pts.push([u, v]);
            cols.push([255, 0, 0, 255]);
            pts.push([-u, -v]);
            cols.push([0, 0, 255, 255]);
        }
        points.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[PointCloud {
                points: &pts,
                colors: PointColors::PerPoint(&cols),
                diameter_px: 3.0,
            }],
        )?;
        ensure!(points.uses_density(), "density path not taken");
        lines.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[Polyline {
                points: &[[-1.0, -0.5], [1.0, -0.5]],
                color: [0.0, 1.0, 0.0, 1.0],
                width_px: 3.0,
            }],
        )?;
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = target.begin_pass(&mut encoder, [1.0, 1.0, 1.0, 1.0]);
            points.paint(&mut pass);
            lines.paint(&mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
        let img = target.read_rgba(gpu)?;
        let px = |x: u32, y: u32| img.get_pixel(x, y).0;
        let (tl, br, line, bg) = (px(16, 16), px(47, 40), px(5, 48), px(48, 16));
        ensure!(
            tl[0] > 200 && tl[2] < 60,
            "top-left should be red (y up), got {tl:?} (cpu splat {cpu_splat})"
        );
        ensure!(
            br[2] > 200 && br[0] < 60,
            "bottom-right should be blue, got {br:?}"
        );
        ensure!(
            line[1] > 200 && line[0] < 60,
            "line at y = −0.5 should be green at row 48, got {line:?}"
        );
        ensure!(
            bg == [255, 255, 255, 255],
            "empty quadrant should be background, got {bg:?}"
        );
    }
    Ok(())
}
