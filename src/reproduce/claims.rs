//! The paper's statements about its Figs. 2–11, as data: each a peak or a jump of an order's
//! amplitude in a sweep, the motion over a range, or the impact class at a value.

use super::*;

/// Which spectral line of a signal.
#[derive(Debug, Clone, Copy)]
pub(super) enum Order {
    Rotation,
    Mesh,
}

impl Order {
    pub(super) fn name(self) -> &'static str {
        match self {
            Order::Rotation => "f_r",
            Order::Mesh => "f_m",
        }
    }
}

/// A statement of the paper, as data.
pub(super) enum Claim {
    /// The order's amplitude of `signal` peaks at `at` over the sweep (within `lo..=hi`).
    Peak {
        axis: &'static Quantity,
        signal: Signal,
        order: Order,
        at: f64,
        within: (f64, f64),
        text: &'static str,
    },
    /// The order's amplitude jumps (down or up) near `at`.
    Jump {
        axis: &'static Quantity,
        signal: Signal,
        order: Order,
        at: f64,
        down: bool,
        text: &'static str,
    },
    /// f_r is larger than f_m in `signal` over `lo..=hi`.
    Dominant {
        axis: &'static Quantity,
        signal: Signal,
        lo: f64,
        hi: f64,
        text: &'static str,
    },
    /// The motion over `lo..=hi` is one of `classes` (paper's words, as the classifier names).
    Motion {
        axis: &'static Quantity,
        lo: f64,
        hi: f64,
        classes: &'static [&'static str],
        text: &'static str,
    },
    /// The impact class at `value`.
    Impact {
        axis: &'static Quantity,
        value: f64,
        paper: Impact,
    },
}

