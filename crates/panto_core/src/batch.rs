//! Many scenarios over threads (std only). Each scenario carries its own seed, so results do
//! not depend on the number of workers or the order in which threads pick scenarios.

use alloc::vec::Vec;
use core::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::error::CoreError;
use crate::metrics::Window;
use crate::sim::{
    RunMetrics, Scenario, SimResult, simulate, simulate_metrics_until, simulate_until,
};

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

/// The metrics of `windows` (and a trace, with `trace_every`) for every scenario
/// ([`crate::sim::simulate_metrics_until`]), on `workers` threads; `Ok(None)` for the scenarios
/// `stop` caught unfinished.
pub fn batch_metrics_until(
    scenarios: &[Scenario],
    windows: &[Window],
    trace_every: Option<usize>,
    workers: usize,
    stop: &AtomicBool,
) -> Vec<Result<Option<RunMetrics>, CoreError>> {
    in_pool(workers, || {
        scenarios
            .par_iter()
            .map(|sc| simulate_metrics_until(sc, windows, trace_every, stop))
            .collect()
    })
}

fn in_pool<T: Send>(workers: usize, work: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(workers).build() {
        Ok(pool) => pool.install(work),
        // No threads to be had: run in this thread, same results.
        Err(_) => work(),
    }
}
