//! Core behaviour from Rust: validation, faults, noise, physics, divergence, batch determinism.

mod common;

use nalgebra::Vector5;
use panto_core::batch::simulate_batch;
use panto_core::fault::RHO_FIELDS;
use panto_core::{
    AeroForces, ControllerSpec, CoreError, FaultProfile, FixedGain, Interp, Noise, NoiseSource,
    PantographParams, Passive, Piecewise, Scenario, simulate,
};

/// The field path of an error, index filled in.
fn path(e: CoreError) -> String {
    e.field_path().to_string()
}

fn passive(t_end: f64) -> Scenario {
    Scenario {
        t_end,
        dt: 1e-4,
        record_every: 10,
        ..Scenario::paper(ControllerSpec::Passive(Passive { uplift: 100.0 }))
    }
}

#[test]
fn paper_fault_profile_at_and_between_breakpoints() {
    let f = FaultProfile::paper();
    for (t, rho) in [
        (0.0, 1.0),
        (5.0, 1.0),
        (10.0, 1.0),
        (10.1, 0.6),
        (10.2, 0.2),
        (15.0, 0.2),
    ] {
        assert!((f.at(t).0 - rho).abs() < 1e-12, "rho({t})");
    }
    assert!((f.at(0.5).1 - 20.0 * (1.5f64).sin()).abs() < 1e-12);
    let hold = Piecewise::new(RHO_FIELDS, vec![0.0, 2.0], vec![1.0, 0.5], Interp::Hold).unwrap();
    assert_eq!(
        (hold.at(1.999), hold.at(2.0), hold.at(9.0)),
        (1.0, 0.5, 0.5)
    );
}

#[test]
fn bad_inputs_name_the_field_and_value() {
    let mut sc = passive(1.0);
    sc.params.m1 = 0.0;
    let e = simulate(&sc).unwrap_err();
    assert_eq!(path(e), "params.m1");
    assert!(e.to_string().contains("0.0"), "{e}");

    let mut sc = passive(1.0);
    sc.params.deltas[3] = f64::NAN;
    assert_eq!(path(simulate(&sc).unwrap_err()), "params.deltas[3]");

    let mut sc = passive(1.0);
    sc.dt = 3e-3; // 0.01 s noise hold is not a whole number of 3 ms steps
    sc.t_end = 0.9;
    assert_eq!(path(simulate(&sc).unwrap_err()), "noise.sample_time");

    let mut sc = passive(1.0);
    sc.record_every = 0;
    assert_eq!(path(simulate(&sc).unwrap_err()), "record_every");

    let e = Piecewise::new(
        RHO_FIELDS,
        vec![0.0, 1.0, 0.5],
        vec![1.0, 0.5, 0.4],
        Interp::Linear,
    )
    .unwrap_err();
    assert_eq!(path(e), "fault.rho_times[2]");
    let rho = Piecewise::new(RHO_FIELDS, vec![0.0], vec![1.5], Interp::Linear).unwrap();
    assert_eq!(
        path(FaultProfile::new(rho, FaultProfile::none().bias).unwrap_err()),
        "fault.rho_values[0]"
    );

    let mut sc = passive(20.0);
    sc.record_every = 1;
    sc.max_output_bytes = 1 << 20;
    let e = simulate(&sc).unwrap_err();
    assert!(e.to_string().contains("raise record_every"), "{e}");
}

#[test]
fn noise_streams_are_seeded_and_scaled() {
    let cfg = Noise {
        power: 100.0,
        sample_time: 0.01,
        seed: 7,
    };
    let draw = |cfg: &Noise| {
        let mut s = NoiseSource::new(cfg);
        (0..20_000).map(|_| s.next_pair()).collect::<Vec<_>>()
    };
    let a = draw(&cfg);
    assert_eq!(a, draw(&cfg));
    assert_ne!(a, draw(&Noise { seed: 8, ..cfg }));
    let var: f64 = a.iter().map(|p| p.frame * p.frame).sum::<f64>() / a.len() as f64;
    assert!((var / 1e4 - 1.0).abs() < 0.05, "variance {var}");
    assert!(
        draw(&Noise { power: 0.0, ..cfg })
            .iter()
            .all(|p| *p == AeroForces::default())
    );
}

#[test]
fn constant_catenary_passive_settles_to_the_uplift() {
    let mut sc = passive(10.0);
    sc.params = PantographParams {
        kc1: 0.0,
        bc1: 0.0,
        deltas: [0.0; 8],
        ..Default::default()
    };
    sc.fault = FaultProfile::none();
    sc.noise = Noise::off();
    sc.x0 = [0.0; 5];
    let out = simulate(&sc).unwrap();
    let last = *out.contact_force.last().unwrap();
    assert!((last - 100.0).abs() < 1e-3, "F_c = {last}");
}

#[test]
fn destabilising_gain_is_flagged_as_diverged() {
    let mut sc = passive(5.0);
    sc.controller = ControllerSpec::FixedGain(FixedGain {
        k: Vector5::new(0.0, 0.0, 0.0, 0.0, 1e5),
        u0: 0.0,
    });
    let out = simulate(&sc).unwrap();
    let t = out.diverged_at.expect("diverges");
    assert!(t > 0.0 && t < 5.0);
    assert!(out.time.last().unwrap() <= &t);
}

