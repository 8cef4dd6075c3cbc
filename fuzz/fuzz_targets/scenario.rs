//! Fuzzes `Scenario::validate` and `simulate` of panto_core.
//!
//! Each input is read by `arbitrary::Unstructured` into a whole scenario. Every float field is
//! drawn either from raw bits (any f64: NaN, infinities, subnormals, 1e308) or as a sane value
//! (the paper's, scaled by a small factor, negated or zeroed), so the fuzzer exercises both the
//! refusals of the validation and the integration of accepted scenarios. Controllers and
//! breakpoint profiles go through their validating constructors, and also, for the controllers
//! whose fields are public, straight into the struct (the way a Rust caller may build them).
//!
//! Asserted: nothing panics (libFuzzer reports a panic as a crash); a refusal names a field
//! (`CoreError::field_path`, the index filled in) and the part of the scenario it belongs to; an
//! accepted run either records only finite values or is flagged diverged. Runs are kept short:
//! simulate is called only when the step count is at most `MAX_STEPS`.

#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use nalgebra::{Matrix5, Vector5};
use panto_core::augmented::b_bar1;
use panto_core::fault::{BIAS_FIELDS, BreakpointFields, RHO_FIELDS};
use panto_core::{
    Actuator,
    AdaptiveFtc, AdaptiveGains, AdaptiveState, BiasProfile, ControllerSpec, CoreError,
    FaultProfile, FixedGain, Interp, Noise, PI, PantographParams, Passive, Piecewise, Scenario,
    Sinusoid, simulate,
};

/// Most RK4 steps one input may run (a few ms each input).
const MAX_STEPS: usize = 2_000;

/// The refused field's path with its index filled in, e.g. `fault.rho_times[2]`.
fn path(e: &CoreError) -> String {
    e.field_path().to_string()
}

/// A refused breakpoint profile names its own times or values.
fn assert_breakpoint_error(e: &CoreError, fields: BreakpointFields) {
    assert!(
        e.field == fields.times || e.field == fields.values,
        "{e} (expected {} or {})",
        fields.times,
        fields.values
    );
}

/// A float near `sane`: raw bits, the value itself, scaled, negated or zero.
fn float(u: &mut Unstructured<'_>, sane: f64) -> Result<f64> {
    Ok(match u.int_in_range(0u8..=7)? {
        0 => f64::from_bits(u.arbitrary::<u64>()?),
        1 => *u.choose(&[
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.0,
            -0.0,
        ])?,
        2 => -sane,
        3 => 0.0,
        4 => sane * f64::from(u.int_in_range(1u16..=1000)?) / 100.0,
        _ => sane,
    })
}

fn floats<const N: usize>(u: &mut Unstructured<'_>, sane: [f64; N]) -> Result<[f64; N]> {
    let mut out = sane;
    for v in out.iter_mut() {
        *v = float(u, *v)?;
    }
    Ok(out)
}

fn interp(u: &mut Unstructured<'_>) -> Result<Interp> {
    Ok(if u.arbitrary::<bool>()? {
        Interp::Linear
    } else {
        Interp::Hold
    })
}

/// Breakpoints with times mostly increasing (sometimes equal or reversed) inside [0, 0.3] s.
fn breakpoints(u: &mut Unstructured<'_>, value: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = u.int_in_range(0usize..=5)?;
    let (mut times, mut values) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut t = 0.0;
    for _ in 0..n {
        times.push(float(u, t)?);
        values.push(float(u, value)?);
        t += 0.05 * f64::from(u.int_in_range(0u8..=3)?);
    }
    // Lengths that disagree now and then.
    if u.int_in_range(0u8..=15)? == 0 {
        values.push(value);
    }
    Ok((times, values))
}

fn params(u: &mut Unstructured<'_>) -> Result<PantographParams> {
    let d = PantographParams::default();
    let [m1, b1, k1, m2, b2, kc0, kc1, bc0, bc1, speed, span_length] = floats(
        u,
        [
            d.m1,
            d.b1,
            d.k1,
            d.m2,
            d.b2,
            d.kc0,
            d.kc1,
            d.bc0,
            d.bc1,
            d.speed,
            d.span_length,
        ],
    )?;
    Ok(PantographParams {
        m1,
        b1,
        k1,
        m2,
        b2,
        kc0,
        kc1,
        bc0,
        bc1,
        deltas: floats(u, d.deltas)?,
        speed,
        span_length,
        nominal: u.arbitrary()?,
    })
}

