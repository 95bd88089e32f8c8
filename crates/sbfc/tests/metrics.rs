//! The metrics of Table I (docs/metrics.md) on synthetic sample streams with answers known by
//! construction, and one tiny closed loop checking `Recorder` against `CostAccumulator`.

mod common;

use common::close;
use common::fixtures::{healthy_cdc2024_plant, task};
use sbfc::actuator::ActuatorOutput;
use sbfc::case_study;
use sbfc::control::{Controller, Signal, SignalKind};
use sbfc::sim::metrics::{
    Band, CostAccumulator, CostKind, JointAccumulator, JointMetrics, Phase, Recorder,
};
use sbfc::sim::{Observer, Sample, Simulator};

const DT: f64 = 0.01;
const SIGNALS: [Signal; 3] = [
    Signal::new("phi_hat1", SignalKind::AdaptiveEstimate),
    Signal::new("phi_hat2", SignalKind::AdaptiveEstimate),
    Signal::new("q_norm", SignalKind::QNorm),
];

/// One hand-made sample of a 2-joint run.
#[derive(Clone, Copy)]
struct Row {
    e1: [f64; 2],
    e2: [f64; 2],
    s: [f64; 2],
    saturated: [bool; 2],
    lambda_bar: [f64; 2],
    signals: [f64; 3],
}

impl Default for Row {
    fn default() -> Self {
        Self {
            e1: [0.0; 2],
            e2: [0.0; 2],
            s: [0.0; 2],
            saturated: [false; 2],
            lambda_bar: [1.0; 2],
            signals: [0.1, 0.1, 1.0],
        }
    }
}

fn record(rows: &[Row]) -> Recorder {
    let mut rec = Recorder::new(2, DT, rows.len(), &SIGNALS);
    for (k, r) in rows.iter().enumerate() {
        let act = ActuatorOutput {
            epsilon: vec![0.0; 2],
            t: r.s.to_vec(),
            s: r.s.to_vec(),
            lambda_bar: r.lambda_bar.to_vec(),
            s_max: vec![0.0; 2],
            saturated: r.saturated.to_vec(),
        };
        let z = [0.0; 2];
        let flow = rec.observe(&Sample {
            k: k as u64,
            t: k as f64 * DT,
            q: &r.e1,
            qd: &r.e2,
            q_m: &r.e1,
            qd_m: &r.e2,
            q_d: &z,
            qd_d: &z,
            e1: &r.e1,
            e2: &r.e2,
            tc: &r.s,
            actuators: &act,
            signals: &r.signals,
        });
        assert!(flow.is_continue());
    }
    assert_eq!(rec.len(), rows.len());
    rec
}

/// Rows whose `‖e1‖∞` is `err[k]` (joint 1 carries it, joint 2 carries −½ of it).
fn rows_from(err: &[f64]) -> Vec<Row> {
    err.iter()
        .map(|&e| Row {
            e1: [e, -0.5 * e],
            e2: [0.1, 0.0],
            ..Row::default()
        })
        .collect()
}

fn phase(start: f64, end: f64) -> Phase {
    common::phase("p", start, end)
}

