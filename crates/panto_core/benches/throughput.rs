//! Throughput of the RK4 loop, in scenario-steps per second: a single trajectory per
//! controller (recorded, and metrics only), and metrics-only batches through the lane kernel
//! (crate::lanes) against the scalar loop, on 1 and 2 threads; and the adaptive controller as
//! sampled firmware (crate::sampled) against its continuous loop.
//!
//! The workload is the issue's: the paper plant and fault, noise off, dt = 1e-4 s, started near
//! the operating point (the paper's x0 needs dt <= 8e-5 s), 2 s per scenario, speeds spread.
//! The sampled group turns the paper's noise back on. The FE group times steps of the FE
//! catenary (crate::fe): 10 spans of the 55 m simple catenary on 0.25 m elements (8,800
//! unknowns), the two-mass pantograph at 300 km/h, dt = 2e-4 s, over 20 m from 200 m (its
//! set-up, the statics, included).

#[path = "../tests/common/mod.rs"]
mod common;
mod plain;

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector5;
use panto_core::batch::{batch_metrics_until, batch_metrics_width_until};
use panto_core::lanes::LaneWidth;
use panto_core::metrics::Window;
use panto_core::paper::paper_adaptive;
use panto_core::sim::simulate_metrics_until;
use panto_core::{
    ControllerSpec, FixedGain, Noise, PI, Passive, Precision, Sampling, Scenario, Sensor, Sensors,
    simulate,
};

const WINDOW: [Window; 1] = [Window {
    t_from: 0.5,
    t_to: 2.0,
}];

fn scenario(controller: ControllerSpec, t_end: f64) -> Scenario {
    Scenario {
        t_end,
        dt: 1e-4,
        record_every: 10,
        noise: Noise::off(),
        x0: [0.0, 0.0, 0.0, 0.0143, 0.0354],
        ..Scenario::paper(controller)
    }
}

fn controllers() -> Vec<(&'static str, ControllerSpec)> {
    vec![
        (
            "passive",
            ControllerSpec::Passive(Passive { uplift: 100.0 }),
        ),
        (
            "fixed_gain",
            ControllerSpec::FixedGain(FixedGain {
                k: Vector5::new(1272.0, 5321.0, -5073.0, 75369.0, -152820.0),
                u0: 0.0,
            }),
        ),
        (
            "pi",
            ControllerSpec::PI(PI {
                kp: 0.5,
                ki: 5.0,
                u0: 100.0,
            }),
        ),
        ("adaptive", ControllerSpec::AdaptiveFtc(paper_adaptive())),
    ]
}

fn batch_of(n: usize) -> Vec<Scenario> {
    (0..n)
        .map(|i| {
            let mut sc = scenario(ControllerSpec::AdaptiveFtc(paper_adaptive()), 2.0);
            sc.params.speed = 83.3 + 22.2 * i as f64 / n as f64; // 300-380 km/h
            sc
        })
        .collect()
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step_per_controller");
    let stop = AtomicBool::new(false);
    for (name, ctrl) in controllers() {
        let sc = scenario(ctrl, 1.0);
        g.throughput(Throughput::Elements(sc.n_steps() as u64));
        g.bench_function(format!("{name}/recorded"), |b| {
            b.iter(|| simulate(black_box(&sc)).expect("runs"))
        });
        g.bench_function(format!("{name}/metrics_only"), |b| {
            b.iter(|| simulate_metrics_until(black_box(&sc), &WINDOW, None, &stop))
        });
        // One scenario through the batch: the scalar loop on the calling thread (issue 24:
        // never slower than simulate).
        let one = [sc.clone()];
        g.bench_function(format!("{name}/one_scenario_batch"), |b| {
            b.iter(|| batch_metrics_until(black_box(&one), &WINDOW, None, 1, &stop))
        });
        let pack = vec![sc.clone(); panto_core::lanes::LANES];
        g.throughput(Throughput::Elements((pack.len() * sc.n_steps()) as u64));
        g.bench_function(format!("{name}/lanes_one_thread"), |b| {
            b.iter(|| batch_metrics_until(black_box(&pack), &WINDOW, None, 1, &stop))
        });
    }
    g.finish();
}

