//! The firmware in the loop: a sampled run's commands are the firmware step's on what it read
//! (bit for bit, f64 and f32), its hold and delay are what they say, a fast sampled loop
//! approaches the continuous one, and its fields are refused by name.

use panto_core::control::firmware::{Firmware, FirmwareFloat, InPrecision, Readings};
use panto_core::paper::paper_adaptive;
use panto_core::sampled::FirmwareTrace;
use panto_core::{
    Actuator, ControllerSpec, FixedGain, Noise, PI, Precision, Sampling, Scenario, Sensor, Sensors,
    SimResult, simulate,
};

/// The paper's adaptive loop near its operating point, 2 s, with the paper's fault and noise.
fn adaptive(t_end: f64) -> Scenario {
    Scenario {
        x0: [0.0, 0.0, 0.0, 0.0143, 0.0454],
        t_end,
        dt: 1e-4,
        record_every: 1,
        ..Scenario::paper(ControllerSpec::AdaptiveFtc(paper_adaptive()))
    }
}

/// Sensors that do everything: filter, bias, noise and an ADC on every signal.
fn busy_sensors() -> Sensors {
    let s = |bandwidth, noise, quantisation, bias| Sensor {
        bandwidth: Some(bandwidth),
        noise,
        quantisation: Some(quantisation),
        bias,
    };
    Sensors {
        head_position: s(500.0, 1e-5, 5e-5, 1e-5),
        head_velocity: s(500.0, 1e-3, 1e-3, 0.0),
        frame_position: s(500.0, 1e-5, 5e-5, -1e-5),
        frame_velocity: s(500.0, 1e-3, 1e-3, 0.0),
        contact_force: s(300.0, 0.5, 0.1, 1.0),
    }
}

/// Replays a run's firmware trace through a fresh firmware of precision F running `ctrl` (a
/// reference of 100 N, a period of 1 ms): the commands.
fn replay<F: FirmwareFloat, C: InPrecision>(ctrl: &C, trace: &FirmwareTrace) -> Vec<f64> {
    let fw = Firmware {
        controller: ctrl.in_precision::<F>(),
        reference: F::round_from(100.0),
        period: F::round_from(1e-3),
    };
    let mut st = fw.start();
    (0..trace.len())
        .map(|i| {
            let r: [f64; 5] = core::array::from_fn(|j| trace.readings[5 * i + j]);
            let readings = Readings::from_array(r.map(F::round_from));
            fw.step(&mut st, &readings, trace.hold[i]).widen()
        })
        .collect()
}

fn sampled(sc: Scenario, sampling: Sampling) -> SimResult {
    simulate(&Scenario {
        sampling: Some(sampling),
        ..sc
    })
    .unwrap()
}

#[test]
fn recorded_samples_replayed_through_the_firmware_give_the_same_commands_f64_and_f32() {
    let ftc = paper_adaptive();
    for precision in [Precision::F64, Precision::F32] {
        let sc = Scenario {
            actuator: Some(Actuator {
                rate_max: Some(2000.0),
                time_constant: Some(0.01),
                ..Actuator::default()
            }),
            ..adaptive(1.0)
        };
        let sampling = Sampling {
            period: 1e-3,
            delay: 1e-3,
            precision,
            sensors: busy_sensors(),
            seed: 7,
        };
        let out = sampled(sc.clone(), sampling);
        assert!(out.diverged_at.is_none());
        let fw = &out.firmware;
        assert_eq!(fw.len(), 1001);
        assert!(
            fw.hold.iter().any(|h| *h),
            "the realistic actuator binds at some sample"
        );
        let again = match precision {
            Precision::F64 => replay::<f64, _>(&ftc, fw),
            Precision::F32 => replay::<f32, _>(&ftc, fw),
        };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&again), bits(&fw.command), "{precision:?}");
        if precision == Precision::F32 {
            assert!(
                fw.command.iter().all(|u| (*u as f32) as f64 == *u),
                "f32 commands"
            );
        }
    }
}

