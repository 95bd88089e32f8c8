//! Actuators: the fault model (eq. 3–4, docs/actuators.md D3, D5) and the torque limit (eq. 6–9, 99, 11).

use proptest::prelude::*;
use sbfc::Error;
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};

fn event(start: f64, end: Option<f64>, epsilon_max: f64, gamma: f64, t_sat: f64) -> FaultEvent {
    FaultEvent {
        start,
        end,
        epsilon_max,
        gamma,
        t_sat,
    }
}

fn eps(f: &JointFaults, t: f64) -> f64 {
    f.at(t).0
}

// ---------------------------------------------------------------------------------------------
// Torque limit S(T) (eq. 6–9)
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Through `Actuators::apply`, for any finite commanded torque, bounds, fault level and stuck
    /// torque: `T = T_c + ε (T_sat − T_c)` (eq. 3); `S(T)` is exactly the clamp of `T` to
    /// `[T̲, T̄]` (eq. 6) and never outside it; `s1, s2` are those of eq. 8–9 and
    /// `s1 T + s2` is the clamp to rounding (eq. 7); `S = λ̄ T_c + s_max` with
    /// `λ̄ = s1 (1 − ε)`, `s_max = s2 + s1 ε T_sat` (eq. 99, 11); `saturated ⇔ S ≠ T`.
    #[test]
    fn limit_is_a_clamp_faulty_or_not(
        tc in prop_oneof![
            -1e6..1e6,
            -200.0..200.0,
            Just(80.0),
            Just(-80.0),
            Just(0.0),
            -1e300..1e300,
            Just(f64::MAX),
            Just(-f64::MAX),
        ],
        lower in -1000.0..1000.0_f64,
        width in prop_oneof![1e-3..1.0, 1.0..2000.0_f64],
        faulty in any::<bool>(),
        epsilon_max in 0.0..0.999_f64,
        gamma in 0.01..100.0_f64,
        at in 0.0..5.0_f64,
        t_sat in -300.0..300.0_f64,
    ) {
        let upper = lower + width;
        let limit = TorqueLimit::new(lower, upper).unwrap();
        let faults = if faulty {
            JointFaults::new(vec![event(0.0, None, epsilon_max, gamma, t_sat)]).unwrap()
        } else {
            JointFaults::healthy()
        };
        let act = Actuators::new(vec![faults], vec![limit]).unwrap();
        let mut out = act.output();
        act.apply(at, &[tc], &mut out);

        let e = out.epsilon[0];
        let t_sat_used = if faulty { t_sat } else { 0.0 };
        prop_assert!((0.0..1.0).contains(&e));
        prop_assert_eq!(out.t[0], tc + e * (t_sat_used - tc), "eq. 3");
        let t = out.t[0];
        let s = out.s[0];
        prop_assert_eq!(s, t.clamp(lower, upper), "S(T) is the clamp (eq. 6)");
        prop_assert!(lower <= s && s <= upper);
        prop_assert_eq!(out.saturated[0], s != t);

        // eq. 8–9 and their recomposition eq. 7.
        let lim = limit.apply(t);
        prop_assert_eq!(lim.torque, s);
        let outside = t >= upper || t <= lower;
        let s1 = if outside { 1.0 / (t.abs() + 1.0) } else { 1.0 };
        let bound = if t >= upper { upper } else { lower };
        let s2 = if outside { bound - t / (t.abs() + 1.0) } else { 0.0 };
        let ulp = 8.0 * f64::EPSILON;
        prop_assert!((lim.s1 - s1).abs() <= ulp * s1, "s1 = {} vs {s1}", lim.s1);
        prop_assert!((lim.s2 - s2).abs() <= ulp * (s2.abs() + 1.0), "s2 = {} vs {s2}", lim.s2);
        prop_assert!((lim.s1 * t + lim.s2 - s).abs() <= ulp * (s.abs() + 1.0));

        // eq. 11 and 99.
        let lambda_bar = lim.s1 * (1.0 - e);
        let s_max = lim.s2 + lim.s1 * e * t_sat_used;
        prop_assert_eq!(out.lambda_bar[0], lambda_bar);
        prop_assert_eq!(out.s_max[0], s_max);
        let recomposed = lambda_bar * tc + s_max;
        let scale = s.abs() + lim.s1 * (tc.abs() + t_sat_used.abs()) + lim.s2.abs() + 1.0;
        prop_assert!((recomposed - s).abs() <= ulp * scale, "λ̄ T_c + s_max = {recomposed} vs S = {s}");
        // λ̄ ∈ (0, 1]: the effective authority of a faulty, saturated actuator (eq. 11).
        prop_assert!(lambda_bar > 0.0 && lambda_bar <= 1.0);
    }
}

