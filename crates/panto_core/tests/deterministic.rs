//! Under the `deterministic` feature every maths call goes through libm, so a std build and a
//! no_std build give the same bits. CI runs this test twice, with
//! `--features deterministic` and with `--no-default-features --features alloc,deterministic`,
//! and both must hit the same checksum.
#![cfg(feature = "deterministic")]

mod common;

use panto_core::{NoiseSource, SimResult, simulate};

/// FNV-1a over the bits of every value, in order.
fn checksum(values: impl IntoIterator<Item = f64>) -> u64 {
    values.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, v| {
        v.to_bits().to_le_bytes().iter().fold(h, |h, b| {
            (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    })
}

fn all_channels(out: &SimResult) -> impl Iterator<Item = f64> + '_ {
    [
        &out.time,
        &out.states,
        &out.contact_force,
        &out.u,
        &out.delivered,
        &out.omega,
        &out.controller_states,
    ]
    .into_iter()
    .flat_map(|v| v.iter().copied())
}

/// The paper run (adaptive FTC, exp in its laws, noise on, fault at 10 s), shortened to 0.5 s
/// with the fault moved to 0.2 s so both halves are covered.
#[test]
fn paper_run_has_the_same_bits_with_and_without_std() {
    let sc = common::paper_with_fault(0.5, 0.2, 0.25);
    let out = simulate(&sc).unwrap();
    assert!(out.diverged_at.is_none());
    let sum = checksum(all_channels(&out));
    println!("checksum {sum:#018x}");
    assert_eq!(
        sum, PAPER_RUN_CHECKSUM,
        "std and no_std builds must give the same bits"
    );
}

/// Many noise draws, so that the normal sampler's rare branches are taken too.
#[test]
fn noise_stream_has_the_same_bits_with_and_without_std() {
    let mut src = NoiseSource::new(&panto_core::Noise {
        power: 100.0,
        sample_time: 0.01,
        seed: 42,
    });
    let sum = checksum((0..200_000).flat_map(|_| {
        let w = src.next_pair();
        [w.frame, w.head]
    }));
    println!("checksum {sum:#018x}");
    assert_eq!(
        sum, NOISE_CHECKSUM,
        "std and no_std builds must give the same bits"
    );
}

// Moved with the scalar loop's clock and reciprocal masses, then with one fused multiply-add rule
// for every f64 loop (issue 24, 2026-12-24).
const PAPER_RUN_CHECKSUM: u64 = 0x96a9_d898_bb96_97de;
const NOISE_CHECKSUM: u64 = 0x6a13_42bc_7d3d_73bf;