#[test]
fn the_command_is_held_and_arrives_after_the_delay() {
    let sc = Scenario {
        noise: Noise::off(),
        ..adaptive(0.2)
    };
    // 10 steps a period, 25 steps of delay: sample n's command acts from step 10 n + 25.
    let out = sampled(
        sc,
        Sampling {
            delay: 2.5e-3,
            ..Sampling::every(1e-3)
        },
    );
    let cmd = &out.firmware.command;
    for (k, u) in out.u.iter().enumerate() {
        let want = if k < 25 { 0.0 } else { cmd[(k - 25) / 10] };
        assert_eq!(*u, want, "step {k}");
    }
}

#[test]
fn a_fast_sampled_loop_with_perfect_sensors_approaches_the_continuous_one() {
    // The fixed LMI-like gain and the PI have no state of their own: the differences are the
    // zero-order hold and chi's rectangle sum, both first order in the period.
    let gain = FixedGain {
        k: nalgebra::Vector5::new(-20.0, -300.0, -600.0, -3000.0, -3000.0),
        u0: 100.0,
    };
    let controllers = [
        ControllerSpec::FixedGain(gain),
        ControllerSpec::PI(PI {
            kp: 0.2,
            ki: 10.0,
            u0: 80.0,
        }),
        ControllerSpec::AdaptiveFtc(paper_adaptive()),
    ];
    for c in controllers {
        let sc = Scenario {
            controller: c.clone(),
            noise: Noise::off(),
            t_end: 1.0,
            dt: 2e-5,
            record_every: 50,
            ..adaptive(1.0)
        };
        let cont = simulate(&sc).unwrap();
        let err = |period: f64| {
            let s = sampled(sc.clone(), Sampling::every(period));
            let n = s.contact_force.len();
            (0..n)
                .map(|i| (s.contact_force[i] - cont.contact_force[i]).powi(2))
                .sum::<f64>()
                .sqrt()
                / (n as f64).sqrt()
        };
        let (coarse, fine) = (err(1e-3), err(1e-4));
        assert!(fine < 0.3 * coarse, "{c:?}: {coarse} -> {fine}");
        assert!(fine < 1.0, "{c:?}: rms {fine} N at 10 kHz");
    }
}

#[test]
fn sampling_off_is_the_continuous_loop_and_on_records_the_firmware() {
    let sc = adaptive(0.1);
    let out = simulate(&sc).unwrap();
    assert!(out.firmware.is_empty());
    let s = sampled(sc, Sampling::every(5e-4));
    assert_eq!(s.firmware.len(), 201);
    assert_eq!(s.firmware.time[1], 5e-4);
    assert_eq!(s.len(), out.len());
}

#[test]
fn sampling_fields_are_refused_by_name() {
    let sc = adaptive(0.1);
    let refused = |s: Sampling| {
        Scenario {
            sampling: Some(s),
            ..sc.clone()
        }
        .validate()
        .unwrap_err()
        .field_path()
        .to_string()
    };
    assert_eq!(refused(Sampling::every(1.5e-4)), "sampling.period");
    assert_eq!(refused(Sampling::every(0.0)), "sampling.period");
    assert_eq!(
        refused(Sampling {
            delay: 5e-5,
            ..Sampling::every(1e-3)
        }),
        "sampling.delay"
    );
    let mut sensors = Sensors::default();
    sensors.contact_force.bandwidth = Some(-1.0);
    assert_eq!(
        refused(Sampling {
            sensors,
            ..Sampling::every(1e-3)
        }),
        "sampling.sensors.contact_force.bandwidth"
    );
    sensors.contact_force.bandwidth = None;
    sensors.frame_position.quantisation = Some(0.0);
    assert_eq!(
        refused(Sampling {
            sensors,
            ..Sampling::every(1e-3)
        }),
        "sampling.sensors.frame_position.quantisation"
    );
}

#[test]
fn quantised_readings_sit_on_the_adc_grid() {
    let mut sensors = Sensors::default();
    sensors.contact_force.quantisation = Some(0.25);
    let out = sampled(
        adaptive(0.2),
        Sampling {
            sensors,
            ..Sampling::every(1e-3)
        },
    );
    for i in 0..out.firmware.len() {
        let f = out.firmware.readings[5 * i + 4];
        assert_eq!(f, 0.25 * (f / 0.25).round());
    }
}
