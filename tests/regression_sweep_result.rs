//! Regression: every place in the window that wanted to know how far a background sweep had got
//! called `SweepJob::status()`, which also took the finished result out of its slot. A sweep
//! that finished between the app's poll and such a call lost its result, and the next poll
//! said "the sweep thread stopped without a result". Progress now has a reader of its own that
//! cannot consume anything; only `take_status` hands the result over.

use gearscope::app::sweep_worker::{SweepJob, SweepStatus};
use gearscope_core::params::Params;
use gearscope_core::sweep::SweepSpec;
use std::time::{Duration, Instant};

#[test]
fn reading_progress_never_consumes_the_result() {
    let mut spec = SweepSpec::omega_default(1000.0, 3000.0, 3);
    spec.t_min = 2e-3;
    spec.periods = 1.0;
    let job = SweepJob::start(Params::default_set(), spec, 1).expect("thread starts");
    let t0 = Instant::now();
    // Progress is read many times a frame (views, progress bar); the poll takes the status.
    loop {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "sweep did not finish"
        );
        for _ in 0..10 {
            let (done, total) = job.progress();
            assert!(done <= total && total == 3);
        }
        match job.take_status() {
            SweepStatus::Running { .. } => std::thread::sleep(Duration::from_millis(2)),
            SweepStatus::Finished(o) => {
                assert_eq!(o.points.len(), 3);
                break;
            }
            other => panic!("the result was lost: {other:?}"),
        }
    }
}