/// The 1-ulp case (docs/actuators.md, D6): for these torques the recomposition `s1 T + s2` of eq. 7–9 lands
/// one ulp outside the bound (80.00000000000001, 7.300000000000001, …); the applied torque must
/// be the bound itself. The first assertions prove the hazard is real, so the test can fail.
#[test]
fn applied_torque_never_one_ulp_outside() {
    // eq. 9 as the paper writes it, s2 = T̄ − T/(|T| + 1).
    let t: f64 = 32021.749659330166;
    let raw = 1.0 / (t.abs() + 1.0) * t + (80.0 - t / (t.abs() + 1.0));
    assert_eq!(raw, 80.00000000000001);
    assert_eq!(TorqueLimit::CDC2024.apply(t).torque, 80.0);
    assert_eq!(TorqueLimit::CDC2024.apply(-t).torque, -80.0);

    // The library's own s1, s2 overshoot for a 7.3 N·m bound; the torque does not.
    let limit = TorqueLimit::symmetric(7.3).unwrap();
    let t: f64 = 4589.456530762522;
    let lim = limit.apply(t);
    assert!(lim.s1 * t + lim.s2 > 7.3, "hazard reproduced");
    assert_eq!(lim.torque, 7.3);
    assert_eq!(limit.apply(-t).torque, -7.3);

    // Just above / at / below the bound, 1 ulp apart, through a faulty actuator too.
    let above = f64::from_bits(80.0_f64.to_bits() + 1);
    assert_eq!(above, 80.00000000000001);
    let below = f64::from_bits(80.0_f64.to_bits() - 1);
    let l = TorqueLimit::CDC2024;
    assert_eq!(l.apply(above).torque, 80.0);
    assert_eq!(l.apply(80.0).torque, 80.0);
    assert_eq!(l.apply(below).torque, below);
    assert_eq!(l.apply(-above).torque, -80.0);
    let stuck = JointFaults::new(vec![event(0.0, None, 0.5, 10.0, 200.0)]).unwrap();
    let act = Actuators::new(vec![stuck], vec![l]).unwrap();
    let mut out = act.output();
    for k in 0..2000 {
        let tc = 80.0 + k as f64 * 1e-13;
        act.apply(3.0, &[tc], &mut out);
        assert!(out.s[0] <= 80.0 && out.saturated[0]);
    }

    // Exhaustive sweep of many torques and bounds: never outside.
    for bound in [0.3, 1.0, 7.3, 80.0, 123.456] {
        let l = TorqueLimit::symmetric(bound).unwrap();
        for k in 0..20_000 {
            let t = bound * (1.0 + k as f64 * 0.37);
            assert!(l.apply(t).torque <= bound && l.apply(-t).torque >= -bound);
        }
    }
}

/// NaN stays NaN (so the simulator reports divergence) and invalid bounds are rejected
/// (`lower < upper`, both finite).
#[test]
fn limit_validation_and_nan() {
    assert!(TorqueLimit::CDC2024.apply(f64::NAN).torque.is_nan());
    assert!(TorqueLimit::new(1.0, 1.0).is_err());
    assert!(TorqueLimit::new(2.0, 1.0).is_err());
    assert!(TorqueLimit::new(f64::NEG_INFINITY, 1.0).is_err());
    assert!(TorqueLimit::new(0.0, f64::NAN).is_err());
    assert!(TorqueLimit::symmetric(0.0).is_err());
    assert_eq!(TorqueLimit::symmetric(80.0).unwrap(), TorqueLimit::CDC2024);
    assert!(Actuators::new(vec![JointFaults::healthy()], vec![TorqueLimit::CDC2024; 2]).is_err());
}

