//! Same inputs, same outputs, whatever the thread count; a committed digest guards against
//! unintended changes of the numerics (update it only with a reason in the commit message).
mod common;

use gearscope_core::sweep::{run_sweep, SweepPoint, SweepSpec};

fn digest(points: &[SweepPoint]) -> u64 {
    // FNV-1a over the bits of everything a sweep reports.
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    };
    for p in points {
        eat(p.value);
        eat(p.stats.delta_max);
        eat(p.stats.delta_min);
        eat(p.stats.delta_rms);
        for s in &p.poincare {
            s.q.iter().chain(s.v.iter()).for_each(|&x| eat(x));
        }
        for (_, sp) in &p.spectra {
            sp.amplitude.iter().for_each(|&x| eat(x));
        }
    }
    h
}

fn small_sweep() -> SweepSpec {
    let mut spec = SweepSpec::omega_default(1000.0, 6000.0, 6);
    spec.t_min = 0.01;
    spec.periods = 5.0;
    spec
}

fn run_with_threads(threads: usize, spec: &SweepSpec) -> Vec<SweepPoint> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| run_sweep(&common::defaults(), spec, None, &|| {}).expect("sweep"))
}

#[test]
fn sweep_is_identical_for_one_and_many_threads() {
    let spec = small_sweep();
    let one = digest(&run_with_threads(1, &spec));
    let three = digest(&run_with_threads(3, &spec));
    assert_eq!(one, three);
}

#[test]
fn continued_sweep_is_identical_for_one_and_many_threads() {
    let mut spec = small_sweep();
    spec.continue_state = true;
    spec.down = true;
    assert_eq!(
        digest(&run_with_threads(1, &spec)),
        digest(&run_with_threads(2, &spec))
    );
}

/// Committed digest of `small_sweep` (x86-64 Linux, glibc libm).
const DIGEST: u64 = 0xbacc463df288fa33;

#[test]
fn sweep_digest_is_unchanged() {
    let d = digest(&run_with_threads(2, &small_sweep()));
    if DIGEST == 0 {
        panic!("set DIGEST to {d:#x}");
    }
    assert_eq!(d, DIGEST, "numerics changed: digest {d:#x}");
}

/// A case run inside a lockstep batch gives exactly what it gives alone.
#[test]
fn batch_lane_equals_single_run() {
    use gearscope_core::sim::{run_case, run_cases, CaseSpec};
    use gearscope_core::solver::Method;
    let p = common::defaults();
    // Different speeds, lengths and one different backlash: lanes finish at different steps.
    let cases: Vec<_> = [850.0, 3850.0, 4500.0, 6000.0, 1200.0]
        .iter()
        .enumerate()
        .map(|(i, &w)| {
            let mut q = p.clone();
            if i == 4 {
                q.mesh.b = 3e-5;
            }
            (
                q,
                CaseSpec::new(w, 0.004 + 0.002 * i as f64, Method::Newmark, 2.5e-7),
            )
        })
        .collect();
    let batch = run_cases(&cases);
    for ((q, spec), b) in cases.iter().zip(batch) {
        let b = b.expect("valid");
        let single = run_case(q, spec, &mut |_, _| {}).expect("valid");
        assert_eq!(b.steady.len(), single.steady.len());
        for (x, y) in b.steady.iter().zip(&single.steady) {
            assert_eq!(
                x.q.map(f64::to_bits),
                y.q.map(f64::to_bits),
                "omega {}",
                spec.omega
            );
            assert_eq!(x.delta.to_bits(), y.delta.to_bits());
        }
        assert_eq!(b.final_state, single.final_state);
    }
}
