//! Golden hashes of the FE catenary: short passages through `simulate_fe` (the binding's entry
//! point), every recorded channel hashed bit for bit. They pin the results while the module is
//! refactored: a change that moves one bit of one channel fails here.
//!
//! The hashes were recorded with the default features on x86-64 Linux. The adaptive FTC's one
//! transcendental term, exp(-beta t), is libm's in every build (`Decay::at`), so the hashes do
//! not depend on the platform's maths.

mod common;

use std::sync::atomic::AtomicBool;

use panto_core::fe::{
    ActivePantograph, CatenarySpec, FeResult, FeRun, PACK_WIDTHS, Pantograph, Train, simulate_fe,
    simulate_fe_pack,
};
use panto_core::{
    Actuator, BiasProfile, ControllerSpec, FaultProfile, Interp, Noise, PI, PantographParams,
    Piecewise, Sinusoid,
};

/// FNV-1a, 64 bits, over bytes.
fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *hash ^= u64::from(b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Hash of one channel's bit patterns, its length first.
fn channel_hash(values: impl ExactSizeIterator<Item = u64>) -> u64 {
    let mut h = FNV_OFFSET;
    fnv1a(&mut h, &(values.len() as u64).to_le_bytes());
    for v in values {
        fnv1a(&mut h, &v.to_le_bytes());
    }
    h
}

fn bits(v: &[f64]) -> u64 {
    channel_hash(v.iter().map(|x| x.to_bits()))
}

/// Every output of a run, channel by channel.
fn channels(r: &FeResult) -> Vec<(&'static str, u64)> {
    vec![
        ("time", bits(&r.time)),
        ("position", bits(&r.position)),
        ("contact_force", bits(&r.contact_force)),
        ("head", bits(&r.head)),
        ("wire_at_contact", bits(&r.wire_at_contact)),
        ("support_uplift", bits(&r.support_uplift)),
        ("command", bits(&r.command)),
        ("delivered", bits(&r.delivered)),
        (
            "slack_droppers",
            channel_hash(r.slack_droppers.iter().map(|&s| u64::from(s))),
        ),
        ("energy", bits(&r.energy)),
        ("work", bits(&r.work)),
        (
            "counts",
            channel_hash(
                [
                    r.slack_changes as u64,
                    r.steps as u64,
                    r.diverged_at.map_or(u64::MAX, f64::to_bits),
                ]
                .into_iter(),
            ),
        ),
    ]
}

/// One hash over every channel, in order.
fn run_hash(r: &FeResult) -> u64 {
    let mut h = FNV_OFFSET;
    for (_, c) in channels(r) {
        fnv1a(&mut h, &c.to_le_bytes());
    }
    h
}

/// Two spans of the 55 m simple catenary on 0.5 m elements: small enough for a few hundred
/// steps in well under a second.
fn catenary() -> CatenarySpec {
    common::simple_55m(2, 0.5)
}

/// 12 m from 40 m at 80 m/s, dt = 2e-4 s: 750 steps over the first support.
fn passage(energy: bool) -> FeRun {
    FeRun {
        speed: 80.0,
        dt: 2e-4,
        contact_stiffness: 50_000.0,
        start: 40.0,
        distance: 12.0,
        record_every: 3,
        energy,
    }
}

fn two_mass(static_force: f64) -> Pantograph {
    Pantograph::Lumped {
        masses: vec![7.2, 15.0],
        stiffness: vec![4200.0, 50.0],
        damping: vec![10.0, 90.0],
        static_force,
    }
}

/// The paper's fault brought forward into the passage: rho from 1 to 0.2 over 0.02 s from
/// 0.05 s (the paper: from 10 s), and the bias 20 sin(3 t) N.
fn early_paper_fault() -> FaultProfile {
    FaultProfile::new(
        Piecewise::new(
            panto_core::fault::RHO_FIELDS,
            vec![0.0, 0.05, 0.07],
            vec![1.0, 1.0, 0.2],
            Interp::Linear,
        )
        .unwrap(),
        BiasProfile {
            constant: 0.0,
            sinusoids: vec![Sinusoid {
                amplitude: 20.0,
                omega: 3.0,
                phase: 0.0,
            }],
            piecewise: None,
        },
    )
    .unwrap()
}

/// The paper's pantograph with `controller`, the fault, the paper's noise (100 N^2 s held
/// 0.01 s) and an actuator that saturates, rate-limits and lags.
fn active(controller: ControllerSpec) -> Pantograph {
    Pantograph::Active(Box::new(ActivePantograph {
        params: PantographParams::default(),
        controller,
        fault: early_paper_fault(),
        noise: Noise {
            power: 100.0,
            sample_time: 0.01,
            seed: 7,
        },
        reference: 100.0,
        actuator: Some(Actuator {
            u_min: 0.0,
            u_max: 140.0,
            rate_max: Some(4000.0),
            time_constant: Some(0.002),
            anti_windup: true,
        }),
        sampling: None,
    }))
}

fn cases() -> Vec<(&'static str, Pantograph, FeRun)> {
    vec![
        ("moving force", Pantograph::Force(150.0), passage(true)),
        ("two-mass", two_mass(120.0), passage(true)),
        (
            "three-mass",
            Pantograph::Lumped {
                masses: vec![6.0, 9.0, 12.0],
                stiffness: vec![7000.0, 15_000.0, 0.0],
                damping: vec![0.0, 0.0, 60.0],
                static_force: 90.0,
            },
            passage(false),
        ),
        (
            "adaptive FTC",
            active(ControllerSpec::AdaptiveFtc(
                panto_core::paper::paper_adaptive(),
            )),
            passage(false),
        ),
        (
            "PI",
            active(ControllerSpec::PI(PI::new(0.5, 5.0, 100.0).unwrap())),
            passage(true),
        ),
        // A hard push at speed: droppers near the head go slack (a low-rank correction).
        ("slack droppers", two_mass(400.0), passage(true)),
    ]
}

/// Hashes recorded from the band solver with slack droppers as low-rank corrections of one
/// all-taut factor (issue 20). Each of those changes moved every bit (a new order of rounding);
/// what they moved is pinned by [`BEFORE_BAND`]: no figure by more than 1e-9.
const GOLDEN: [(&str, u64); 6] = [
    ("moving force", 0xd5e2_261d_9c86_921b),
    ("two-mass", 0xd4c4_556c_c41f_9cc9),
    ("three-mass", 0x6e51_c781_fe31_968a),
    ("adaptive FTC", 0x1d92_8749_39cd_898e),
    ("PI", 0x2e8c_4117_37a5_6f34),
    ("slack droppers", 0xdfc1_a313_039d_3292),
];

#[test]
fn every_recorded_channel_of_the_golden_passages_is_the_same_bit_for_bit() {
    let mut failed = Vec::new();
    for ((name, panto, run), (golden_name, golden)) in cases().into_iter().zip(GOLDEN) {
        assert_eq!(name, golden_name);
        let r = alone(&panto, &run);
        assert_eq!(r.diverged_at, None, "{name} diverged");
        let h = run_hash(&r);
        if h != golden {
            eprintln!(
                "{name}: {h:#018x} (golden {golden:#018x}), {} records, {} slack_changes, \
                 slack at most {}; channels:",
                r.time.len(),
                r.slack_changes,
                r.slack_droppers.iter().max().unwrap_or(&0)
            );
            for (c, v) in channels(&r) {
                eprintln!("  {c}: {v:#018x}");
            }
            failed.push(name);
        }
    }
    assert!(failed.is_empty(), "moved: {failed:?}");
}

#[test]
fn the_golden_passages_exercise_what_they_are_named_for() {
    let cases = cases();
    let run = |i: usize| {
        let (_, p, r) = &cases[i];
        alone(p, r)
    };
    let slack = run(5);
    assert!(slack.slack_droppers.iter().any(|&s| s >= 5));
    assert!(slack.slack_changes > 0);
    // The adaptive FTC's demand falls below the actuator's u_min: it saturates there (the
    // lag approaches 0 N).
    assert!(run(3).delivered.iter().any(|&a| a < 1e-9));
    for i in [3, 4] {
        let r = run(i);
        assert!(r.command.iter().all(|c| c.is_finite()));
        // The actuator never delivers beyond its limits, and the head leaves the wire.
        assert!(r.delivered.iter().all(|&a| (0.0..=140.0).contains(&a)));
        assert!(r.contact_force.contains(&0.0));
    }
}

#[test]
fn a_raised_stop_flag_ends_the_run_without_a_result() {
    let r = simulate_fe(
        &catenary(),
        &two_mass(120.0).into(),
        &passage(false),
        &AtomicBool::new(true),
    )
    .unwrap();
    assert!(r.is_none());
}

/// The static state and the elasticity, bit for bit (the runs start from them, and they use
/// the solver the runs' start uses).
const GOLDEN_STATICS: u64 = 0x08e0_c798_4e1f_9e0d;

#[test]
fn the_static_state_and_the_elasticity_are_the_same_bit_for_bit() {
    let spec = catenary();
    let st = panto_core::fe::static_state(&spec).unwrap();
    let positions: Vec<f64> = (0..23)
        .map(|i| 5.0 * i as f64 - 0.5 * (i % 2) as f64)
        .collect();
    let e = panto_core::fe::elasticity(&spec, &positions, 100.0).unwrap();
    let mut h = FNV_OFFSET;
    for c in [
        bits(&st.mesh.x),
        bits(&st.q),
        bits(&st.dropper_length),
        bits(&st.dropper_tension),
        bits(&st.dropper_stiffness),
        bits(&e),
    ] {
        fnv1a(&mut h, &c.to_le_bytes());
    }
    assert_eq!(h, GOLDEN_STATICS, "{h:#018x}");
}

/// Mean, standard deviation, maximum and minimum of a passage's contact force [N], and its
/// wire height at contact's mean [m].
fn figures(r: &FeResult) -> [f64; 5] {
    let f = &r.contact_force;
    let n = f.len() as f64;
    let mean = f.iter().sum::<f64>() / n;
    let std = (f.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
    let max = f.iter().cloned().fold(f64::MIN, f64::max);
    let min = f.iter().cloned().fold(f64::MAX, f64::min);
    let wire = r.wire_at_contact.iter().sum::<f64>() / n;
    [mean, std, max, min, wire]
}

/// [`figures`] of each golden passage from the code before the band solver (issue 20: the
/// sparse Cholesky factor of nalgebra-sparse, and M p + K r on the CSC pattern).
const BEFORE_BAND: [(&str, [f64; 5]); 6] = [
    (
        "moving force",
        [150.0, 0.0, 150.0, 150.0, 0.018982379290950233],
    ),
    (
        "two-mass",
        [
            88.30631764714995,
            20.139070295955936,
            143.15586450285977,
            59.13034972668818,
            0.0039227840086134,
        ],
    ),
    (
        "three-mass",
        [
            54.885887027962944,
            17.197078767329426,
            91.7300496019919,
            25.59664303567466,
            -0.006248855952453974,
        ],
    ),
    (
        "adaptive FTC",
        [
            72.0142104962778,
            63.75935676338503,
            185.34308350116638,
            0.0,
            0.002058756340093747,
        ],
    ),
    (
        "PI",
        [
            90.75072056485286,
            56.798077570906855,
            198.3876816519091,
            0.0,
            0.004512906906115873,
        ],
    ),
    (
        "slack droppers",
        [
            332.26753675359157,
            41.285099148102546,
            410.2984898875665,
            242.8903694075807,
            0.10631484358375988,
        ],
    ),
];

#[test]
fn the_band_solver_moves_no_figure_of_the_golden_passages_by_more_than_1e_9() {
    for ((name, panto, run), (before_name, before)) in cases().into_iter().zip(BEFORE_BAND) {
        assert_eq!(name, before_name);
        let r = alone(&panto, &run);
        let now = figures(&r);
        for (k, (a, b)) in now.iter().zip(before).enumerate() {
            let d = (a - b).abs() / b.abs().max(1e-12);
            assert!(d < 1e-9, "{name}: figure {k} moved by {d:.1e} ({b} -> {a})");
        }
    }
}

/// The golden passages in packs: the passages of a pack differ (pantographs, controllers,
/// speeds, lengths, a moving force); `i`th of the permutation `order`.
/// `p` run alone over the golden catenary, to its end.
fn alone(p: &Pantograph, r: &FeRun) -> FeResult {
    simulate_fe(&catenary(), &Train::from(p), r, &AtomicBool::new(false))
        .unwrap()
        .unwrap()
}

fn pack_cases(order: &[usize]) -> Vec<(Train, FeRun)> {
    let mut cases: Vec<(Train, FeRun)> =
        cases().into_iter().map(|(_, p, r)| (p.into(), r)).collect();
    // A faster, shorter one beside the others: it ends first.
    let mut short = passage(false);
    short.speed = 95.0;
    short.distance = 7.5;
    cases.push((two_mass(150.0).into(), short));
    order.iter().map(|&i| cases[i].clone()).collect()
}

#[test]
fn a_passage_in_a_pack_is_the_passage_alone_bit_for_bit_whatever_its_mates_lanes_and_workers() {
    let alone: Vec<u64> = pack_cases(&[0, 1, 2, 3, 4, 5, 6])
        .iter()
        .map(|(p, r)| {
            run_hash(
                &simulate_fe(&catenary(), p, r, &AtomicBool::new(false))
                    .unwrap()
                    .unwrap(),
            )
        })
        .collect();
    for order in [vec![0, 1, 2, 3, 4, 5, 6], vec![6, 5, 3, 1, 0, 4, 2]] {
        let cases = pack_cases(&order);
        let pairs: Vec<(&Train, &FeRun)> = cases.iter().map(|(p, r)| (p, r)).collect();
        let settings = PACK_WIDTHS
            .iter()
            .map(|&w| (Some(w), 1))
            .chain([(None, 2), (Some(1), 3)]);
        for (lanes, workers) in settings {
            let out =
                simulate_fe_pack(&catenary(), &pairs, lanes, workers, &AtomicBool::new(false))
                    .unwrap()
                    .unwrap();
            for (r, &i) in out.iter().zip(&order) {
                assert_eq!(
                    run_hash(r),
                    alone[i],
                    "passage {i} in {order:?}, lanes {lanes:?}"
                );
            }
        }
    }
}

#[test]
fn a_pack_refuses_what_it_cannot_run_naming_the_passage() {
    let cases = pack_cases(&[1, 6]);
    let mut other_dt = cases[1].1;
    other_dt.dt = 1e-4;
    let pairs = [(&cases[0].0, &cases[0].1), (&cases[1].0, &other_dt)];
    let stop = AtomicBool::new(false);
    let e = simulate_fe_pack(&catenary(), &pairs, None, 1, &stop).unwrap_err();
    assert_eq!(e.field_path().to_string(), "passages[1].run.dt", "{e}");
    let mut bad = cases[1].1;
    bad.speed = -1.0;
    let e = simulate_fe_pack(
        &catenary(),
        &[pairs[0], (&cases[1].0, &bad)],
        None,
        1,
        &stop,
    )
    .unwrap_err();
    assert_eq!(e.field_path().to_string(), "passages[1].run.speed", "{e}");
    let e = simulate_fe_pack(&catenary(), &pairs[..1], Some(3), 1, &stop).unwrap_err();
    assert_eq!(e.field_path().to_string(), "lanes", "{e}");
    let e = simulate_fe_pack(&catenary(), &[], None, 1, &stop).unwrap_err();
    assert_eq!(e.field_path().to_string(), "passages", "{e}");
    let raised = AtomicBool::new(true);
    assert!(
        simulate_fe_pack(&catenary(), &pairs[..1], None, 2, &raised)
            .unwrap()
            .is_none()
    );
}