/// A fault profile, or None when its constructors refuse it (that refusal is checked here).
fn fault(u: &mut Unstructured<'_>) -> Result<Option<FaultProfile>> {
    let (rt, rv) = breakpoints(u, 0.5)?;
    let rho = match Piecewise::new(RHO_FIELDS, rt, rv, interp(u)?) {
        Ok(p) => p,
        Err(e) => {
            assert_breakpoint_error(&e, RHO_FIELDS);
            return Ok(None);
        }
    };
    let mut sinusoids = Vec::new();
    for _ in 0..u.int_in_range(0u8..=2)? {
        sinusoids.push(Sinusoid {
            amplitude: float(u, 20.0)?,
            omega: float(u, 3.0)?,
            phase: float(u, 0.0)?,
        });
    }
    let piecewise = if u.arbitrary::<bool>()? {
        let (bt, bv) = breakpoints(u, 10.0)?;
        match Piecewise::new(BIAS_FIELDS, bt, bv, interp(u)?) {
            Ok(p) => Some(p),
            Err(e) => {
                assert_breakpoint_error(&e, BIAS_FIELDS);
                return Ok(None);
            }
        }
    } else {
        None
    };
    let bias = BiasProfile {
        constant: float(u, 5.0)?,
        sinusoids,
        piecewise,
    };
    match FaultProfile::new(rho, bias) {
        Ok(f) => Ok(Some(f)),
        Err(e) => {
            assert!(path(&e).starts_with("fault."), "{e}");
            Ok(None)
        }
    }
}

fn matrix(u: &mut Unstructured<'_>, diag: f64) -> Result<Matrix5<f64>> {
    let mut m = Matrix5::identity() * diag;
    // Mostly a clean diagonal; sometimes single corrupted entries (asymmetric, NaN, negative).
    for _ in 0..u.int_in_range(0u8..=3)? {
        let (i, j) = (u.int_in_range(0usize..=4)?, u.int_in_range(0usize..=4)?);
        m[(i, j)] = float(u, m[(i, j)])?;
    }
    Ok(m)
}

/// A controller, or None when its validating constructor refuses it.
fn controller(u: &mut Unstructured<'_>, p: &PantographParams) -> Result<Option<ControllerSpec>> {
    let direct = u.arbitrary::<bool>()?;
    let spec = match u.int_in_range(0u8..=3)? {
        0 => {
            let uplift = float(u, 100.0)?;
            if direct {
                Ok(Passive { uplift })
            } else {
                Passive::new(uplift)
            }
            .map(ControllerSpec::Passive)
        }
        1 => {
            let k = Vector5::from(floats(u, [0.0, -50.0, -500.0, 0.0, -1000.0])?);
            let u0 = float(u, 100.0)?;
            if direct {
                Ok(FixedGain { k, u0 })
            } else {
                FixedGain::new(k, u0)
            }
            .map(ControllerSpec::FixedGain)
        }
        2 => {
            let [kp, ki, u0] = floats(u, [0.5, 5.0, 100.0])?;
            if direct {
                Ok(PI { kp, ki, u0 })
            } else {
                PI::new(kp, ki, u0)
            }
            .map(ControllerSpec::PI)
        }
        _ => {
            let g = AdaptiveGains::<f64>::paper();
            let [gamma1, gamma2, eta, rho0, epsilon, beta] =
                floats(u, [g.gamma1, g.gamma2, g.eta, g.rho0, g.epsilon, g.beta])?;
            let gains = AdaptiveGains {
                gamma: matrix(u, 5.0)?,
                gamma1,
                gamma2,
                eta,
                rho0,
                epsilon,
                beta,
            };
            let s0 = AdaptiveState::<f64>::paper();
            let k = floats(
                u,
                [
                    s0.k1_hat[0],
                    s0.k1_hat[1],
                    s0.k1_hat[2],
                    s0.k1_hat[3],
                    s0.k1_hat[4],
                ],
            )?;
            let initial = AdaptiveState {
                k1_hat: Vector5::from(k),
                k4_hat: float(u, 1.0)?,
                k5_hat: float(u, 2.0)?,
            };
            // b_bar1 needs 1/m2: only for params the validation accepted.
            let b1 = if p.validate().is_ok() {
                b_bar1(p)
            } else {
                b_bar1(&PantographParams::default())
            };
            // Its fields are private: the constructor is the only way in, and it checks P, the
            // gains and the initial estimates.
            AdaptiveFtc::new(&matrix(u, 1e-3)?, &b1, gains, initial)
                .map(ControllerSpec::AdaptiveFtc)
        }
    };
    match spec {
        Ok(s) => Ok(Some(s)),
        Err(e) => {
            // The adaptive gains too: `controller.gains.*` (control/adaptive.rs).
            assert!(path(&e).starts_with("controller."), "{e}");
            Ok(None)
        }
    }
}

