//! The finite-element catenary against physics: a moving force on a taut string (analytical),
//! the pre-sag at rest, the energy balance without damping.

mod common;

use std::sync::atomic::AtomicBool;

use panto_core::fe::{
    CatenarySpec, Damping, DropperSpec, DropperStiffness, FeResult, FeRun, Pantograph, SteadyArm,
    WireSpec, simulate_fe, static_state,
};

const RHO: f64 = 1.35;
const TENSION: f64 = 20_000.0;

/// One span, no droppers, no bending, no gravity: the contact wire is a taut string between
/// fixed ends (the messenger is there but nothing joins it).
fn string(length: f64, element: f64) -> CatenarySpec {
    CatenarySpec {
        span_length: length,
        n_spans: 1,
        encumbrance: 1.0,
        presag: 0.0,
        dropper_positions: vec![],
        contact_wire: WireSpec {
            mass_per_length: RHO,
            tension: TENSION,
            bending_stiffness: 0.0,
        },
        messenger: WireSpec {
            mass_per_length: 1.0,
            tension: 10_000.0,
            bending_stiffness: 0.0,
        },
        dropper: DropperSpec {
            mass_per_length: 0.0,
            stiffness: DropperStiffness::Fixed(1e5),
        },
        clamp_mass_messenger: 0.0,
        clamp_mass_contact: 0.0,
        messenger_support_stiffness: 0.0,
        steady_arm: SteadyArm {
            mass: 0.0,
            stiffness: 0.0,
        },
        damping: Damping::Rayleigh {
            alpha: 0.0,
            beta: 0.0,
        },
        element_length: element,
        gravity: 0.0,
        irregularity: Default::default(),
    }
}

/// `p` run over `spec` as `run` says, to its end (no interrupt, no error).
fn passage(spec: &CatenarySpec, p: &Pantograph, run: &FeRun) -> FeResult {
    simulate_fe(spec, &p.into(), run, &AtomicBool::new(false))
        .unwrap()
        .unwrap()
}

/// Height under a force p [N] that set off from x = 0 at t = 0 with speed v [m/s] along a
/// string at rest with fixed ends (modal sum).
fn string_under_moving_force(length: f64, p: f64, v: f64, t: f64) -> f64 {
    let c = (TENSION / RHO).sqrt();
    let x = v * t;
    (1..=4000)
        .map(|n| {
            let k = n as f64 * std::f64::consts::PI / length;
            let (w, om) = (k * c, k * v);
            2.0 * p / (RHO * length) / (w * w - om * om)
                * ((om * t).sin() - om / w * (w * t).sin())
                * (k * x).sin()
        })
        .sum()
}

#[test]
fn a_moving_force_on_a_taut_string_matches_the_modal_solution_within_1_percent_up_to_0_9_of_the_wave_speed()
 {
    let length = 20.0;
    let spec = string(length, 0.05);
    let c = (TENSION / RHO).sqrt();
    let mut peaks = vec![];
    for ratio in [0.3, 0.6, 0.9] {
        let v = ratio * c;
        let run = FeRun {
            speed: v,
            dt: 0.05 / v / 8.0,
            contact_stiffness: 1.0,
            start: 0.0,
            distance: 0.8 * length,
            record_every: 8,
            energy: false,
        };
        let r = passage(&spec, &Pantograph::Force(100.0), &run);
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for (t, w) in r.time.iter().zip(&r.wire_at_contact) {
            if v * t < 0.1 * length {
                continue;
            }
            let exact = string_under_moving_force(length, 100.0, v, *t);
            worst = worst.max((w - exact).abs());
            peak = peak.max(exact.abs());
        }
        assert!(
            worst <= 0.01 * peak,
            "v/c = {ratio}: FE off by {worst:e} m of a peak {peak:e} m"
        );
        peaks.push(peak);
    }
    // Above the quasi-static peak p L / (4 T), and growing with the speed. Near c the free
    // waves the force leaves behind shape the peak, so a wave speed off sqrt(T / rho) would
    // fail the match at 0.9 c above.
    let quasi_static = 100.0 * length / (4.0 * TENSION);
    assert!(peaks[0] > quasi_static && peaks[1] > peaks[0], "{peaks:?}");
}