/// A phase of 100 samples: `‖e1‖∞` falls linearly from 1 to 0.01 over k = 0…40, then 0.01 with
/// a bump of 0.012 at k = 80. Tracking error = max over the last 25 % (k = 75…99) = 0.012;
/// e_peak = 1; band = 0.012 + 0.02 (1 − 0.012) = 0.03176; the last sample above the band is
/// k = 39 (e = 0.03475), so the tracking speed is 40 dt = 0.4 s. Also RMS of ‖e1‖₂, peak
/// |S(T)|, saturated fractions (any joint / per joint) and the three costs of ē.
#[test]
fn phase_metrics_known_answers() {
    let err: Vec<f64> = (0..100)
        .map(|k| match k {
            0..=40 => 1.0 - 0.99 * k as f64 / 40.0,
            80 => 0.012,
            _ => 0.01,
        })
        .collect();
    let mut rows = rows_from(&err);
    for (k, r) in rows.iter_mut().enumerate() {
        r.s = [k as f64 - 50.0, 3.0];
        r.saturated = [k < 30, (20..35).contains(&k)];
    }
    let rec = record(&rows);
    let m = rec
        .phase(&phase(0.0, 1.0), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(m.tracking_error, 0.012);
    assert_eq!(m.e_peak, 1.0);
    assert!(close(m.band, 0.03176), "{}", m.band);
    assert!(
        close(m.tracking_speed.unwrap(), 0.4),
        "{:?}",
        m.tracking_speed
    );
    let mean_sq: f64 = err.iter().map(|e| 1.25 * e * e).sum::<f64>() / 100.0;
    assert!(close(m.rms_e1, mean_sq.sqrt()));
    assert_eq!(m.peak_torque, 50.0);
    assert!(close(m.saturated_fraction, 0.35));
    assert!(close(m.saturated_fraction_per_joint[0], 0.30));
    assert!(close(m.saturated_fraction_per_joint[1], 0.15));

    // ē² = ‖e1‖² + ‖e2‖² = 1.25 e² + 0.01.
    let e_bar: Vec<f64> = err.iter().map(|e| (1.25 * e * e + 0.01).sqrt()).collect();
    let rms = (e_bar.iter().map(|e| e * e).sum::<f64>() / 100.0).sqrt();
    let mean = e_bar.iter().sum::<f64>() / 100.0;
    let std = (e_bar.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / 100.0).sqrt();
    assert!(close(m.cost, rms));
    assert!(close(rec.cost(CostKind::Rms, 0.0, 1.0), rms));
    assert!(close(rec.cost(CostKind::Std, 0.0, 1.0), std));
    assert!(close(rec.cost(CostKind::Iae, 0.0, 1.0), mean * 100.0 * DT));
    assert_eq!(
        rec.cost(CostKind::Rms, 0.5, 0.5),
        f64::INFINITY,
        "empty window"
    );
    // RMS counts a constant offset; std does not (D13, docs/metrics.md).
    let flat = record(&rows_from(&[0.3; 10]));
    assert!(close(
        flat.cost(CostKind::Rms, 0.0, 0.1),
        (1.25_f64 * 0.09 + 0.01).sqrt()
    ));
    assert!(flat.cost(CostKind::Std, 0.0, 0.1) < 1e-15);
}

/// "Not settled": if `e_peak` lies in the last 25 % of the phase the error is still growing and
/// the tracking speed is `None`, never 0. The boundary: with 100 samples the last 25 % starts
/// at k = 75 (peak at 74 → settled, at 75 → `None`).
#[test]
fn peak_in_last_quarter_is_not_settled() {
    let with_peak_at = |p: usize| {
        let err: Vec<f64> = (0..100).map(|k| if k == p { 0.5 } else { 0.01 }).collect();
        record(&rows_from(&err))
            .phase(&phase(0.0, 1.0), Band::default(), CostKind::Rms)
            .unwrap()
    };
    assert_eq!(with_peak_at(75).tracking_speed, None);
    assert_eq!(with_peak_at(99).tracking_speed, None);
    // Peak at 74 is outside the tail: settles right after it, 75 dt.
    let m = with_peak_at(74);
    assert!(
        close(m.tracking_speed.unwrap(), 0.75),
        "{:?}",
        m.tracking_speed
    );
    // A growing error (ramp) is not settled either.
    let ramp: Vec<f64> = (0..100).map(|k| 0.001 * k as f64).collect();
    let m = record(&rows_from(&ramp))
        .phase(&phase(0.0, 1.0), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(m.tracking_speed, None);
}

/// Settled from the start gives 0 (never leaves the band); the 1e-4 rad floor of the band; an
/// absolute band; a phase not starting at 0 measures from its own start and uses the samples
/// `[round(a/dt), round(b/dt))`.
#[test]
fn band_floor_absolute_and_offset_phase() {
    let m = record(&rows_from(&[0.02; 40]))
        .phase(&phase(0.0, 0.4), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(m.tracking_speed, Some(0.0));

    // Tiny errors: the band is the 1e-4 floor, not e_ss + 2 % (e_peak − e_ss) ≈ 3e-5.
    let tiny: Vec<f64> = (0..40).map(|k| if k < 10 { 5e-4 } else { 2e-5 }).collect();
    let rec = record(&rows_from(&tiny));
    let m = rec
        .phase(&phase(0.0, 0.4), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(m.band, 1e-4);
    assert!(close(m.tracking_speed.unwrap(), 0.1));
    let m = rec
        .phase(&phase(0.0, 0.4), Band::Absolute(1e-3), CostKind::Rms)
        .unwrap();
    assert_eq!((m.band, m.tracking_speed), (1e-3, Some(0.0)));

    // Two phases in one record: [0, 0.5) and [0.5, 1.0), the second with its own transient.
    let err: Vec<f64> = (0..100)
        .map(|k| match k {
            0..=9 => 0.8,
            50..=64 => 0.4,
            _ => 0.001,
        })
        .collect();
    let rec = record(&rows_from(&err));
    let p2 = rec
        .phase(&phase(0.5, 1.0), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(p2.e_peak, 0.4, "0.8 belongs to the first phase");
    assert!(
        close(p2.tracking_speed.unwrap(), 0.15),
        "{:?}",
        p2.tracking_speed
    );
    let p1 = rec
        .phase(&phase(0.0, 0.5), Band::default(), CostKind::Rms)
        .unwrap();
    assert!(close(p1.tracking_speed.unwrap(), 0.1));
    assert!(
        rec.phase(&phase(2.0, 3.0), Band::default(), CostKind::Rms)
            .is_none()
    );
}

/// Recovery time per fault onset (docs/metrics.md, D14): from the onset until `‖e1‖∞` is back within the
/// threshold and stays until the next onset; 0 if it never leaves; `None` if it is still
/// outside at the end of its window, or the onset lies beyond the record.
#[test]
fn recovery_times() {
    let err: Vec<f64> = (0..100)
        .map(|k| match k {
            25..=39 => 0.3, // after the onset at 0.2 s: back within at k = 40
            45 => 0.06,     // a last excursion: recovered for good at k = 46
            80..=99 => 0.2, // after the onset at 0.7 s: never back
            _ => 0.001,
        })
        .collect();
    let rec = record(&rows_from(&err));
    let r = rec.recoveries(&[(0, 0.2), (1, 0.5), (1, 0.7), (0, 5.0)], 0.05);
    assert_eq!(r.len(), 4);
    assert_eq!((r[0].joint, r[0].start, r[0].threshold), (0, 0.2, 0.05));
    assert!(close(r[0].recovery_time.unwrap(), 0.26), "{:?}", r[0]);
    assert_eq!(r[1].recovery_time, Some(0.0), "{:?}", r[1]);
    assert_eq!(r[2].recovery_time, None, "{:?}", r[2]);
    assert_eq!(r[3].recovery_time, None, "{:?}", r[3]);
}

/// Lemma 1 and the rate hooks: min φ̂ per estimate, `lemma1`, min λ̄ over all samples and over
/// unsaturated ones (eq. 11), and the measured decay rate of ‖Q‖: for ‖Q‖ = 5 e^{−3t} down to
/// a 1e-3 floor, saturated for the first 10 samples, the fit runs from 0.1 s to the first
/// sample within 10× the final level (5 e^{−3t} ≤ 0.01 ⇒ t ≥ ln(500)/3 ≈ 2.0715 s, k = 208)
/// and finds the rate 3 1/s.
#[test]
fn stability_and_decay_rate() {
    let rows: Vec<Row> = (0..400)
        .map(|k| {
            let t = k as f64 * DT;
            let sat = k < 10;
            Row {
                saturated: [sat, false],
                lambda_bar: if sat {
                    [0.01, 0.9]
                } else {
                    [0.7, 0.5 + 1e-3 * k as f64]
                },
                signals: [
                    0.1 + (t - 1.0).abs(),
                    0.2 + t,
                    (5.0 * (-3.0 * t).exp()).max(1e-3),
                ],
                ..Row::default()
            }
        })
        .collect();
    let rec = record(&rows);
    let st = rec.stability(Some(&phase(0.0, 4.0)));
    assert_eq!(st.lemma1, Some(true));
    assert_eq!(st.phi_hat_min.len(), 2);
    assert_eq!(st.phi_hat_min[0].0, "phi_hat1");
    assert!(close(st.phi_hat_min[0].1, 0.1));
    assert!(close(st.phi_hat_min[1].1, 0.2));
    assert_eq!(st.lambda_bar_min, Some(0.01));
    assert!(close(st.lambda_bar_min_unsaturated.unwrap(), 0.51));
    let d = st.decay.unwrap();
    assert!(close(d.from, 0.1), "{d:?}");
    assert!(close(d.to, 2.08), "{d:?}");
    assert!((d.level - 1e-3).abs() < 1e-15, "{d:?}");
    assert!((d.rate - 3.0).abs() < 1e-9, "{d:?}");

    // A φ̂ that touches 0 violates Lemma 1.
    let mut bad = rows.clone();
    bad[200].signals[1] = 0.0;
    assert_eq!(record(&bad).stability(None).lemma1, Some(false));
    // No adaptive estimates: `None`.
    let plain = Recorder::new(2, DT, 0, &[]);
    assert_eq!(plain.stability(None).lemma1, None);
}

/// On a real closed loop (SBFC, cdc2024, 0.3 s), the `Recorder`'s cost over a window equals the
/// `CostAccumulator` observing the same run — both are the RMS of ē over `[round(a/dt),
/// round(b/dt))`; the first 0.1 s saturate from q(0) = 0 (docs/metrics.md, "The paper's 0.13 s").
#[test]
fn recorder_agrees_with_cost_accumulator() {
    let plant = healthy_cdc2024_plant();
    let task = task(0.3);
    let sbfc = case_study::sbfc(&plant.robot);
    let mut rec = Recorder::new(2, task.dt, task.steps() as usize, sbfc.signal_info());
    let mut acc = CostAccumulator::new(CostKind::Rms, (1000, 3000), task.dt);
    let mut both = (&mut rec, &mut acc);
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut both)
        .unwrap();
    assert_eq!(rec.len(), 3000);
    assert_eq!(rec.cost(CostKind::Rms, 0.1, 0.3), acc.cost());
    let m = rec
        .phase(&phase(0.0, 0.1), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(m.peak_torque, 80.0);
    assert!(m.saturated_fraction > 0.1);
    assert_eq!(rec.q_norm().unwrap().len(), 3000);
}

/// Regression: two fault events with the same onset on different joints (e.g. both actuators
/// failing at 15 s). "Stays there until the next onset" must mean the next *later* onset; the
/// library used the next entry of the list, so the first event's window was empty and it was
/// reported "not recovered" (`None`) although the error recovered exactly as for the second.
#[test]
fn simultaneous_onsets_share_the_recovery_window() {
    let err: Vec<f64> = (0..100)
        .map(|k| if (20..30).contains(&k) { 0.3 } else { 0.001 })
        .collect();
    let rec = record(&rows_from(&err));
    let r = rec.recoveries(&[(0, 0.2), (1, 0.2), (0, 0.6)], 0.05);
    assert!(close(r[1].recovery_time.unwrap(), 0.1), "{:?}", r[1]);
    assert_eq!(r[0].recovery_time, r[1].recovery_time, "{r:?}");
    assert_eq!(r[2].recovery_time, Some(0.0));
}

/// Issue 10: "recovery 0.0000 s" was reported for an arm that never tracked (7 rad off): its
/// error never left twice its own "healthy accuracy". Without a first phase that tracked
/// (tracking error ≤ `TRACKED_MAX`) there is nothing to recover to: `None` (docs/metrics.md, D14).
#[test]
fn recovery_is_not_reported_for_an_arm_that_never_tracked() {
    use sbfc::sim::Outcome;
    use sbfc::sim::summary::{Evaluation, TRACKED_MAX};
    let evaluation = |phases: Vec<Phase>| Evaluation {
        phases,
        onsets: vec![(0, 0.5)],
        band: Band::default(),
        cost: CostKind::Rms,
        cost_window: (0.0, 1.0),
        per_joint: None,
    };
    let summarize = |err: f64| {
        let rec = record(&rows_from(&[err; 100]));
        let outcome = Outcome::Completed { k: 100 };
        evaluation(vec![phase(0.0, 0.5), phase(0.5, 1.0)]).summarize(&rec, outcome, DT, None)
    };
    let lost = summarize(7.0);
    assert_eq!(lost.phases[0].tracking_error, 7.0);
    assert_eq!(
        lost.recoveries[0].recovery_time, None,
        "{:?}",
        lost.recoveries
    );
    // An arm that tracked, unmoved by the fault, recovers at once (0 s).
    let fine = summarize(0.5 * TRACKED_MAX);
    assert_eq!(
        fine.recoveries[0].recovery_time,
        Some(0.0),
        "{:?}",
        fine.recoveries
    );
}

/// Issue 15, item 7: a settling time is a whole number of samples, written without the
/// product's rounding error: 35 samples of 0.01 s are 0.35 s, not 0.35000000000000003.
#[test]
fn tracking_speed_is_printed_without_rounding_noise() {
    let err: Vec<f64> = (0..60).map(|k| if k < 35 { 1.0 } else { 1e-5 }).collect();
    let m = record(&rows_from(&err))
        .phase(&phase(0.0, 0.6), Band::default(), CostKind::Rms)
        .unwrap();
    assert_eq!(m.tracking_speed, Some(0.35));
    assert_eq!(serde_json::to_string(&m.tracking_speed).unwrap(), "0.35");
}

/// One hand-made sample for the per-joint figures: the state, the error and the torque apart.
#[derive(Clone, Copy, Default)]
struct JointRow {
    q: [f64; 2],
    qd: [f64; 2],
    e1: [f64; 2],
    s: [f64; 2],
    saturated: [bool; 2],
}

/// Feeds `rows` (sample `k` = row `k`) to `observer`.
fn feed(rows: &[JointRow], observer: &mut impl Observer) {
    for (k, r) in rows.iter().enumerate() {
        let act = ActuatorOutput {
            epsilon: vec![0.0; 2],
            t: r.s.to_vec(),
            s: r.s.to_vec(),
            lambda_bar: vec![1.0; 2],
            s_max: vec![0.0; 2],
            saturated: r.saturated.to_vec(),
        };
        let z = [0.0; 2];
        let flow = observer.observe(&Sample {
            k: k as u64,
            t: k as f64 * DT,
            q: &r.q,
            qd: &r.qd,
            q_m: &r.q,
            qd_m: &r.qd,
            q_d: &z,
            qd_d: &z,
            e1: &r.e1,
            e2: &z,
            tc: &r.s,
            actuators: &act,
            signals: &[0.1, 0.1, 1.0],
        });
        assert!(flow.is_continue());
    }
}

/// Joint 1 limited to [−1, 1], joint 2 without limits.
const LIMITS: [Option<(f64, f64)>; 2] = [Some((-1.0, 1.0)), None];

/// 100 samples of 0.01 s with known per-joint signals. In the window [0.2, 0.6) s (k = 20…59,
/// 40 samples): joint 1's `e1 = ±0.5`, joint 2's `e1 = 0.25` on even `k`, 0 on odd; `S = (2, ∓3)`
/// and `q̇ = (0.25, −0.5)`, so `|S q̇| = (0.5, 1.5)`; joint 1 sits at its upper limit (`q = 1`
/// exactly) for k = 30…34, beyond it for k = 40…42 and at its lower limit at k = 50 (9 samples),
/// inside it otherwise; joint 1 saturates for k = 25…31 (7), joint 2 on multiples of 3 (21…57:
/// 13). Outside the window everything is larger (e1 = 9, q = 5, saturated), and must not count.
fn joint_rows() -> Vec<JointRow> {
    (0..100)
        .map(|k| {
            if !(20..60).contains(&k) {
                return JointRow {
                    q: [5.0, 5.0],
                    qd: [7.0, 7.0],
                    e1: [9.0, -9.0],
                    s: [50.0, 50.0],
                    saturated: [true, true],
                };
            }
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let q1 = match k {
                30..=34 => 1.0,
                40..=42 => 1.2,
                50 => -1.0,
                _ => 0.999,
            };
            JointRow {
                q: [q1, 123.0],
                qd: [0.25, -0.5],
                e1: [0.5 * sign, if k % 2 == 0 { 0.25 } else { 0.0 }],
                s: [2.0, -3.0 * sign],
                saturated: [(25..32).contains(&k), k % 3 == 0],
            }
        })
        .collect()
}

/// Issue 14: RMS and max of `e1_i`, RMS of `S_i`, energy `|c v| · duration` for `S = c`,
/// `q̇ = v`, the time at a limit counting exactly the samples at or beyond it (none for a joint
/// without limits), the saturated samples exactly; the window's own samples only.
#[test]
fn per_joint_figures_known_answers() {
    let mut acc = JointAccumulator::over(LIMITS.to_vec(), (0.2, 0.6), DT);
    assert_eq!(acc.window(), (20, 60));
    feed(&joint_rows(), &mut acc);
    assert_eq!(acc.len(), 40);
    let m = acc.metrics().unwrap();
    assert_eq!(m.rms_e1, [0.5, 0.03125_f64.sqrt()]);
    assert_eq!(m.max_e1, [0.5, 0.25]);
    assert_eq!(m.rms_torque, [2.0, 3.0]);
    let duration = 40.0 * DT;
    assert!(close(m.energy[0], 0.5 * duration), "{:?}", m.energy);
    assert!(close(m.energy[1], 1.5 * duration), "{:?}", m.energy);
    assert_eq!(m.time_at_limit, [Some(0.09), None]);
    assert_eq!(m.saturated_samples, [7, 13]);
}

/// The energy is absolute work: braking (`S q̇ < 0`) costs as much as driving, so a joint driven
/// forth and back at constant `|S q̇|` spends `|S q̇| · duration`, not 0.
#[test]
fn per_joint_energy_counts_braking_as_work() {
    let rows: Vec<JointRow> = (0..50)
        .map(|k| JointRow {
            qd: [if k < 25 { 0.5 } else { -0.5 }, 0.0],
            s: [4.0, 1.0],
            ..JointRow::default()
        })
        .collect();
    let mut acc = JointAccumulator::over(LIMITS.to_vec(), (0.0, f64::INFINITY), DT);
    feed(&rows, &mut acc);
    let m = acc.metrics().unwrap();
    assert!(close(m.energy[0], 2.0 * 50.0 * DT), "{:?}", m.energy);
    assert_eq!(m.energy[1], 0.0);
}

/// A window that holds no sample has no figures (like a phase without samples).
#[test]
fn per_joint_figures_of_an_empty_window_are_none() {
    let mut acc = JointAccumulator::over(LIMITS.to_vec(), (2.0, 3.0), DT);
    feed(&joint_rows(), &mut acc);
    assert!(acc.is_empty());
    assert_eq!(acc.metrics(), None);
}

/// `Evaluation::per_joint` adds one block per phase and one over the run, each what a lone
/// accumulator over that window gives; every other figure is exactly that of a plain recorder,
/// and without `per_joint` the summary is the plain one, its JSON without any `joints` key.
#[test]
fn per_joint_blocks_in_the_summary_and_nothing_else_changes() {
    use sbfc::sim::Outcome;
    use sbfc::sim::summary::Evaluation;
    let rows = joint_rows();
    let phases = vec![
        common::phase("a", 0.0, 0.5),
        common::phase("b", 0.5, 1.0),
        common::phase("after", 2.0, 3.0),
    ];
    let off = Evaluation {
        phases: phases.clone(),
        onsets: vec![(0, 0.5)],
        band: Band::default(),
        cost: CostKind::Rms,
        cost_window: (0.0, 1.0),
        per_joint: None,
    };
    let on = Evaluation {
        per_joint: Some(LIMITS.to_vec()),
        ..off.clone()
    };
    let outcome = Outcome::Completed { k: 100 };
    let summarize = |e: &Evaluation| {
        let mut rec = e.recorder(2, DT, rows.len(), &SIGNALS);
        feed(&rows, &mut rec);
        e.summarize(&rec, outcome, DT, None)
    };
    let lone = |w: (f64, f64)| -> JointMetrics {
        let mut acc = JointAccumulator::over(LIMITS.to_vec(), w, DT);
        feed(&rows, &mut acc);
        acc.metrics().unwrap()
    };
    let plain = {
        let mut rec = Recorder::new(2, DT, rows.len(), &SIGNALS);
        feed(&rows, &mut rec);
        assert!(rec.joints().is_empty());
        off.summarize(&rec, outcome, DT, None)
    };
    let without = summarize(&off);
    assert_eq!(without, plain);
    assert!(without.joints.is_none());
    let json = serde_json::to_string(&without.phases).unwrap();
    assert!(!json.contains("joints"), "{json}");

    let with = summarize(&on);
    // The phase "after" holds no sample: no entry, as without per-joint figures.
    assert_eq!(with.phases.len(), 2);
    assert_eq!(with.phases[0].joints, Some(lone((0.0, 0.5))));
    assert_eq!(with.phases[1].joints, Some(lone((0.5, 1.0))));
    let run = with.joints.clone().unwrap();
    assert_eq!(run, lone((0.0, f64::INFINITY)));
    assert_eq!(run.saturated_samples, [60 + 7, 60 + 13]);
    let mut stripped = with.clone();
    stripped.joints = None;
    stripped.phases.iter_mut().for_each(|p| p.joints = None);
    assert_eq!(stripped, plain);
    // Phase "a" = k 0…49: the 20 samples before the window of `joint_rows` (q = 5) and the 8 at
    // the upper limit; the sample at the lower limit (k = 50) is phase "b"'s.
    let json = serde_json::to_value(&with.phases[0]).unwrap();
    assert_eq!(
        json["joints"]["time_at_limit"],
        serde_json::json!([0.28, null]),
        "{json}"
    );
}