/// No actuator (the paper's), or limits from the input (crossed, zero or NaN ones included).
fn actuator(u: &mut Unstructured<'_>) -> Result<Option<Actuator>> {
    if u.is_empty() || !u.arbitrary::<bool>()? {
        return Ok(None);
    }
    let optional = |u: &mut Unstructured<'_>, sane: f64| -> Result<Option<f64>> {
        Ok(if u.arbitrary::<bool>()? {
            Some(float(u, sane)?)
        } else {
            None
        })
    };
    Ok(Some(Actuator {
        u_min: float(u, -300.0)?,
        u_max: float(u, 300.0)?,
        rate_max: optional(u, 2000.0)?,
        time_constant: optional(u, 0.01)?,
        anti_windup: u.arbitrary()?,
    }))
}

fn scenario(u: &mut Unstructured<'_>) -> Result<Option<Scenario>> {
    let params = params(u)?;
    let Some(fault) = fault(u)? else {
        return Ok(None);
    };
    let Some(controller) = controller(u, &params)? else {
        return Ok(None);
    };
    let dt = float(u, 1e-4)?;
    // t_end mostly a whole number of steps (up to a few thousand), sometimes anything.
    let t_end = if u.arbitrary::<bool>()? {
        dt * f64::from(u.int_in_range(1u16..=3000)?)
    } else {
        float(u, 0.1)?
    };
    let noise = Noise {
        power: if u.arbitrary::<bool>()? {
            0.0
        } else {
            float(u, 100.0)?
        },
        sample_time: if u.arbitrary::<bool>()? {
            dt * f64::from(u.int_in_range(1u8..=100)?)
        } else {
            float(u, 0.01)?
        },
        seed: u.arbitrary()?,
    };
    let record_every = *u.choose(&[0usize, 1, 2, 7, 10, 100, usize::MAX])?;
    Ok(Some(Scenario {
        params,
        fault,
        noise,
        controller,
        reference: float(u, 100.0)?,
        x0: floats(u, [0.0, 0.0, 0.0, 0.0, 0.01])?,
        t_end,
        dt,
        record_every,
        divergence_bound: float(u, 10.0)?,
        max_output_bytes: *u.choose(&[0u64, 1, 4096, 1 << 20, 2 << 30, u64::MAX])?,
        // Read last, so inputs from before the actuator existed decode as they did.
        actuator: actuator(u)?,
    }))
}

/// The step count as `Scenario::n_steps` would compute it, without the usize saturation.
fn steps(sc: &Scenario) -> f64 {
    libm::round(sc.t_end / sc.dt)
}

fn check(sc: &Scenario) {
    match sc.validate() {
        Err(e) => {
            let field = path(&e);
            assert!(!field.is_empty(), "an error without a field: {e}");
            // The message (every rule's text) starts with the field it names.
            assert!(e.to_string().starts_with(&field), "{e}");
            // Compared by path: the errors' values may be NaN, which `==` never matches.
            match simulate(sc) {
                Ok(_) => panic!("simulate accepted what validate refused: {e}"),
                Err(e2) => assert_eq!(path(&e2), field, "simulate refused otherwise: {e2}"),
            }
        }
        Ok(()) => {
            let n = steps(sc);
            assert!(n.is_finite() && n >= 1.0, "validate accepted {n} steps");
            if n > MAX_STEPS as f64 {
                return;
            }
            let out = simulate(sc).expect("validate accepted it");
            assert!(!out.is_empty(), "nothing recorded");
            let channels: [&[f64]; 10] = [
                &out.time,
                &out.states,
                &out.contact_force,
                &out.contact_force_raw,
                &out.u,
                &out.delivered,
                &out.rho,
                &out.bias,
                &out.omega,
                &out.controller_states,
            ];
            let all_finite = channels.iter().all(|c| c.iter().all(|v| v.is_finite()));
            assert!(
                all_finite || out.diverged_at.is_some(),
                "non-finite output without a divergence flag"
            );
            // The state itself is recorded only while it is finite, diverged or not.
            assert!(
                out.states.iter().all(|v| v.is_finite()),
                "a non-finite state was recorded"
            );
            if let Some(t) = out.diverged_at {
                assert!(
                    t > 0.0 && t <= sc.t_end * (1.0 + 1e-9),
                    "diverged_at = {t} outside the run"
                );
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    if let Ok(Some(sc)) = scenario(&mut u) {
        check(&sc);
    }
});
