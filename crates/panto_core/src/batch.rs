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
    in_pool(workers, || scenarios.par_iter().map(simulate).collect())
}

/// [`simulate_batch`] that gives up once `stop` is set: scenarios that finished keep their
/// result, the others come back as `Ok(None)` (those running stop within
/// [`crate::sim::STOP_CHECK_STEPS`] steps, those not started do not start).
pub fn simulate_batch_until(
    scenarios: &[Scenario],
    workers: usize,
    stop: &AtomicBool,
) -> Vec<Result<Option<SimResult>, CoreError>> {
    in_pool(workers, || {
        scenarios
            .par_iter()
            .map(|sc| simulate_until(sc, stop))
            .collect()
    })
}

/// The metrics of `windows` (and a trace, with `trace_thin`) for every scenario
/// ([`crate::sim::simulate_metrics_until`]), on `workers` threads, through the lane kernel
/// ([`crate::lanes`], packs of this CPU's width ([`LaneWidth::for_this_cpu`]): narrower when there are too few
/// scenarios for a pack per worker, and a pack of one or two runs two lanes); `Ok(None)` for
/// the scenarios `stop` caught unfinished.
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
    let (packs, ran): (Vec<Vec<usize>>, Vec<Option<Vec<RunMetrics>>>) = in_pool(workers, || {
        // Narrower packs when there are too few scenarios to give every thread one.
        let width = width.for_workers(valid.clone().count(), rayon::current_num_threads());
        let packs = lanes::packs(valid, width);
        let ran = packs
            .par_iter()
            .map(|p| {
                let pack: Vec<&Scenario> = p.iter().map(|&i| &scenarios[i]).collect();
                lanes::run_pack(&pack, width, windows, trace_thin, stop)
            })
            .collect();
        (packs, ran)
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

pub(crate) fn in_pool<T: Send>(workers: usize, work: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(workers).build() {
        Ok(pool) => pool.install(work),
        // No threads to be had: run in this thread, same results.
        Err(_) => work(),
    }
}
