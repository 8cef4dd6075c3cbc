//! The lane kernel (crate::lanes, behind batch_metrics_until): it agrees with the scalar loop
//! bit for bit on every metric (one clock, one multiply-add rule), and a scenario's result does
//! not depend on its pack.
#![cfg(feature = "std")]

mod common;

use core::sync::atomic::AtomicBool;

use panto_core::batch::{batch_metrics_until, batch_metrics_width_until};
use panto_core::lanes::LaneWidth;
use panto_core::metrics::{Effort, Metrics, Window};
use panto_core::paper::paper_scenario;
use panto_core::sim::{ControllerSpec, RunMetrics, Scenario, simulate_metrics_until};
use panto_core::{Actuator, FixedGain, PI, Passive};

use common::WINDOWS;

fn never() -> AtomicBool {
    AtomicBool::new(false)
}

/// The paper run, shortened, with its fault moved inside (a ramp of rho at 1.0-1.2 s).
fn short_paper(t_end: f64) -> Scenario {
    common::paper_with_fault(t_end, 1.0, 1.2)
}

fn scalar(sc: &Scenario, windows: &[Window]) -> RunMetrics {
    simulate_metrics_until(sc, windows, None, &never())
        .unwrap()
        .unwrap()
}

fn lanes(scs: &[Scenario], windows: &[Window], workers: usize) -> Vec<RunMetrics> {
    batch_metrics_until(scs, windows, None, workers, &never())
        .into_iter()
        .map(|r| r.unwrap().unwrap())
        .collect()
}

fn values(m: &Metrics, e: &Effort) -> Vec<(&'static str, f64)> {
    vec![
        ("mean", m.mean),
        ("std", m.std),
        ("min", m.min),
        ("max", m.max),
        ("stat_min", m.stat_min),
        ("stat_max", m.stat_max),
        ("loss_of_contact_pct", m.loss_of_contact_pct),
        ("rms_error", m.rms_error),
        ("iae", m.iae),
        ("u_rms", e.u_rms),
        ("u_peak", e.u_peak),
        ("delivered_rms", e.delivered_rms),
        ("delivered_peak", e.delivered_peak),
        ("limited_pct", e.limited_pct),
    ]
}

/// The lanes' metrics `a` are the scalar loop's `b`, bit for bit (named per metric when not).
fn assert_same(a: &RunMetrics, b: &RunMetrics, what: &str) {
    assert_eq!(a.diverged_at, b.diverged_at, "{what}: diverged_at");
    assert_eq!(a.windows.len(), b.windows.len());
    for (wa, wb) in a.windows.iter().zip(&b.windows) {
        let ((ma, ea), (mb, eb)) = (wa.as_ref().unwrap(), wb.as_ref().unwrap());
        assert_eq!(ma.samples, mb.samples, "{what}: samples");
        for ((name, x), (_, y)) in values(ma, ea).into_iter().zip(values(mb, eb)) {
            assert_eq!(
                x.to_bits(),
                y.to_bits(),
                "{what}: {name} lanes {x} scalar {y}"
            );
        }
    }
}

/// Checks that each scenario's result is the same alone (one worker) as in the packs of all
/// of them (`workers`), and in lanes of two and four as of eight; the packed results.
fn assert_pack_free(scs: &[Scenario], workers: usize, what: &str) -> Vec<RunMetrics> {
    let together = lanes(scs, &WINDOWS, 2);
    for (i, sc) in scs.iter().enumerate() {
        let alone = lanes(core::slice::from_ref(sc), &WINDOWS, 1);
        assert_eq!(alone[0], together[i], "{what} {i} alone and in a pack");
    }
    for width in [LaneWidth::Two, LaneWidth::Four] {
        let narrow: Vec<RunMetrics> =
            batch_metrics_width_until(scs, &WINDOWS, None, workers, width, &never())
                .into_iter()
                .map(|r| r.unwrap().unwrap())
                .collect();
        assert_eq!(narrow, together, "{width:?} against Eight");
    }
    together
}

/// Each scenario and `n - 1` variants of it (other speeds and noise seeds): n share a pack, so
/// a pack of one (which runs the scalar loop itself) is not all a test sees.
fn with_variants(scs: Vec<Scenario>, n: usize) -> Vec<Scenario> {
    scs.into_iter()
        .flat_map(|sc| {
            (0..n).map(move |i| {
                let mut s = sc.clone();
                s.params.speed += 3.0 * i as f64;
                s.noise.seed += i as u64;
                s
            })
        })
        .collect()
}

fn every_controller(base: &Scenario) -> Vec<Scenario> {
    let with = |c: ControllerSpec| Scenario {
        controller: c,
        ..base.clone()
    };
    let k = nalgebra::Vector5::new(1272.0, 5321.0, -5073.0, 75369.0, -152820.0);
    vec![
        base.clone(),
        with(ControllerSpec::Passive(Passive::new(100.0).unwrap())),
        with(ControllerSpec::FixedGain(FixedGain::new(k, 0.0).unwrap())),
        with(ControllerSpec::PI(PI::new(0.5, 5.0, 100.0).unwrap())),
    ]
}

#[test]
fn lanes_agree_with_the_scalar_loop_on_the_whole_paper_run() {
    let sc = paper_scenario();
    let windows = [
        Window {
            t_from: 5.0,
            t_to: 10.0,
        },
        Window {
            t_from: 15.0,
            t_to: 20.0,
        },
    ];
    let pair = with_variants(vec![sc], 2);
    let got = lanes(&pair, &windows, 1);
    for (g, sc) in got.iter().zip(&pair) {
        assert_same(g, &scalar(sc, &windows), "paper run");
    }
}