pub(super) fn claims() -> Vec<(u32, &'static str, Vec<Claim>)> {
    use Claim::*;
    const W: &Quantity = &OMEGA;
    const B: &Quantity = &BACKLASH;
    const E: &Quantity = &ERROR_AMPLITUDE;
    let (y1, th1) = (Signal::Y1, Signal::Theta1);
    let all = |a: &'static Quantity| paper_sweep(a).range;
    vec![
        (
            3,
            "3-D frequency spectrum against ω",
            vec![
                Peak {
                    axis: W,
                    signal: th1,
                    order: Order::Mesh,
                    at: 850.0,
                    within: (200.0, 1500.0),
                    text: "torsional: the amplitude of f_m reaches its peak at ω = 850 rad/s",
                },
                Jump {
                    axis: W,
                    signal: th1,
                    order: Order::Mesh,
                    at: 900.0,
                    down: true,
                    text: "torsional: at ω = 900 rad/s the amplitude of f_m drops (jump down)",
                },
                Peak {
                    axis: W,
                    signal: th1,
                    order: Order::Rotation,
                    at: 3900.0,
                    within: all(W),
                    text: "torsional: f_r peaks at ω = 3900 rad/s, the torsional primary resonance",
                },
            ],
        ),
        (
            4,
            "Bifurcation diagram against ω",
            vec![
                Motion {
                    axis: W,
                    lo: 200.0,
                    hi: 250.0,
                    classes: &["period"],
                    text: "period-1 at ω ≤ 250 rad/s",
                },
                Motion {
                    axis: W,
                    lo: 300.0,
                    hi: 850.0,
                    classes: &["quasi-periodic"],
                    text: "quasi-periodic from 300 to 850 rad/s, jump at 850",
                },
                Motion {
                    axis: W,
                    lo: 900.0,
                    hi: 1100.0,
                    classes: &["chaotic"],
                    text: "slight chaos in [900, 1100] rad/s",
                },
                Motion {
                    axis: W,
                    lo: 1150.0,
                    hi: 5000.0,
                    classes: &["quasi-periodic", "chaotic"],
                    text: "quasi-periodic and chaotic in 1150 < ω < 5000 rad/s",
                },
                Motion {
                    axis: W,
                    lo: 5050.0,
                    hi: 6000.0,
                    classes: &["quasi-periodic"],
                    text: "chaos turns quasi-periodic above 5000 rad/s",
                },
            ],
        ),
        (
            5,
            "Tooth impact against ω",
            vec![
                Impact {
                    axis: W,
                    value: 850.0,
                    paper: gearscope_core::analysis::Impact::None,
                },
                Impact {
                    axis: W,
                    value: 3850.0,
                    paper: gearscope_core::analysis::Impact::Double,
                },
                Impact {
                    axis: W,
                    value: 4500.0,
                    paper: gearscope_core::analysis::Impact::Double,
                },
                Impact {
                    axis: W,
                    value: 6000.0,
                    paper: gearscope_core::analysis::Impact::Single,
                },
            ],
        ),
        (
            6,
            "3-D frequency spectrum against b",
            vec![
                Peak {
                    axis: B,
                    signal: y1,
                    order: Order::Mesh,
                    at: 4.8e-5,
                    within: all(B),
                    text: "lateral: the amplitude of f_m peaks at b = 4.8e-5 m",
                },
                Jump {
                    axis: B,
                    signal: y1,
                    order: Order::Mesh,
                    at: 5.0e-5,
                    down: true,
                    text: "lateral: the amplitude of f_m jumps at b = 5.0e-5 m",
                },
                Peak {
                    axis: B,
                    signal: th1,
                    order: Order::Mesh,
                    at: 4.8e-5,
                    within: all(B),
                    text: "torsional: f_m reaches its peak close to b = 4.8e-5 m",
                },
            ],
        ),
        (
            7,
            "Bifurcation diagram against b",
            vec![
                Motion {
                    axis: B,
                    lo: 2.0e-5,
                    hi: 5.1e-5,
                    classes: &["quasi-periodic"],
                    text: "quasi-periodic from 2.0e-5 to 5.1e-5 m",
                },
                Motion {
                    axis: B,
                    lo: 5.2e-5,
                    hi: 5.5e-5,
                    classes: &["chaotic"],
                    text: "chaotic from 5.2e-5 to 5.5e-5 m",
                },
                Motion {
                    axis: B,
                    lo: 5.6e-5,
                    hi: 6.1e-5,
                    classes: &["quasi-periodic"],
                    text: "quasi-periodic from 5.6e-5 to 6.1e-5 m",
                },
                Motion {
                    axis: B,
                    lo: 6.2e-5,
                    hi: 6.7e-5,
                    classes: &["chaotic"],
                    text: "chaotic again from 6.2e-5 to 6.7e-5 m",
                },
                Motion {
                    axis: B,
                    lo: 6.8e-5,
                    hi: 1.0e-4,
                    classes: &["period", "quasi-periodic"],
                    text: "nT-periodic (lateral) / quasi-periodic (torsional) above 6.8e-5 m",
                },
            ],
        ),
        (
            8,
            "Tooth impact against b",
            vec![
                Impact {
                    axis: B,
                    value: 3.0e-5,
                    paper: gearscope_core::analysis::Impact::None,
                },
                Impact {
                    axis: B,
                    value: 5.3e-5,
                    paper: gearscope_core::analysis::Impact::Single,
                },
                Impact {
                    axis: B,
                    value: 7.5e-5,
                    paper: gearscope_core::analysis::Impact::Double,
                },
                Impact {
                    axis: B,
                    value: 1.0e-4,
                    paper: gearscope_core::analysis::Impact::None,
                },
            ],
        ),
        (
            9,
            "3-D frequency spectrum against e_r",
            vec![
                Dominant {
                    axis: E,
                    signal: y1,
                    lo: 0.0,
                    hi: 1.05e-5,
                    text: "lateral: at light e_r (up to 1.05e-5 m) f_r is larger than f_m",
                },
                Jump {
                    axis: E,
                    signal: th1,
                    order: Order::Mesh,
                    at: 1.2e-5,
                    down: false,
                    text: "torsional: the amplitude of f_m jumps at e_r = 1.2e-5 m",
                },
            ],
        ),
        (
            10,
            "Bifurcation diagram against e_r",
            vec![
                Motion {
                    axis: E,
                    lo: 0.0,
                    hi: 0.9e-5,
                    classes: &["quasi-periodic"],
                    text: "quasi-periodic from 0 to 0.9e-5 m",
                },
                Motion {
                    axis: E,
                    lo: 1.05e-5,
                    hi: 1.8e-5,
                    classes: &["chaotic"],
                    text: "chaotic from 1.05e-5 to 1.8e-5 m",
                },
                Motion {
                    axis: E,
                    lo: 1.95e-5,
                    hi: 5.1e-5,
                    classes: &["quasi-periodic"],
                    text: "quasi-periodic above 1.95e-5 m",
                },
            ],
        ),
        (
            11,
            "Tooth impact against e_r",
            vec![
                Impact {
                    axis: E,
                    value: 0.0,
                    paper: gearscope_core::analysis::Impact::None,
                },
                Impact {
                    axis: E,
                    value: 1.05e-5,
                    paper: gearscope_core::analysis::Impact::Single,
                },
                Impact {
                    axis: E,
                    value: 5.1e-5,
                    paper: gearscope_core::analysis::Impact::Double,
                },
            ],
        ),
    ]
}
