//! Smoke test of the GPU renderer: one figure per primitive, written to /tmp/render_smoke/,
//! with frame times (render + readback) at 800×500 and 1280×800.
//!
//! Run: `cargo run --example render_smoke`

mod baseline;
mod checks;
mod gears;
mod harness;
mod plot;
mod waterfall;

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use gearscope_render::*;

use baseline::{BaselineAxes, BaselineScene};
use gears::GearScene;
use harness::{Frame, Renderers, Scene};
use plot::{time_point_zoom, PlotScene};
use waterfall::WaterfallScene;

const OUT_DIR: &str = "/tmp/render_smoke";
const TIMED_FRAMES: usize = 9;

struct Timing {
    prepare_ms: f64,
    first_ms: f64,
    median_ms: f64,
    min_ms: f64,
}

/// Prepares the scene for the target (waiting for the GPU work it submits), renders a first
/// frame (shader JIT on software adapters) and `TIMED_FRAMES` timed frames, each including
/// the readback; optionally saves the last frame as a PNG.
fn run_scene(
    scene: &mut dyn Scene,
    r: &mut Renderers,
    gpu: &GpuContext,
    target: &OffscreenTarget,
    save_as: Option<&Path>,
) -> Result<Timing> {
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    let t0 = Instant::now();
    scene.prepare(r, gpu, target.size_px())?;
    gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
    let prepare_ms = ms(t0);

    let mut frame = Frame { r, gpu, target };
    let t1 = Instant::now();
    scene.draw(&mut frame)?;
    let mut img = target.read_rgba(gpu)?;
    let first_ms = ms(t1);

    let mut times = Vec::with_capacity(TIMED_FRAMES);
    for _ in 0..TIMED_FRAMES {
        let t = Instant::now();
        scene.draw(&mut frame)?;
        img = target.read_rgba(gpu)?;
        times.push(ms(t));
    }
    times.sort_by(f64::total_cmp);

    if let Some(path) = save_as {
        std::fs::write(path, encode_png(&img)?)?;
        println!("  wrote {}", path.display());
    }
    Ok(Timing {
        prepare_ms,
        first_ms,
        median_ms: times[times.len() / 2],
        min_ms: times[0],
    })
}

fn main() -> Result<()> {
    let t_init = Instant::now();
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_info());
    println!(
        "device ready in {:.0} ms",
        t_init.elapsed().as_secs_f64() * 1e3
    );
    std::fs::create_dir_all(OUT_DIR).with_context(|| format!("creating {OUT_DIR}"))?;
    checks::self_check(&gpu)?;
    println!("self-check passed (tick labels, involute outline, pixel orientation and colours)");

    let mut scenes: Vec<Box<dyn Scene>> = vec![
        Box::new(BaselineScene {
            axes: BaselineAxes::None,
        }),
        Box::new(BaselineScene {
            axes: BaselineAxes::Egui,
        }),
        Box::new(BaselineScene {
            axes: BaselineAxes::Gpu,
        }),
        Box::new(PlotScene::new()),
        Box::new(WaterfallScene::new()),
        Box::new(GearScene::new(false)),
        Box::new(GearScene::new(true)),
    ];
    // PNGs come from the 4× MSAA run; the 1× run shows what MSAA costs on this adapter.
    for (run, max_samples) in [4, 1].into_iter().enumerate() {
        let small = OffscreenTarget::new(&gpu, [800, 500], max_samples)?;
        let large = OffscreenTarget::new(&gpu, [1280, 800], max_samples)?;
        let format = small.format();
        let t = Instant::now();
        let mut r = Renderers::new(&gpu, format)?;
        println!(
            "\n{:?}, {}× MSAA, depth {:?}; renderers created in {:.0} ms; frame = render + readback, {TIMED_FRAMES} frames",
            format.color,
            format.sample_count,
            format.depth,
            t.elapsed().as_secs_f64() * 1e3
        );
        println!(
            "{:<20} {:>10} {:>13} {:>15} {:>14} {:>11}",
            "scene", "size", "prepare [ms]", "1st frame [ms]", "median [ms]", "min [ms]"
        );
        for scene in &mut scenes {
            for (target, save) in [(&small, true), (&large, false)] {
                // 4× MSAA images in OUT_DIR, the 1× ones beside them for comparison.
                let suffix = if run == 0 { "" } else { "_msaa1" };
                let path = Path::new(OUT_DIR).join(format!("{}{suffix}.png", scene.name()));
                let save = save && !scene.name().starts_with("baseline");
                let t = run_scene(
                    scene.as_mut(),
                    &mut r,
                    &gpu,
                    target,
                    save.then_some(path.as_path()),
                )?;
                let [w, h] = target.size_px();
                println!(
                    "{:<20} {:>10} {:>13.1} {:>15.1} {:>14.1} {:>11.1}",
                    scene.name(),
                    format!("{w}×{h}"),
                    t.prepare_ms,
                    t.first_ms,
                    t.median_ms,
                    t.min_ms
                );
                if scene.name() == "a_lines_points" {
                    let ms = time_point_zoom(&mut r, &gpu, [w, h])?;
                    println!("  └ zoom of the 10^6 points (PointRenderer::set_view): {ms:.1} ms");
                }
            }
        }
    }
    Ok(())
}
