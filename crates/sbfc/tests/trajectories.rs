//! Waypoint and recorded references (docs/task.md, "Reference") against their closed forms.

use sbfc::dynamics::{Joint, JointKind};
use sbfc::reference::{Recorded, RecordedOptions, Reference, Waypoint, trapezoid_min_duration};

fn wp(t: f64, q: &[f64]) -> Waypoint {
    Waypoint {
        t,
        q: q.to_vec(),
        qd: None,
    }
}

/// `[q, q̇, q̈]` of every joint at `t`, through the workspace path the simulator uses.
fn at(r: &Reference, t: f64) -> Vec<[f64; 3]> {
    let n = r.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut ws = r.workspace();
    r.sample_cached(&mut ws, t, &mut q, &mut qd, &mut qdd);
    (0..n).map(|i| [q[i], qd[i], qdd[i]]).collect()
}

fn joint(position: Option<(f64, f64)>, velocity: Option<f64>) -> Joint {
    Joint {
        name: "j".into(),
        kind: JointKind::Revolute,
        position,
        velocity,
        effort: None,
    }
}

fn pick_place() -> Vec<Waypoint> {
    vec![
        wp(0.5, &[0.0, 0.2]),
        wp(2.0, &[1.0, -0.4]),
        wp(3.0, &[1.0, 0.3]),
        wp(5.0, &[-0.5, 0.0]),
    ]
}

#[test]
fn quintic_meets_every_waypoint_at_rest_exactly() {
    let w = pick_place();
    let r = Reference::quintic(&w).unwrap();
    for p in &w {
        for (i, x) in at(&r, p.t).iter().enumerate() {
            assert!((x[0] - p.q[i]).abs() < 1e-12, "t {} joint {i}: {x:?}", p.t);
            assert!(x[1].abs() < 1e-12 && x[2].abs() < 1e-12, "{x:?}");
        }
    }
    // The left limits too: the segment before each waypoint ends there (to O(ε) of jerk·ε).
    for p in &w[1..] {
        for (i, x) in at(&r, p.t - 1e-9).iter().enumerate() {
            assert!((x[0] - p.q[i]).abs() < 1e-12 && x[1].abs() < 1e-9, "{x:?}");
        }
    }
}

#[test]
fn quintic_rest_to_rest_midpoint_and_peak_velocity_are_the_closed_forms() {
    let (t0, t1, q0, q1) = (1.0, 3.5, -0.3, 0.9);
    let r = Reference::quintic(&[wp(t0, &[q0]), wp(t1, &[q1])]).unwrap();
    let (d, t) = (q1 - q0, t1 - t0);
    let mid = at(&r, t0 + t / 2.0)[0];
    assert!((mid[0] - (q0 + q1) / 2.0).abs() < 1e-14, "{mid:?}");
    assert!((mid[1] - 15.0 * d / (8.0 * t)).abs() < 1e-13, "{mid:?}");
    assert!(mid[2].abs() < 1e-13);
    // The peak: no sample of q̇ above 15D/(8T).
    let peak = (0..=1000)
        .map(|k| at(&r, t0 + t * k as f64 / 1000.0)[0][1])
        .fold(0.0, f64::max);
    assert!(peak <= 15.0 * d / (8.0 * t) + 1e-14, "{peak}");
}

#[test]
fn quintic_velocity_and_acceleration_are_the_derivatives() {
    let mut w = pick_place();
    w[1].qd = Some(vec![0.4, -0.2]);
    let r = Reference::quintic(&w).unwrap();
    let h = 1e-6;
    for k in 0..600 {
        let t = 0.4 + k as f64 * 0.0083 + 1e-4;
        let (lo, mid, hi) = (at(&r, t - h), at(&r, t), at(&r, t + h));
        for i in 0..2 {
            let dq = (hi[i][0] - lo[i][0]) / (2.0 * h);
            let dqd = (hi[i][1] - lo[i][1]) / (2.0 * h);
            assert!((dq - mid[i][1]).abs() < 1e-7, "t {t}: {dq} vs {:?}", mid[i]);
            assert!(
                (dqd - mid[i][2]).abs() < 1e-6,
                "t {t}: {dqd} vs {:?}",
                mid[i]
            );
        }
    }
    // The given velocity is met at its waypoint; q̈ is 0 there.
    let x = at(&r, 2.0);
    assert!((x[0][1] - 0.4).abs() < 1e-12 && (x[1][1] + 0.2).abs() < 1e-12);
}