#[test]
fn lanes_agree_with_the_scalar_loop_for_every_controller_and_drive() {
    let base = short_paper(2.0);
    // Three of each kind: a pack of 3 in lanes of 4, one of them padding.
    let mut scs = with_variants(every_controller(&base), 3);
    let limited: Vec<Scenario> = scs
        .iter()
        .map(|s| Scenario {
            actuator: Some(Actuator {
                u_min: -300.0,
                u_max: 300.0,
                rate_max: Some(2000.0),
                time_constant: Some(0.01),
                anti_windup: true,
            }),
            ..s.clone()
        })
        .collect();
    scs.extend(limited);
    let got = lanes(&scs, &WINDOWS, 2);
    for (i, (g, sc)) in got.iter().zip(&scs).enumerate() {
        assert_same(g, &scalar(sc, &WINDOWS), &format!("scenario {i}"));
    }
}

#[test]
fn a_result_does_not_depend_on_its_pack_the_lane_width_or_the_workers() {
    let base = short_paper(1.5);
    // Twelve adaptive runs that differ (speed, seed), so packs of 8 and 4 form.
    let scs: Vec<Scenario> = (0..12)
        .map(|i| {
            let mut s = base.clone();
            s.params.speed = 80.0 + 2.0 * i as f64;
            s.noise.seed = i as u64;
            s
        })
        .collect();
    let together = assert_pack_free(&scs, 2, "scenario");
    let mut reversed = scs.clone();
    reversed.reverse();
    let back = lanes(&reversed, &WINDOWS, 1);
    for (i, r) in back.iter().rev().enumerate() {
        assert_eq!(*r, together[i], "scenario {i} reversed, one worker");
    }
}

#[test]
fn a_diverging_lane_is_masked_and_the_others_go_on() {
    let base = short_paper(1.0);
    let mut bad = base.clone();
    bad.dt = 1e-4; // the paper's x0 makes RK4 at 1e-4 s diverge within 0.4 ms
    bad.record_every = 10;
    let mut good = base.clone();
    good.dt = 1e-4;
    good.record_every = 10;
    good.x0 = [0.0, 0.0, 0.0, 0.0143, 0.0354]; // near the operating point
    let got = lanes(&[bad.clone(), good.clone(), bad.clone()], &WINDOWS, 1);
    let want_bad = scalar(&bad, &WINDOWS);
    assert!(want_bad.diverged_at.is_some());
    assert_eq!(got[0].diverged_at, want_bad.diverged_at);
    assert!(got[0].windows.iter().all(|w| w.is_err()));
    assert_same(&got[1], &scalar(&good, &WINDOWS), "healthy lane");
    assert_eq!(got[1], lanes(core::slice::from_ref(&good), &WINDOWS, 1)[0]);
}

#[test]
fn refused_scenarios_keep_their_error_and_do_not_stop_the_others() {
    let good = short_paper(0.5);
    let mut bad = good.clone();
    bad.dt = -1.0;
    let out = batch_metrics_until(&[bad, good.clone()], &WINDOWS[..1], None, 1, &never());
    assert_eq!(out[0].as_ref().unwrap_err().field, "dt");
    let got = out[1].as_ref().unwrap().as_ref().unwrap();
    assert_eq!(
        *got,
        lanes(core::slice::from_ref(&good), &WINDOWS[..1], 1)[0]
    );
}

/// Sampled firmware in lanes: every controller at three settings (f64 at 1 kHz; f32 at 2 kHz
/// with a 1 ms delay; 500 Hz with filtered, biased, noisy sensors), from near the operating
/// point (the paper's 1 m start diverges sampled).
fn sampled_set() -> Vec<Scenario> {
    use panto_core::{Precision, Sampling, Sensor, Sensors};
    let mut base = short_paper(2.0);
    base.x0 = [0.0, 0.0, 0.0, 0.0143, 0.0354];
    let noisy = Sensor {
        bandwidth: Some(400.0),
        noise: 0.3,
        quantisation: None,
        bias: 0.5,
    };
    let settings = [
        Sampling::every(1e-3),
        Sampling {
            delay: 1e-3,
            precision: Precision::F32,
            ..Sampling::every(5e-4)
        },
        Sampling {
            sensors: Sensors {
                contact_force: noisy,
                frame_velocity: Sensor {
                    noise: 1e-3,
                    ..noisy
                },
                ..Sensors::default()
            },
            seed: 5,
            ..Sampling::every(2e-3)
        },
    ];
    let each: Vec<Scenario> = every_controller(&base)
        .into_iter()
        .flat_map(|sc| {
            settings.map(|s| Scenario {
                sampling: Some(s),
                ..sc.clone()
            })
        })
        .collect();
    // Three of each: packs of 3 in lanes of 4 (one padding lane).
    with_variants(each, 3)
}

#[test]
fn sampled_lanes_agree_with_the_scalar_sampled_loop() {
    let scs = sampled_set();
    let got = lanes(&scs, &WINDOWS, 2);
    for (i, (g, sc)) in got.iter().zip(&scs).enumerate() {
        assert!(g.diverged_at.is_none(), "sampled scenario {i} diverged");
        assert_same(g, &scalar(sc, &WINDOWS), &format!("sampled scenario {i}"));
    }
}

#[test]
fn a_sampled_result_does_not_depend_on_its_pack_or_the_lane_width() {
    let scs = sampled_set();
    assert_pack_free(&scs, 1, "sampled scenario");
}