/// One adaptive trajectory through `simulate` (metrics only, and recorded) against the
/// plain-array version of the same loop (`plain.rs`), 1 s at 1e-4 s, in the same run.
fn against_plain(c: &mut Criterion) {
    let sc = scenario(ControllerSpec::AdaptiveFtc(paper_adaptive()), 1.0);
    let floor = plain::PlainLoop::new(&sc);
    // The same loop: simulate's final state agrees with the plain one to rounding.
    let got = simulate(&sc).expect("runs");
    let last = &got.states[got.states.len() - 5..];
    let want = floor.run();
    for (i, w) in want.iter().take(5).enumerate() {
        let g = last[i];
        assert!(
            (g - w).abs() <= 1e-9 * (1.0 + w.abs()),
            "state {i}: {g} against {w}"
        );
    }
    let stop = AtomicBool::new(false);
    let mut g = c.benchmark_group("one_trajectory_vs_plain");
    g.throughput(Throughput::Elements(sc.n_steps() as u64));
    g.bench_function("simulate/metrics_only", |b| {
        b.iter(|| simulate_metrics_until(black_box(&sc), &WINDOW, None, &stop))
    });
    g.bench_function("simulate/recorded", |b| {
        b.iter(|| simulate(black_box(&sc)).expect("runs"))
    });
    g.bench_function("plain_arrays", |b| b.iter(|| black_box(&floor).run()));
    g.bench_function("plain_arrays_libm_terms", |b| {
        b.iter(|| black_box(&floor).run_libm::<false>())
    });
    g.bench_function("plain_arrays_libm_terms_divisions", |b| {
        b.iter(|| black_box(&floor).run_libm::<true>())
    });
    g.finish();
}

fn lane_width(c: &mut Criterion) {
    let mut g = c.benchmark_group("lane_kernel_per_width_adaptive");
    let stop = AtomicBool::new(false);
    let scenarios = batch_of(8);
    let steps: usize = scenarios.iter().map(Scenario::n_steps).sum();
    g.throughput(Throughput::Elements(steps as u64));
    for (name, width) in [
        ("x2", LaneWidth::Two),
        ("x4", LaneWidth::Four),
        ("x8", LaneWidth::Eight),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                batch_metrics_width_until(black_box(&scenarios), &WINDOW, None, 1, width, &stop)
            })
        });
    }
    g.finish();
}

fn batch(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch_64x2s_adaptive_metrics");
    g.sample_size(10);
    let scenarios = batch_of(64);
    let stop = AtomicBool::new(false);
    let steps: usize = scenarios.iter().map(Scenario::n_steps).sum();
    g.throughput(Throughput::Elements(steps as u64));
    for threads in [1, 2] {
        g.bench_function(format!("lanes/{threads}_threads"), |b| {
            b.iter(|| batch_metrics_until(black_box(&scenarios), &WINDOW, None, threads, &stop))
        });
    }
    g.bench_function("scalar_loop/1_thread", |b| {
        b.iter(|| {
            scenarios
                .iter()
                .map(|s| simulate_metrics_until(black_box(s), &WINDOW, None, &stop))
                .collect::<Vec<_>>()
        })
    });
    g.finish();
}

/// A sensor with everything on: a 500 Hz low-pass, white noise, an ADC step and a bias, each
/// in the signal's unit.
fn busy(noise: f64, quantisation: f64, bias: f64) -> Sensor {
    Sensor {
        bandwidth: Some(500.0),
        noise,
        quantisation: Some(quantisation),
        bias,
    }
}

