//! Many scenarios over threads (std only). Each scenario carries its own seed, so results do
//! not depend on the number of workers or the order in which threads pick scenarios.

use alloc::vec::Vec;
use core::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::error::CoreError;
use crate::lanes::{self, LaneWidth};
use crate::metrics::Window;
use crate::sim::{RunMetrics, Scenario, SimResult, check_metrics_run, simulate, simulate_until};

/// Runs every scenario on a pool of `workers` threads (0 = one per core). A refused scenario
/// gives its error in its slot; the others still run.
pub fn simulate_batch(scenarios: &[Scenario], workers: usize) -> Vec<Result<SimResult, CoreError>> {
    map_on_workers(scenarios.iter().collect(), workers, simulate)
}

/// [`simulate_batch`] that gives up once `stop` is set: scenarios that finished keep their
/// result, the others come back as `Ok(None)` (those running stop within
/// [`crate::sim::STOP_CHECK_STEPS`] steps, those not started do not start).
pub fn simulate_batch_until(
    scenarios: &[Scenario],
    workers: usize,
    stop: &AtomicBool,
) -> Vec<Result<Option<SimResult>, CoreError>> {
    map_on_workers(scenarios.iter().collect(), workers, |sc| {
        simulate_until(sc, stop)
    })
}

/// The metrics of `windows` (and a trace, with `trace_thin`) for every scenario
/// ([`crate::sim::simulate_metrics_until`]), on `workers` threads, through the lane kernel
/// ([`crate::lanes`], packs of this CPU's width ([`LaneWidth::for_this_cpu`]): narrower when
/// there are too few scenarios for a pack per worker; a pack of one runs the scalar loop, the
/// same bits); `Ok(None)` for the scenarios `stop` caught unfinished.
pub fn batch_metrics_until(
    scenarios: &[Scenario],
    windows: &[Window],
    trace_thin: Option<usize>,
    workers: usize,
    stop: &AtomicBool,
) -> Vec<Result<Option<RunMetrics>, CoreError>> {
    batch_metrics_width_until(
        scenarios,
        windows,
        trace_thin,
        workers,
        LaneWidth::for_this_cpu(),
        stop,
    )
}

/// [`batch_metrics_until`] with packs of `width` scenarios: the same results, bit for bit, at
/// every width; only the speed differs.
pub fn batch_metrics_width_until(
    scenarios: &[Scenario],
    windows: &[Window],
    trace_thin: Option<usize>,
    workers: usize,
    width: LaneWidth,
    stop: &AtomicBool,
) -> Vec<Result<Option<RunMetrics>, CoreError>> {
    // Scenarios go in lanes, packed by kind in input order; a lane's result does not depend
    // on its pack (crate::lanes), so neither does the batch's on the packing or the workers.
    let checked: Vec<Result<(), CoreError>> = scenarios
        .iter()
        .map(|sc| check_metrics_run(sc, windows, trace_thin))
        .collect();
    let valid = scenarios
        .iter()
        .enumerate()
        .filter(|(i, _)| checked[*i].is_ok());
    // Narrower packs when there are too few scenarios to give every thread one.
    let threads = match workers {
        0 => rayon::current_num_threads(),
        n => n,
    };
    let width = width.for_workers(valid.clone().count(), threads);
    let packs = lanes::packs(valid, width);
    let ran = map_on_workers(packs.iter().collect(), workers, |p: &Vec<usize>| {
        let pack: Vec<&Scenario> = p.iter().map(|&i| &scenarios[i]).collect();
        lanes::run_pack(&pack, width, windows, trace_thin, stop)
    });
    let mut out: Vec<Result<Option<RunMetrics>, CoreError>> =
        checked.into_iter().map(|c| c.map(|()| None)).collect();
    for (p, r) in packs.iter().zip(ran) {
        if let Some(metrics) = r {
            for (&i, m) in p.iter().zip(metrics) {
                out[i] = Ok(Some(m));
            }
        }
    }
    out
}

/// `f` over `items`, in order, on `workers` threads (0 = one per core): on this thread, with
/// no pool to start, when there is one item or one worker (a pool's threads cost about 0.5 ms
/// a call to start and join: a third of a 1 s scenario's run). The results are the same.
pub(crate) fn map_on_workers<I: Send, R: Send>(
    items: Vec<I>,
    workers: usize,
    f: impl Fn(I) -> R + Sync + Send,
) -> Vec<R> {
    if items.len() <= 1 || workers == 1 {
        items.into_iter().map(f).collect()
    } else {
        in_pool(workers, || items.into_par_iter().map(f).collect())
    }
}

fn in_pool<T: Send>(workers: usize, work: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(workers).build() {
        Ok(pool) => pool.install(work),
        // No threads to be had: run in this thread, same results.
        Err(_) => work(),
    }
}
