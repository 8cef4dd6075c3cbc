//! Throughput of the RK4 loop: steps per second for one trajectory per controller, and
//! scenarios per second for a batch on all cores.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Matrix5, Vector5};
use panto_core::{
    AdaptiveFtc, AdaptiveGains, AdaptiveState, ControllerSpec, FixedGain, PantographParams,
    Passive, Scenario, augmented::b_bar1, batch::simulate_batch, simulate,
};

fn paper_scenario(controller: ControllerSpec, t_end: f64) -> Scenario {
    Scenario {
        t_end,
        dt: 1e-4,
        record_every: 100,
        ..Scenario::paper(controller)
    }
}

fn adaptive() -> ControllerSpec {
    // A fixed SPD P keeps the benchmark independent of the Python LMI design.
    let p = Matrix5::from_diagonal(&Vector5::new(1e-4, 1e-3, 1e-2, 1.0, 1.0));
    let b = b_bar1(&PantographParams::default());
    let ftc =
        AdaptiveFtc::new(&p, &b, AdaptiveGains::paper(), AdaptiveState::paper()).expect("valid P");
    ControllerSpec::AdaptiveFtc(ftc)
}

fn single(c: &mut Criterion) {
    let t_end = 1.0;
    let mut g = c.benchmark_group("single_trajectory_1s");
    let controllers = [
        (
            "passive",
            ControllerSpec::Passive(Passive { uplift: 100.0 }),
        ),
        (
            "fixed_gain",
            ControllerSpec::FixedGain(FixedGain {
                k: Vector5::new(10.0, -50.0, -50.0, 0.0, 0.0),
                u0: 100.0,
            }),
        ),
        ("adaptive", adaptive()),
    ];
    for (name, ctrl) in controllers {
        let sc = paper_scenario(ctrl, t_end);
        g.throughput(Throughput::Elements(sc.n_steps() as u64));
        g.bench_function(name, |b| b.iter(|| simulate(black_box(&sc)).expect("runs")));
    }
    g.finish();
}

fn batch(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch_16x1s_adaptive");
    g.sample_size(10);
    let scenarios: Vec<Scenario> = (0..16)
        .map(|i| {
            let mut sc = paper_scenario(adaptive(), 1.0);
            sc.noise.seed = i;
            sc
        })
        .collect();
    let steps: usize = scenarios.iter().map(Scenario::n_steps).sum();
    g.throughput(Throughput::Elements(steps as u64));
    g.bench_function("all_cores", |b| {
        b.iter(|| simulate_batch(black_box(&scenarios), 0))
    });
    g.bench_function("one_core", |b| {
        b.iter(|| simulate_batch(black_box(&scenarios), 1))
    });
    g.finish();
}

criterion_group!(benches, single, batch);
criterion_main!(benches);