#[test]
fn batch_results_do_not_depend_on_worker_count() {
    let scenarios: Vec<Scenario> = (0..6)
        .map(|i| {
            let mut sc = passive(0.5);
            sc.noise.seed = i;
            sc
        })
        .collect();
    let one = simulate_batch(&scenarios, 1);
    let two = simulate_batch(&scenarios, 2);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.as_ref().unwrap(), b.as_ref().unwrap());
    }
    assert_eq!(one[0].as_ref().unwrap(), &simulate(&scenarios[0]).unwrap());
}

#[test]
fn hand_built_controllers_and_faults_are_checked_before_a_run() {
    let mut sc = passive(1.0);
    sc.controller = ControllerSpec::FixedGain(FixedGain {
        k: Vector5::new(f64::NAN, 0.0, 0.0, 0.0, 0.0),
        u0: 0.0,
    });
    assert_eq!(path(simulate(&sc).unwrap_err()), "controller.K[0]");

    let mut sc = passive(1.0);
    let ctrl = panto_core::paper::paper_adaptive();
    let mut initial = *ctrl.initial();
    initial.k4_hat = -1.0;
    let e = panto_core::AdaptiveFtc::new(
        &panto_core::paper::paper_p(),
        &panto_core::augmented::b_bar1(&PantographParams::default()),
        *ctrl.gains(),
        initial,
    )
    .unwrap_err();
    assert_eq!(path(e), "controller.k4_hat0");
    sc.controller = ControllerSpec::AdaptiveFtc(ctrl);
    assert!(simulate(&sc).is_ok());

    let mut sc = passive(1.0);
    sc.fault.bias.sinusoids.push(panto_core::Sinusoid {
        amplitude: 1.0,
        omega: f64::INFINITY,
        phase: 0.0,
    });
    assert_eq!(
        path(simulate(&sc).unwrap_err()),
        "fault.bias_sinusoids[1].omega"
    );

    let mut sc = passive(1.0);
    sc.fault.rho = Piecewise::constant(0.0);
    assert_eq!(path(simulate(&sc).unwrap_err()), "fault.rho_values[0]");
}

#[test]
fn paper_scenario_runs_at_the_paper_step() {
    // Scenario::paper once used dt = 1e-4 s, where the paper's x0 makes the adaptive laws
    // diverge at 0.2 ms; it takes Python's PAPER_DT and PAPER_RECORD_EVERY.
    let mut sc = panto_core::paper::paper_scenario();
    assert_eq!(
        (sc.dt, sc.record_every),
        (
            panto_core::sim::PAPER_DT,
            panto_core::sim::PAPER_RECORD_EVERY
        )
    );
    sc.t_end = 0.05;
    let out = simulate(&sc).unwrap();
    assert!(
        out.diverged_at.is_none(),
        "diverged at {:?}",
        out.diverged_at
    );
    assert_eq!(out.len(), sc.n_records());
}

#[test]
fn streamed_metrics_are_those_of_the_recorded_run() {
    use panto_core::metrics::{Window, contact_force_metrics, effort_metrics};
    use std::sync::atomic::AtomicBool;

    let mut sc = panto_core::paper::paper_scenario();
    sc.t_end = 2.0;
    sc.actuator = Some(panto_core::Actuator {
        u_min: -300.0,
        u_max: 300.0,
        rate_max: Some(2000.0),
        time_constant: Some(0.01),
        anti_windup: true,
    });
    // The third window lies past the run's end.
    let windows = [
        common::WINDOWS[0],
        common::WINDOWS[1],
        Window {
            t_from: 5.0,
            t_to: 6.0,
        },
    ];
    let streamed =
        panto_core::sim::simulate_metrics_until(&sc, &windows, None, &AtomicBool::new(false))
            .unwrap()
            .unwrap();
    let rec = simulate(&sc).unwrap();
    assert_eq!(streamed.diverged_at, rec.diverged_at);
    for (w, got) in windows[..2].iter().zip(&streamed.windows) {
        let (m, e) = got.as_ref().unwrap();
        let want = contact_force_metrics(
            &rec.time,
            &rec.contact_force,
            &rec.contact_force_raw,
            sc.reference,
            w.t_from,
            w.t_to,
        )
        .unwrap();
        let want_e = effort_metrics(
            &rec.time,
            &rec.u,
            &rec.delivered,
            &rec.actuator_limited,
            w.t_from,
            w.t_to,
        )
        .unwrap();
        // Everything but the variance is the same sum in the same order: the same bits.
        assert_eq!(
            (m.mean, m.min, m.max, m.samples),
            (want.mean, want.min, want.max, want.samples)
        );
        assert_eq!(
            (m.rms_error, m.iae, m.loss_of_contact_pct),
            (want.rms_error, want.iae, want.loss_of_contact_pct)
        );
        assert_eq!(*e, want_e);
        // Welford against two passes.
        assert!(
            (m.std - want.std).abs() <= 1e-12 * want.std,
            "{} vs {}",
            m.std,
            want.std
        );
    }
    // A window after the run's end has no samples: refused, named.
    assert_eq!(streamed.windows[2].as_ref().unwrap_err().field, "t_from");
}
