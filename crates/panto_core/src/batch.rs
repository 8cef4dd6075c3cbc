//! Many scenarios over threads (std only). Each scenario carries its own seed, so results do
//! not depend on the number of workers or the order in which threads pick scenarios.

use alloc::vec::Vec;

use rayon::prelude::*;

use crate::error::CoreError;
use crate::sim::{Scenario, SimResult, simulate};

/// Runs every scenario on a pool of `workers` threads (0 = one per core). A refused scenario
/// gives its error in its slot; the others still run.
pub fn simulate_batch(scenarios: &[Scenario], workers: usize) -> Vec<Result<SimResult, CoreError>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(workers).build();
    match pool {
        Ok(pool) => pool.install(|| scenarios.par_iter().map(simulate).collect()),
        // No threads to be had: run in this thread, same results.
        Err(_) => scenarios.iter().map(simulate).collect(),
    }
}