#[test]
fn without_damping_the_energy_balance_closes() {
    let spec = string(20.0, 0.1);
    let v = 0.5 * (TENSION / RHO).sqrt();
    let run = FeRun {
        speed: v,
        dt: 1e-4,
        contact_stiffness: 1.0,
        start: 0.0,
        distance: 16.0,
        record_every: 1,
        energy: true,
    };
    let r = passage(&spec, &Pantograph::Force(100.0), &run);
    let scale = r.energy.iter().cloned().fold(0.0, f64::max);
    for (e, w) in r.energy.iter().zip(&r.work) {
        assert!((e - w).abs() <= 1e-9 * scale, "energy {e} vs work {w}");
    }
}

/// The 55 m simple catenary, 4 spans.
fn simple_55m(element: f64) -> CatenarySpec {
    common::simple_55m(4, element)
}

#[test]
fn at_rest_the_contact_wire_hangs_on_its_presag_and_every_dropper_pulls() {
    let spec = simple_55m(0.25);
    let st = static_state(&spec).unwrap();
    // Mid-span of every span on the pre-sag (well within 1 mm); elsewhere within 2 mm of the
    // parabola: between the support and the first dropper (4.5 m unheld) the wire sags ~1 mm
    // below it.
    for (i, &x) in st.mesh.x.iter().enumerate() {
        let h = st.q[4 * i];
        assert!((h - spec.presag_height(x)).abs() <= 2e-3, "x = {x}: {h} m");
        if ((x / 55.0).fract() - 0.5).abs() < 1e-9 {
            assert!((h + 0.055).abs() < 1e-9, "mid-span at x = {x}: {h} m");
        }
    }
    assert!(st.dropper_tension.iter().all(|t| *t > 0.0));
    // The droppers are shortest at mid-span, where the messenger sags most.
    let mid = st.dropper_length[4];
    assert!(st.dropper_length[..9].iter().all(|l| *l >= mid));
}

/// 5 cm from mid-string at 0.5 m/s: quasi-static, so a pantograph's contact force is its
/// static force if it started in equilibrium.
const CRAWL: FeRun = FeRun {
    speed: 0.5,
    dt: 1e-3,
    contact_stiffness: 50_000.0,
    start: 10.0,
    distance: 0.05,
    record_every: 1,
    energy: false,
};

/// A pantograph crawling along the string as [`CRAWL`] says.
fn crawl(p: &Pantograph) -> FeResult {
    passage(&string(20.0, 0.1), p, &CRAWL)
}

/// A lumped pantograph of masses [kg] (head first), the stiffness [N/m] and damping [N s/m]
/// below each, pressed up by a static force [N].
fn lumped(masses: &[f64], stiffness: &[f64], damping: &[f64], static_force: f64) -> Pantograph {
    Pantograph::Lumped {
        masses: masses.to_vec(),
        stiffness: stiffness.to_vec(),
        damping: damping.to_vec(),
        static_force,
    }
}

#[test]
fn a_lumped_pantograph_starts_at_rest_on_the_wire_its_static_force_deflects() {
    // Crawling along a taut string: the contact force stays at the static force.
    let p = lumped(&[7.2, 15.0], &[4200.0, 50.0], &[10.0, 90.0], 120.0);
    let r = crawl(&p);
    for f in &r.contact_force {
        assert!((f - 120.0).abs() < 0.5, "contact force {f} N");
    }
    // The wire under it sits at the string's static deflection p L / (4 T) (to 0.2 %: the
    // cubic elements round the string's kink under the load).
    let (w, exact) = (r.wire_at_contact[0], 120.0 * 20.0 / (4.0 * TENSION));
    assert!((w - exact).abs() < 2e-3 * exact, "{w} m against {exact} m");
}

#[test]
fn a_three_mass_pantograph_starts_at_rest_and_keeps_its_static_force() {
    let p = lumped(
        &[6.0, 9.0, 12.0],
        &[7000.0, 15_000.0, 0.0],
        &[0.0, 0.0, 60.0],
        90.0,
    );
    let r = crawl(&p);
    for f in &r.contact_force {
        assert!((f - 90.0).abs() < 0.5, "contact force {f} N");
    }
}

#[test]
fn a_suspension_without_stiffness_is_refused() {
    let p = lumped(&[6.0, 9.0], &[0.0, 50.0], &[10.0, 60.0], 90.0);
    let e = simulate_fe(
        &string(20.0, 0.1),
        &(&p).into(),
        &CRAWL,
        &AtomicBool::new(false),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "pantograph.stiffness[0] must be finite and > 0, got 0.0"
    );
}