/// The adaptive controller continuous and as firmware sampled at 1 kHz: f64 and f32 with
/// perfect sensors, and f64 with busy sensors on every signal and a 1 ms delay. Noise on, as
/// the paper; 2 s at dt = 1e-4 s, recorded every 10 steps; by `simulate`, and as a pack of 8
/// through the lane kernel (metrics only).
fn sampled(c: &mut Criterion) {
    let mut g = c.benchmark_group("sampled_vs_continuous_adaptive");
    let adaptive = ControllerSpec::AdaptiveFtc(paper_adaptive());
    let continuous = Scenario {
        noise: Scenario::paper(adaptive.clone()).noise,
        ..scenario(adaptive, 2.0)
    };
    let perfect = Sampling::every(1e-3);
    let sensors = Sensors {
        head_position: busy(1e-5, 1e-6, 2e-5),
        head_velocity: busy(1e-3, 1e-4, 1e-3),
        frame_position: busy(1e-5, 1e-6, 2e-5),
        frame_velocity: busy(1e-3, 1e-4, 1e-3),
        contact_force: busy(1.0, 0.1, 0.5),
    };
    let variants = [
        ("continuous", None),
        ("sampled_1khz_f64", Some(perfect)),
        (
            "sampled_1khz_f32",
            Some(Sampling {
                precision: Precision::F32,
                ..perfect
            }),
        ),
        (
            "sampled_1khz_f64_busy_sensors_1ms_delay",
            Some(Sampling {
                delay: 1e-3,
                sensors,
                seed: 1,
                ..perfect
            }),
        ),
    ];
    let stop = AtomicBool::new(false);
    for (name, sampling) in variants {
        let sc = Scenario {
            sampling,
            ..continuous.clone()
        };
        let run = simulate(&sc).expect("runs");
        assert_eq!(run.diverged_at, None, "{name} diverges");
        g.throughput(Throughput::Elements(sc.n_steps() as u64));
        g.bench_function(name, |b| b.iter(|| simulate(black_box(&sc)).expect("runs")));
        // One pack of 8 (speeds 300-380 km/h, seeds 0-7) through the lane kernel, one thread.
        let pack: Vec<Scenario> = (0..panto_core::lanes::LANES)
            .map(|i| {
                let mut s = sc.clone();
                s.params.speed = 83.3 + 22.2 * i as f64 / 8.0;
                s.noise.seed = i as u64;
                s
            })
            .collect();
        g.throughput(Throughput::Elements((pack.len() * sc.n_steps()) as u64));
        g.bench_function(format!("{name}/lanes_one_thread"), |b| {
            b.iter(|| batch_metrics_until(black_box(&pack), &WINDOW, None, 1, &stop))
        });
    }
    g.finish();
}

fn fe_passage(c: &mut Criterion) {
    use panto_core::fe::{FeRun, Pantograph, Train, simulate_fe};
    let mut g = c.benchmark_group("fe_passage");
    g.sample_size(10);
    let stop = AtomicBool::new(false);
    let catenary = common::simple_55m(10, 0.25);
    let train: Train = Pantograph::Lumped {
        masses: vec![7.2, 15.0],
        stiffness: vec![4200.0, 50.0],
        damping: vec![0.0, 90.0],
        static_force: 120.0,
    }
    .into();
    let run = FeRun {
        speed: 300.0 / 3.6,
        dt: 2e-4,
        contact_stiffness: 50_000.0,
        start: 200.0,
        distance: 20.0,
        record_every: 1,
        energy: false,
    };
    let steps = (run.distance / (run.speed * run.dt)).round() as u64;
    g.throughput(Throughput::Elements(steps));
    g.bench_function("simple_55m_10_spans_300kmh", |b| {
        b.iter(|| simulate_fe(black_box(&catenary), &train, &run, &stop).expect("runs"))
    });
    // The same passage with a second pantograph like it 200 m behind: both heads' contacts
    // solved jointly (Woodbury, a 2 x 2 system) each step.
    let pair = Train {
        leading: train.leading.clone(),
        trailing: vec![panto_core::fe::Trailing {
            spacing: 200.0,
            pantograph: train.leading.clone(),
        }],
    };
    g.bench_function("simple_55m_10_spans_300kmh_two_pantographs_200m", |b| {
        b.iter(|| simulate_fe(black_box(&catenary), &pair, &run, &stop).expect("runs"))
    });
    g.finish();
    // Eight passages of that pantograph pressing with 110-145 N, in one call on one worker: one
    // at a time (lanes 1) and side by side in each width; the throughput counts passage-steps.
    let mut g = c.benchmark_group("fe_pack");
    g.sample_size(10);
    let pantographs: Vec<Pantograph> = (0..8)
        .map(|i| match &train.leading {
            Pantograph::Lumped {
                masses,
                stiffness,
                damping,
                ..
            } => Pantograph::Lumped {
                masses: masses.clone(),
                stiffness: stiffness.clone(),
                damping: damping.clone(),
                static_force: 110.0 + 5.0 * i as f64,
            },
            other => other.clone(),
        })
        .collect();
    let trains: Vec<Train> = pantographs.iter().map(Train::from).collect();
    let pack: Vec<(&Train, &FeRun)> = trains.iter().map(|p| (p, &run)).collect();
    g.throughput(Throughput::Elements(steps * pack.len() as u64));
    for lanes in panto_core::fe::PACK_WIDTHS {
        g.bench_function(format!("8_passages_lanes_{lanes}"), |b| {
            b.iter(|| {
                panto_core::fe::simulate_fe_pack(black_box(&catenary), &pack, Some(lanes), 1, &stop)
                    .expect("runs")
            })
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    step,
    against_plain,
    lane_width,
    batch,
    sampled,
    fe_passage
);
criterion_main!(benches);