// ---------------------------------------------------------------------------------------------
// Fault model (eq. 4 from the onset, D3)
// ---------------------------------------------------------------------------------------------

/// ε is 0 before the onset, equals ε0 = 0 at it and follows `ε_max (1 − e^{−γ (t − start)})`:
/// after `1/γ` it is `1 − e^{−1}` of the way, for incipient (small γ) and abrupt (large γ)
/// faults alike; abrupt faults get there `γ_a/γ_i` times sooner.
#[test]
fn incipient_and_abrupt_rates() {
    let one_minus_inv_e = 1.0 - (-1.0_f64).exp();
    for (gamma, label) in [(0.5, "incipient"), (50.0, "abrupt")] {
        let f = JointFaults::new(vec![event(10.0, None, 0.85, gamma, 15.0)]).unwrap();
        assert_eq!(f.at(9.999), (0.0, 0.0), "{label}: healthy before the onset");
        assert_eq!(eps(&f, 10.0), 0.0, "{label}: continuous at the onset");
        let e = eps(&f, 10.0 + 1.0 / gamma);
        assert!((e - 0.85 * one_minus_inv_e).abs() < 1e-14, "{label}: {e}");
        assert_eq!(f.at(10.0 + 1.0 / gamma).1, 15.0);
        // Far later: ε → ε_max < 1 from below (Remark 1 stays satisfied).
        let late = eps(&f, 10.0 + 40.0 / gamma);
        assert!(late <= 0.85 && 0.85 - late < 1e-12, "{label}: {late}");
    }
    // 0.1 s after onset: abrupt is almost complete, incipient has barely begun.
    let inc = JointFaults::new(vec![event(10.0, None, 0.85, 0.5, 15.0)]).unwrap();
    let abr = JointFaults::new(vec![event(10.0, None, 0.85, 50.0, 15.0)]).unwrap();
    assert!((eps(&abr, 10.1) - 0.85 * (1.0 - (-5.0_f64).exp())).abs() < 1e-14);
    assert!((eps(&inc, 10.1) - 0.85 * (1.0 - (-0.05_f64).exp())).abs() < 1e-14);
    // The cdc2024 schedule (D4): joint 1 is severe (ε ≈ 0.84) by 20 s.
    assert!((eps(&inc, 20.0) - 0.85 * (1.0 - (-5.0_f64).exp())).abs() < 1e-14);
    assert!(eps(&inc, 20.0) > 0.84);
}

/// After `end` the fault heals: `ε = ε_end e^{−γ (t − end)}`, continuous at `end`, with
/// `T_sat` still the event's (it only acts through ε), and ε → 0.
#[test]
fn healing_after_end() {
    let gamma = 2.0;
    let f = JointFaults::new(vec![event(1.0, Some(3.0), 0.6, gamma, -7.0)]).unwrap();
    let eps_end = 0.6 * (1.0 - (-gamma * 2.0_f64).exp());
    let before = eps(&f, 3.0 - 1e-12);
    assert!((before - eps_end).abs() < 1e-11, "{before} vs {eps_end}");
    assert!((eps(&f, 3.0) - eps_end).abs() < 1e-15);
    let e = eps(&f, 3.0 + 1.0 / gamma);
    assert!((e - eps_end * (-1.0_f64).exp()).abs() < 1e-15, "{e}");
    assert_eq!(f.at(3.5).1, -7.0, "T_sat stays the event's while healing");
    assert!(eps(&f, 30.0) < 1e-20);
    // Healing is monotone.
    let mut last = eps_end;
    for k in 1..100 {
        let e = eps(&f, 3.0 + k as f64 * 0.05);
        assert!(e < last);
        last = e;
    }
}