#[test]
fn holds_before_the_first_and_after_the_last_waypoint() {
    let w = pick_place();
    let r = Reference::quintic(&w).unwrap();
    assert_eq!(at(&r, 0.0), vec![[0.0, 0.0, 0.0], [0.2, 0.0, 0.0]]);
    assert_eq!(at(&r, 99.0), vec![[-0.5, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    assert_eq!(r.end_time(), Some(5.0));
    // A single waypoint: held for ever.
    let one = Reference::quintic(&[wp(0.0, &[0.3])]).unwrap();
    assert_eq!(at(&one, 2.0), vec![[0.3, 0.0, 0.0]]);
}

#[test]
fn sampling_in_any_order_gives_the_same_values() {
    // The workspace's segment hint must not change a value.
    let r = Reference::quintic(&pick_place()).unwrap();
    let mut ws = r.workspace();
    let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for t in [4.5, 0.7, 2.5, 2.5, 5.0, 1.9, 0.0, 3.0] {
        r.sample_cached(&mut ws, t, &mut q, &mut qd, &mut qdd);
        let (mut q2, mut qd2, mut qdd2) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        r.sample(t, &mut q2, &mut qd2, &mut qdd2);
        assert_eq!((q, qd, qdd), (q2, qd2, qdd2), "t {t}");
    }
}

#[test]
fn bad_waypoints_are_rejected_with_the_waypoint() {
    let e = Reference::quintic(&[wp(0.0, &[0.0]), wp(0.0, &[1.0])]).unwrap_err();
    assert!(e.to_string().contains("waypoint 2 (t = 0 s)"), "{e}");
    let e = Reference::quintic(&[wp(-1.0, &[0.0])]).unwrap_err();
    assert!(e.to_string().contains("waypoint 1"), "{e}");
    let e = Reference::quintic(&[wp(0.0, &[0.0, 1.0]), wp(1.0, &[1.0])]).unwrap_err();
    assert!(
        e.to_string().contains("`q` has 1 entries, expected 2"),
        "{e}"
    );
    assert!(Reference::quintic(&[]).is_err());
}

/// Area under q̇ by the trapezoid rule on a fine grid.
fn integral_of_velocity(r: &Reference, i: usize, t0: f64, t1: f64) -> f64 {
    let m = 200_000;
    let h = (t1 - t0) / m as f64;
    (0..m)
        .map(|k| {
            let t = t0 + k as f64 * h;
            0.5 * (at(r, t)[i][1] + at(r, t + h)[i][1]) * h
        })
        .sum()
}

#[test]
fn trapezoid_covers_the_distance_within_the_limits_and_arrives_together() {
    let w = vec![
        wp(0.0, &[0.0, 0.5, 0.1]),
        wp(2.0, &[1.2, -0.3, 0.1]),
        wp(2.5, &[1.0, -0.3, 0.2]),
    ];
    let (v_max, a_max) = ([1.0, 2.0, 1.0], [4.0, 1.5, 4.0]);
    let r = Reference::trapezoidal(&w, &v_max, &a_max).unwrap();
    for s in 0..2 {
        let (a, b) = (&w[s], &w[s + 1]);
        for i in 0..3 {
            let area = integral_of_velocity(&r, i, a.t, b.t);
            let d = b.q[i] - a.q[i];
            assert!(
                (area - d).abs() < 1e-9,
                "segment {s} joint {i}: {area} vs {d}"
            );
        }
    }
    for k in 0..=5000 {
        let t = 2.6 * k as f64 / 5000.0;
        for (i, x) in at(&r, t).iter().enumerate() {
            assert!(
                x[1].abs() <= v_max[i] * (1.0 + 1e-12),
                "t {t} joint {i}: {x:?}"
            );
            assert!(x[2].abs() <= a_max[i], "t {t} joint {i}: {x:?}");
        }
    }
    // Every joint at its waypoint, at rest, at the waypoint's time (synchronised).
    for p in &w {
        for (i, x) in at(&r, p.t).iter().enumerate() {
            assert!(
                (x[0] - p.q[i]).abs() < 1e-15 && x[1] == 0.0,
                "t {} {x:?}",
                p.t
            );
        }
        for (i, x) in at(&r, p.t - 1e-12).iter().enumerate() {
            assert!((x[0] - p.q[i]).abs() < 1e-12 && x[1].abs() < 1e-11, "{x:?}");
        }
    }
}

#[test]
fn trapezoid_profile_is_the_closed_form() {
    // D = 1, T = 2, a = 2: v_c = 2D/(T + √(T² − 4D/a)) = 2/(2 + √2), t_a = v_c/a.
    let r = Reference::trapezoidal(&[wp(0.0, &[0.0]), wp(2.0, &[1.0])], &[5.0], &[2.0]).unwrap();
    let v_c = 2.0 / (2.0 + 2f64.sqrt());
    let ta = v_c / 2.0;
    let x = at(&r, ta / 2.0)[0];
    assert!(
        (x[0] - 0.25 * ta * ta).abs() < 1e-15 && x[2] == 2.0,
        "{x:?}"
    );
    let x = at(&r, 1.0)[0];
    assert!((x[0] - 0.5).abs() < 1e-15 && (x[1] - v_c).abs() < 1e-15 && x[2] == 0.0);
    // q̈ at a switching instant is the following phase's.
    assert_eq!(at(&r, ta)[0][2], 0.0);
    assert_eq!(at(&r, 2.0 - ta)[0][2], -2.0);
    // A triangle at exactly the shortest duration 2√(D/a) (to rounding: √ of the rounded
    // discriminant t² − 4D/a may leave a cruise of ~1e-8 s).
    let t = trapezoid_min_duration(1.0, 5.0, 2.0);
    assert!((t - 2.0 * 0.5f64.sqrt()).abs() < 1e-15);
    let r = Reference::trapezoidal(&[wp(0.0, &[0.0]), wp(t, &[1.0])], &[5.0], &[2.0]).unwrap();
    let x = at(&r, t / 2.0 - 1e-6)[0];
    assert!((x[1] - 2.0 * t / 2.0).abs() < 3e-6 && x[2] == 2.0, "{x:?}");
}

#[test]
fn infeasible_trapezoid_names_segment_joint_and_shortest_duration() {
    let w = [
        wp(0.0, &[0.0, 0.0]),
        wp(1.0, &[0.1, 0.1]),
        wp(2.0, &[0.1, 3.1]),
    ];
    let e = Reference::trapezoidal(&w, &[1.0, 1.0], &[10.0, 10.0]).unwrap_err();
    // D = 3 > v²/a = 0.1: D/v + v/a = 3.1 s.
    let text = e.to_string();
    assert!(text.contains("segment 2 (t = 1 → 2 s), joint 2"), "{text}");
    assert!(text.contains("at least 3.1 s"), "{text}");
    // Within a_max but not v_max is infeasible too; with the limits raised it is fine.
    assert!(Reference::trapezoidal(&w, &[4.0, 4.0], &[100.0, 100.0]).is_ok());
    assert!(Reference::trapezoidal(&w, &[1.0], &[10.0, 10.0]).is_err());
    let qd = [Waypoint {
        qd: Some(vec![0.0]),
        ..wp(0.0, &[0.0])
    }];
    assert!(Reference::trapezoidal(&qd, &[1.0], &[1.0]).is_err());
}

/// `(joint, t, value)` of a limit error "joint J (`j`): at t = T s the reference's W V is …".
fn where_(e: &str) -> (usize, f64, f64) {
    let joint = e["joint ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let t = e
        .split("at t = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    let v = e.split("'s ").nth(1).unwrap().split(' ').nth(1).unwrap();
    (joint, t.parse().unwrap(), v.parse().unwrap())
}

#[test]
fn limit_checks_name_the_time_and_the_joint() {
    let joints = [
        joint(Some((-1.0, 1.0)), Some(2.0)),
        joint(Some((-0.5, 0.5)), Some(0.5)),
    ];
    // Joint 2 reaches 0.6 at its waypoint at t = 2 s.
    let r = Reference::quintic(&[wp(0.0, &[0.0, 0.0]), wp(2.0, &[0.5, 0.6])]).unwrap();
    let e = r.check_position_limits(&joints).unwrap_err().to_string();
    assert!(e.starts_with("joint 2 (`j`): at t = 2 s"), "{e}");
    // Joint 2's peak velocity 15·0.4/(8·1) = 0.75 > 0.5 at the segment's middle, t = 0.5 s.
    let r = Reference::quintic(&[wp(0.0, &[0.0, 0.0]), wp(1.0, &[0.1, 0.4])]).unwrap();
    r.check_position_limits(&joints).unwrap();
    let e = r.check_velocity_limits(&joints).unwrap_err().to_string();
    let (j, t, v) = where_(&e);
    assert!(
        j == 2 && (t - 0.5).abs() < 1e-9 && (v - 0.75).abs() < 1e-12,
        "{e}"
    );
    // A quintic with a waypoint velocity overshoots its end values: found between grid points.
    let over = [
        Waypoint {
            qd: Some(vec![1.5, 0.0]),
            ..wp(0.0, &[0.9, 0.0])
        },
        wp(1.0, &[0.9, 0.0]),
    ];
    let r = Reference::quintic(&over).unwrap();
    // q − 0.9 = 1.5τ − 9τ³ + 12τ⁴ − 4.5τ⁵, greatest where 1.5 − 27τ² + 48τ³ − 22.5τ⁴ = 0.
    let e = r.check_position_limits(&joints).unwrap_err().to_string();
    let (j, t, v) = where_(&e);
    let slope = 1.5 - 27.0 * t * t + 48.0 * t.powi(3) - 22.5 * t.powi(4);
    let q = 0.9 + 1.5 * t - 9.0 * t.powi(3) + 12.0 * t.powi(4) - 4.5 * t.powi(5);
    assert!(
        j == 1 && slope.abs() < 1e-9 && (v - q).abs() < 1e-12 && v > 1.0,
        "{e}"
    );
    // Without limits nothing is checked.
    let free = [joint(None, None), joint(None, None)];
    r.check_limits(&free).unwrap();
}

fn sine_csv(h: f64, n: usize, with_velocity: bool) -> String {
    let mut s = String::from(if with_velocity { "t,q,qd\n" } else { "t,q\n" });
    for k in 0..n {
        let t = k as f64 * h;
        if with_velocity {
            s += &format!("{t},{},{}\n", t.sin(), 2.0 * t.cos());
        } else {
            s += &format!("{t},{}\n", t.sin());
        }
    }
    s
}

#[test]
fn recorded_derivatives_of_a_sine_are_within_the_smoothing_bound() {
    // h = 10 ms, window 5, |q'''|, |q''''| <= 1. Centred, the slope's error is at most
    // h²·Σk⁴/(6Σk²) = 3.4/6·h² ≈ 5.7e-5 (the Hermite between samples adds O(h³)); the
    // curvature's (2f₋₂ − f₋₁ − 2f₀ − f₁ + 2f₂)/(7h²) errs by 62/(7·24)·h² ≈ 3.7e-5, and its
    // linear interpolation by h²/8 = 1.25e-5: 4.95e-5 in all (bounded by 5e-5). One-sided within two samples of
    // an end: O(h²) for q̇ (≤ 4e-4 here), O(h) for q̈ (≤ 3e-2).
    let h = 0.01;
    let r = Reference::recorded(
        Recorded::from_csv(&sine_csv(h, 301, false), &RecordedOptions::default()).unwrap(),
    );
    let (mut worst_qd, mut worst_qdd) = (0.0f64, 0.0f64);
    // (At 3 s, the last sample, the hold begins: at rest.)
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let x = at(&r, t)[0];
        let interior = (0.03..=2.97).contains(&t);
        let (bq, bqd, bqdd) = if interior {
            (1e-6, 6e-5, 5e-5)
        } else {
            (1e-6, 4e-4, 3e-2)
        };
        assert!((x[0] - t.sin()).abs() < bq, "t {t}: {x:?}");
        assert!((x[1] - t.cos()).abs() < bqd, "t {t}: {x:?}");
        assert!((x[2] + t.sin()).abs() < bqdd, "t {t}: {x:?}");
        if interior {
            worst_qd = worst_qd.max((x[1] - t.cos()).abs());
            worst_qdd = worst_qdd.max((x[2] + t.sin()).abs());
        }
    }
    // At the samples the centred slope's error is at most 5.7e-5 (the bound above).
    for k in 3..298 {
        let t = k as f64 * h;
        assert!((at(&r, t)[0][1] - t.cos()).abs() < 5.7e-5, "t {t}");
    }
    // The bounds are nearly reached (they are the leading error terms, not loose).
    assert!(
        worst_qd > 5e-5 && worst_qdd > 4.5e-5,
        "{worst_qd} {worst_qdd}"
    );
}

#[test]
fn recorded_velocities_are_used_when_given() {
    // The qd column says 2 cos t (not the derivative of sin t): the reference follows it.
    let text = sine_csv(0.01, 101, true);
    let r = Reference::recorded(Recorded::from_csv(&text, &RecordedOptions::default()).unwrap());
    for k in 0..100 {
        let t = k as f64 * 0.01;
        assert!((at(&r, t)[0][1] - 2.0 * t.cos()).abs() < 1e-15, "t {t}");
    }
    // q̈ is the smoothing slope of the given q̇: ≈ −2 sin t.
    let x = at(&r, 0.5)[0];
    assert!((x[2] + 2.0 * 0.5f64.sin()).abs() < 1e-4, "{x:?}");
}

#[test]
fn recorded_non_uniform_samples_are_fitted_on_their_times() {
    // Every third interval twice as long; a quadratic is reproduced exactly.
    let mut text = String::from("t,q1\n");
    let mut t = 0.0;
    for k in 0..40 {
        text += &format!("{t},{}\n", 1.0 + 0.5 * t - 0.75 * t * t);
        t += if k % 3 == 0 { 0.02 } else { 0.01 };
    }
    let r = Reference::recorded(Recorded::from_csv(&text, &RecordedOptions::default()).unwrap());
    for k in 0..100 {
        let t = 0.003 + k as f64 * 0.005;
        let x = at(&r, t)[0];
        assert!((x[1] - (0.5 - 1.5 * t)).abs() < 1e-9, "t {t}: {x:?}");
        assert!((x[2] + 1.5).abs() < 1e-7, "t {t}: {x:?}");
    }
}

#[test]
fn malformed_csv_errors_name_the_line_and_column() {
    let o = RecordedOptions::default();
    let e = |text: &str| Recorded::from_csv(text, &o).unwrap_err().to_string();
    let ok = "t,q1,q2\n0,0,0\n0.1,0,0\n0.2,0,0\n0.3,0,0\n0.4,0,0\n";
    assert!(Recorded::from_csv(ok, &o).is_ok());
    assert_eq!(
        e("# comment\nt,q1,q2\n0,0,0\n0.1,x,0\n"),
        "CSV line 4, column 2: expected a finite number, got `x`"
    );
    assert_eq!(
        e("t,q1\n0,0\n0.1,0,1\n"),
        "CSV line 3: 3 fields, expected 2 (as the header)"
    );
    assert!(e("t,q1\n0,0\n0,1\n").starts_with("CSV line 3, column 1: t = 0 is not after"));
    assert!(e("time,q1\n").starts_with("CSV line 1, column 1"));
    assert!(e("t,q1,x\n").starts_with("CSV line 1, column 3"));
    assert!(e("t,qd1,q1\n").starts_with("CSV line 1, column 3"));
    assert!(e("t,q1,q2,qd1\n").contains("1 `qd` columns, expected none or 2"));
    assert!(e("t,q1\n0,0\n1,0\n").contains("at least `window` = 5 samples"));
    let bad = RecordedOptions { window: 4 };
    assert!(
        Recorded::from_csv(ok, &bad)
            .unwrap_err()
            .to_string()
            .contains("`window` = 4")
    );
}

#[test]
fn recorded_limit_check_names_the_time_and_the_joint() {
    // The fixture: q2 = 0.3 sin(2t) peaks at 0.3 at t = π/4, its velocity 0.6 at t = 0.
    let text = include_str!("../../../fixtures/trajectories/two_link_sine.csv");
    let r = Reference::recorded(Recorded::from_csv(text, &RecordedOptions::default()).unwrap());
    assert_eq!(r.dof(), 2);
    let joints = [
        joint(Some((-1.0, 1.0)), None),
        joint(Some((-0.25, 0.25)), None),
    ];
    // The first sample above 0.25: 0.3 sin(2t) = 0.25 at t ≈ 0.4963, the sample at 0.5 s.
    let e = r.check_position_limits(&joints).unwrap_err().to_string();
    assert_eq!(where_(&e), (2, 0.5, 0.3 * 1f64.sin() + 0.0), "{e}");
    let joints = [joint(None, Some(1.0)), joint(None, Some(0.55))];
    let e = r.check_velocity_limits(&joints).unwrap_err().to_string();
    let (j, t, v) = where_(&e);
    assert!(j == 2 && t == 0.0 && (v - 0.6).abs() < 1e-3, "{e}");
}

#[test]
fn sinusoid_kinds_keep_their_sinusoids() {
    let r = Reference::cdc2024(sbfc::reference::Omega::PiOver4);
    assert_eq!(r.sinusoids().map(<[_]>::len), Some(2));
    assert_eq!(r.end_time(), None);
    assert!(
        Reference::quintic(&pick_place())
            .unwrap()
            .sinusoids()
            .is_none()
    );
}

#[test]
fn the_batched_simulator_samples_a_waypoint_move_as_the_scalar_one() {
    use sbfc::case_study;
    use sbfc::sim::batch::{BatchSimulator, Lane, Width};
    use sbfc::sim::metrics::CostKind;
    use sbfc::sim::{Simulator, Task};
    let plant = case_study::plant((0.3, 0.8));
    let w = [
        wp(0.0, &[0.0, 0.0]),
        wp(0.3, &[0.4, -0.3]),
        wp(0.5, &[0.2, 0.0]),
    ];
    let task = Task::new(Reference::quintic(&w).unwrap(), 0.6);
    let controller = case_study::sbfc(&plant.robot);
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&controller).unwrap();
    let outcome = sim.run_until(&controller, &mut state, task.steps(), &mut ());
    assert!(matches!(outcome, sbfc::sim::Outcome::Completed { k: 6000 }));
    let lanes = [Lane::new(&controller), Lane::new(&controller)];
    for width in [Width::One, Width::Two] {
        let batch = BatchSimulator::new(&plant, &task)
            .unwrap()
            .with_cost(CostKind::Rms, (0, 6000))
            .with_width(width);
        let mut out = batch.results(lanes.len());
        batch.run(&lanes, task.steps(), &mut out).unwrap();
        for r in &out {
            assert_eq!(r.state.q, state.q, "{width:?}");
            assert_eq!(r.state.qd, state.qd, "{width:?}");
        }
    }
}