/// ε has no jump anywhere: at onsets, at `end`, at a superseding second event (which continues
/// from the value the first left, `ε0`), and at a third event starting during healing.
#[test]
fn epsilon_is_continuous_everywhere() {
    let f = JointFaults::new(vec![
        // Listed out of order on purpose: they are sorted by onset.
        event(4.0, None, 0.2, 5.0, 3.0),
        event(1.0, None, 0.9, 1.0, 10.0),
        event(2.0, Some(3.0), 0.5, 3.0, -5.0),
    ])
    .unwrap();
    let starts: Vec<f64> = f.events().map(|e| e.start).collect();
    assert_eq!(starts, [1.0, 2.0, 4.0]);
    let d = 1e-9;
    for t in [1.0, 2.0, 3.0, 4.0] {
        let (a, b) = (eps(&f, t - d), eps(&f, t + d));
        // |dε/dt| ≤ γ_max · 1 = 5, so 2d·5 bounds the change across the point.
        assert!((a - b).abs() < 1e-8, "jump at t = {t}: {a} → {b}");
    }
    // The second event starts from the first's value at t = 2, not from 0.
    let eps0 = 0.9 * (1.0 - (-1.0_f64).exp());
    assert!((eps(&f, 2.0) - eps0).abs() < 1e-15);
    assert_eq!(f.at(2.0).1, -5.0, "superseded from its start");
    assert_eq!(f.at(1.999).1, 10.0);
    // And moves from ε0 towards its own ε_max = 0.5 (down) at its own rate.
    let e = eps(&f, 2.0 + 1.0 / 3.0);
    let want = eps0 + (0.5 - eps0) * (1.0 - (-1.0_f64).exp());
    assert!((e - want).abs() < 1e-14, "{e} vs {want}");
    // Heals from t = 3; the third event starts at 4 from the healed value.
    let eps_end = eps0 + (0.5 - eps0) * (1.0 - (-3.0_f64).exp());
    let healed = eps_end * (-3.0_f64).exp();
    assert!((eps(&f, 4.0) - healed).abs() < 1e-15);
    assert_eq!(f.at(4.0).1, 3.0);
}

/// A superseding event that starts before the previous one's `end` cancels that healing.
#[test]
fn superseding_event_cancels_earlier_end() {
    let f = JointFaults::new(vec![
        event(1.0, Some(5.0), 0.5, 2.0, 0.0),
        event(3.0, None, 0.8, 2.0, 0.0),
    ])
    .unwrap();
    let e3 = 0.5 * (1.0 - (-4.0_f64).exp());
    assert!((eps(&f, 3.0) - e3).abs() < 1e-15);
    // At t = 6 (after the first event's end) ε still rises towards 0.8.
    let want = e3 + (0.8 - e3) * (1.0 - (-6.0_f64).exp());
    assert!((eps(&f, 6.0) - want).abs() < 1e-14);
}

/// `t_sat ≠ 0` is a stuck actuator: as ε → ε_max close to 1, `T → T_sat` whatever `T_c`
/// (eq. 3); `t_sat = 0` is a loss of effectiveness, `T = (1 − ε) T_c`.
#[test]
fn stuck_torque_and_loss_of_effectiveness() {
    let stuck = JointFaults::new(vec![event(0.0, None, 0.999, 1000.0, 15.0)]).unwrap();
    let loss = JointFaults::new(vec![event(0.0, None, 0.4, 1000.0, 0.0)]).unwrap();
    let act = Actuators::new(vec![stuck, loss], vec![TorqueLimit::CDC2024; 2]).unwrap();
    let mut out = act.output();
    for tc in [-70.0, -10.0, 0.0, 30.0, 70.0] {
        act.apply(1.0, &[tc, tc], &mut out);
        assert!((out.epsilon[0] - 0.999).abs() < 1e-15);
        assert!(
            (out.t[0] - 15.0).abs() <= 0.0011 * (15.0 - tc).abs() + 1e-12,
            "T = {}",
            out.t[0]
        );
        assert!((out.t[1] - 0.6 * tc).abs() < 1e-12);
        assert!(
            (out.lambda_bar[1] - 0.6).abs() < 1e-15,
            "λ̄ = 1 − ε unsaturated"
        );
        assert_eq!(out.s_max[1], 0.0);
    }
    // The stuck torque is what the joint gets even for a huge command in either direction,
    // yet the limit still holds.
    act.apply(1.0, &[1e5, -1e5], &mut out);
    assert_eq!(out.s[0], 80.0);
    assert_eq!(out.s[1], -80.0);
}

/// Remark 1: `ε = 1` makes the joint uncontrollable, so `epsilon_max` must be in `[0, 1)`;
/// rejections say why (the message mentions Remark 1). Also `γ > 0`, `end > start`, finite
/// `start ≥ 0` and `t_sat`, distinct onsets.
#[test]
fn invalid_events_are_rejected() {
    for bad in [1.0, 1.5, -0.1, f64::NAN, f64::INFINITY] {
        let e = event(1.0, None, bad, 1.0, 0.0);
        let err = e.validate().unwrap_err();
        assert!(
            matches!(
                err,
                Error::Invalid {
                    field: "epsilon_max",
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("Remark 1"), "{err}");
        let err = JointFaults::new(vec![e]).unwrap_err();
        assert!(err.to_string().contains("Remark 1"), "{err}");
    }
    assert!(event(1.0, None, 0.0, 1.0, 0.0).validate().is_ok());
    assert!(event(1.0, None, 0.999_999, 1.0, 0.0).validate().is_ok());

    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = event(1.0, None, 0.5, bad, 0.0).validate().unwrap_err();
        assert!(
            matches!(err, Error::Invalid { field: "gamma", .. }),
            "{err:?}"
        );
    }
    for bad in [1.0, 0.5, f64::NAN] {
        let err = event(1.0, Some(bad), 0.5, 1.0, 0.0).validate().unwrap_err();
        assert!(
            matches!(err, Error::Invalid { field: "end", .. }),
            "{err:?}"
        );
    }
    assert!(
        event(1.0, Some(1.0 + 1e-9), 0.5, 1.0, 0.0)
            .validate()
            .is_ok()
    );
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let err = event(bad, None, 0.5, 1.0, 0.0).validate().unwrap_err();
        assert!(
            matches!(err, Error::Invalid { field: "start", .. }),
            "{err:?}"
        );
    }
    let err = event(1.0, None, 0.5, 1.0, f64::NAN).validate().unwrap_err();
    assert!(
        matches!(err, Error::Invalid { field: "t_sat", .. }),
        "{err:?}"
    );
    let err = JointFaults::new(vec![
        event(2.0, None, 0.5, 1.0, 0.0),
        event(2.0, None, 0.3, 1.0, 0.0),
    ])
    .unwrap_err();
    assert!(
        matches!(err, Error::Invalid { field: "start", .. }),
        "{err:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// For any valid schedule of up to three events, ε stays in `[0, max ε_max] ⊂ [0, 1)`
    /// (Remark 1 holds at all times) and is continuous at every onset and end.
    #[test]
    fn epsilon_bounded_and_continuous(
        raw in proptest::collection::vec(
            (0.0..10.0_f64, proptest::option::of(0.01..5.0_f64), 0.0..0.99_f64, 0.05..200.0_f64),
            1..4,
        ),
    ) {
        let events: Vec<FaultEvent> = raw
            .iter()
            .map(|&(s, dur, em, g)| event(s, dur.map(|d| s + d), em, g, 1.0))
            .collect();
        let Ok(f) = JointFaults::new(events.clone()) else {
            // Only equal onsets are invalid here.
            prop_assert!(events.iter().any(|a| events.iter().filter(|b| b.start == a.start).count() > 1));
            return Ok(());
        };
        let cap = events.iter().map(|e| e.epsilon_max).fold(0.0, f64::max);
        let g_max = events.iter().map(|e| e.gamma).fold(0.0, f64::max);
        for k in 0..400 {
            let e = eps(&f, k as f64 * 0.04);
            prop_assert!((0.0..1.0).contains(&e) && e <= cap + 1e-15, "ε = {e}");
        }
        let d = 1e-10;
        for t in events.iter().flat_map(|e| [Some(e.start), e.end]).flatten() {
            let (a, b) = (eps(&f, t - d), eps(&f, t + d));
            prop_assert!((a - b).abs() <= 2.0 * d * g_max + 1e-13, "jump at {t}: {a} → {b}");
        }
    }
}
