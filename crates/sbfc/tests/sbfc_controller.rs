//! The SBFC controller (docs/controller.md; eq. 14–24, 21, 212; Lemma 1).

mod common;

use common::{close, input};
use proptest::prelude::*;
use sbfc::Error;
use sbfc::control::{Adaptation, ControlInput, Controller, Sbfc, SbfcGains};

const G: SbfcGains = SbfcGains::CDC2024;

/// One control sample by hand, paper gains, `I_min⁻¹ = 2`, `φ̂_k = (0.1, 0.2)`,
/// q = (0.3, −0.2), q̇ = (0.1, 0.5), x_d = (0.25, −0.1), ẋ_d = (0.2, 0.4):
///
/// ```text
/// e1 = Q1 = (0.05, −0.1),  e2 = (−0.1, 0.1)                         eq. 14–15
/// κ1 = −½ (62 + 0.2·0.1) Q1 = −31.01 Q1 = (−1.5505, 3.101)           eq. 23
/// Q2 = e2 − κ1 = (1.4505, −3.001)                                    eq. 15
/// T_c = −½ (75 + 3.5·0.2) · 2 · Q2 = −75.7 Q2 = (−109.80285, 227.1757) eq. 24
/// ‖Q1‖² = 0.0125,  ‖Q2‖² = 11.10995125
/// Euler, Ts = 1e-4:
/// φ̂1 = 0.1 + 1e-4 (−1.4·5.6·0.1 + ½·0.2·1.4·0.0125) = 0.099921775      eq. 21
/// φ̂2 = 0.2 + 1e-4 (−0.96·1.9·0.2 + ½·3.5·0.96·11.10995125) = 0.20182999181  eq. 212
/// ```
#[test]
fn one_step_by_hand_euler() {
    let sbfc = Sbfc::new(2, G, 2.0, [0.1, 0.2], Adaptation::Euler).unwrap();
    let mut state = sbfc.init_state();
    assert_eq!(state.phi_hat, [0.1, 0.2]);
    let (q, qd, q_d, qd_d) = ([0.3, -0.2], [0.1, 0.5], [0.25, -0.1], [0.2, 0.4]);
    let x = input(1e-4, &q, &qd, &q_d, &qd_d, &[7.0, -3.0]);

    // Signals are taken before the step: φ̂_k and ‖Q‖ = sqrt(‖Q1‖² + ‖Q2‖²).
    // Then the active gains.
    let mut sig = [0.0; 11];
    sbfc.signals(&state, &x, &mut sig);
    assert_eq!(
        sbfc.signal_info()
            .iter()
            .map(|s| s.name)
            .collect::<Vec<_>>(),
        [
            "phi_hat1", "phi_hat2", "q_norm", "delta1", "delta2", "zeta1", "zeta2", "sigma1",
            "sigma2", "k1", "k2"
        ]
    );
    assert_eq!(&sig[..2], &[0.1, 0.2]);
    assert_eq!(sig[3..], G.to_array());
    assert!(
        close(sig[2], (0.0125_f64 + 11.10995125).sqrt()),
        "{}",
        sig[2]
    );

    // The same numbers, written out from docs/controller.md in code (no library call).
    let e1 = [0.3 - 0.25, -0.2 - -0.1];
    let e2 = [0.1 - 0.2, 0.5 - 0.4];
    let kappa1 = [
        -0.5 * (62.0 + 0.2 * 0.1) * e1[0],
        -0.5 * (62.0 + 0.2 * 0.1) * e1[1],
    ];
    let q2 = [e2[0] - kappa1[0], e2[1] - kappa1[1]];
    let tc_ref = [
        -0.5 * (75.0 + 3.5 * 0.2) * 2.0 * q2[0],
        -0.5 * (75.0 + 3.5 * 0.2) * 2.0 * q2[1],
    ];
    let (q1_sq, q2_sq) = (e1[0] * e1[0] + e1[1] * e1[1], q2[0] * q2[0] + q2[1] * q2[1]);
    let phi1 = 0.1 + 1e-4 * (-1.4 * 5.6 * 0.1 + 0.5 * 0.2 * 1.4 * q1_sq);
    let phi2 = 0.2 + 1e-4 * (-0.96 * 1.9 * 0.2 + 0.5 * 3.5 * 0.96 * q2_sq);
    assert!(close(kappa1[0], -1.5505) && close(kappa1[1], 3.101));
    assert!(close(q2[0], 1.4505) && close(q2[1], -3.001));
    assert!(close(q1_sq, 0.0125) && close(q2_sq, 11.10995125));

    let mut tc = [0.0; 2];
    sbfc.step(&mut state, &x, &mut tc);
    assert!(
        close(tc[0], tc_ref[0]) && close(tc[1], tc_ref[1]),
        "{tc:?} vs {tc_ref:?}"
    );
    assert!(close(state.phi_hat[0], phi1) && close(state.phi_hat[1], phi2));
    assert!(close(tc[0], -109.80285), "{}", tc[0]);
    assert!(close(tc[1], 227.1757), "{}", tc[1]);
    assert!(close(state.phi_hat[0], 0.099921775), "{}", state.phi_hat[0]);
    assert!(
        close(state.phi_hat[1], 0.20182999181),
        "{}",
        state.phi_hat[1]
    );
}

/// The same sample with the exact exponential update over a long period Ts = 0.5 (where
/// Euler would be invalid, k1σ1Ts = 3.92): with `Q` held, `dφ̂/dt = −kσ φ̂ + ½ ζ k ‖Q‖²` gives
/// `φ̂_{k+1} = a φ̂_k + (1 − a) (½ ζ k ‖Q‖²)/(kσ)`, `a = e^{−kσ Ts}`. T_c is the same as Euler's
/// (it uses φ̂_k). Also checks a second sample uses the advanced φ̂ (eq. 23–24 with φ̂_{k+1}).
#[test]
fn one_step_by_hand_exact() {
    let sbfc = Sbfc::new(2, G, 2.0, [0.1, 0.2], Adaptation::Exact).unwrap();
    let mut state = sbfc.init_state();
    let (q, qd, q_d, qd_d) = ([0.3, -0.2], [0.1, 0.5], [0.25, -0.1], [0.2, 0.4]);
    let x = input(0.5, &q, &qd, &q_d, &qd_d, &[0.0, 0.0]);
    let mut tc = [0.0; 2];
    sbfc.step(&mut state, &x, &mut tc);
    assert!(close(tc[0], -109.80285) && close(tc[1], 227.1757), "{tc:?}");
    let (d1, d2) = (1.4 * 5.6, 0.96 * 1.9);
    let (a1, a2) = ((-d1 * 0.5_f64).exp(), (-d2 * 0.5_f64).exp());
    let phi1 = a1 * 0.1 + (1.0 - a1) * (0.5 * 0.2 * 1.4 * 0.0125) / d1;
    let phi2 = a2 * 0.2 + (1.0 - a2) * (0.5 * 3.5 * 0.96 * 11.10995125) / d2;
    assert!(
        close(state.phi_hat[0], phi1),
        "{} vs {phi1}",
        state.phi_hat[0]
    );
    assert!(
        close(state.phi_hat[1], phi2),
        "{} vs {phi2}",
        state.phi_hat[1]
    );
    // Literal values (Python, double precision) guard against a shared mistake above.
    assert!(close(state.phi_hat[0], 0.0022028949443601616));
    assert!(close(state.phi_hat[1], 6.202453599276616));

    // Second sample, same measurement: gains now use φ̂_{k+1}.
    sbfc.step(&mut state, &x, &mut tc);
    let h1 = 0.5 * (62.0 + 0.2 * phi1);
    let q2 = [-0.1 + h1 * 0.05, 0.1 + h1 * -0.1];
    let h2 = 0.5 * (75.0 + 3.5 * phi2) * 2.0;
    assert!(
        close(tc[0], -h2 * q2[0]) && close(tc[1], -h2 * q2[1]),
        "{tc:?}"
    );
}

/// The reference feed-forward `ẍ_d` and the time do not enter SBFC (eq. 24 has neither), and
/// `T_c = 0` exactly on the reference; `φ̂` then only leaks (eq. 21, 212 with Q = 0).
#[test]
fn zero_error_gives_zero_torque() {
    let sbfc = Sbfc::new(3, G, 4.7, [0.1, 0.1], Adaptation::Euler).unwrap();
    let mut state = sbfc.init_state();
    let q = [0.4, -1.0, 2.0];
    let qd = [0.3, 0.0, -0.5];
    let mut tc = [1.0; 3];
    let x = ControlInput {
        t: 12.3,
        ..input(1e-4, &q, &qd, &q, &qd, &[100.0, -50.0, 3.0])
    };
    sbfc.step(&mut state, &x, &mut tc);
    assert_eq!(tc, [0.0; 3]);
    assert!(close(state.phi_hat[0], 0.1 * (1.0 - 1e-4 * 1.4 * 5.6)));
    assert!(close(state.phi_hat[1], 0.1 * (1.0 - 1e-4 * 0.96 * 1.9)));
}

/// `check_period` (Lemma 1 under forward Euler): `φ̂_{k+1} = (1 − kσTs) φ̂_k + Ts·drive` stays
/// positive for every drive ≥ 0 iff `k_j σ_j Ts < 1`; so `kσTs ≥ 1` is rejected for Euler,
/// including exactly 1, for either law; Exact accepts any period.
#[test]
fn check_period_rejects_unstable_euler() {
    let gains = |k1: f64, s1: f64, k2: f64, s2: f64| SbfcGains {
        k1,
        sigma1: s1,
        k2,
        sigma2: s2,
        ..G
    };
    let euler = |g| Sbfc::new(2, g, 1.0, [0.1, 0.1], Adaptation::Euler).unwrap();
    let exact = |g| Sbfc::new(2, g, 1.0, [0.1, 0.1], Adaptation::Exact).unwrap();
    // k1σ1 = 2: Ts = 0.5 is exactly 1.
    let g1 = gains(1.0, 2.0, 0.1, 0.1);
    let err = euler(g1).check_period(0.5).unwrap_err();
    assert!(
        matches!(err, Error::Invalid { field: "k1 sigma1 Ts", value, .. } if value == 1.0),
        "{err:?}"
    );
    assert!(euler(g1).check_period(0.75).is_err());
    assert!(euler(g1).check_period(0.499_999).is_ok());
    // The second law alone violating it.
    let g2 = gains(0.1, 0.1, 4.0, 1.0);
    let err = euler(g2).check_period(0.25).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Invalid {
                field: "k2 sigma2 Ts",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(euler(g2).check_period(0.2).is_ok());
    assert!(exact(g1).check_period(10.0).is_ok());
    assert!(exact(g2).check_period(10.0).is_ok());
    // The paper's gains at 10 kHz are fine.
    assert!(euler(G).check_period(1e-4).is_ok());
    assert!(euler(G).check_period(0.128).is_err()); // k1σ1Ts = 7.84 · 0.128 ≈ 1.004
}

/// Construction checks: every gain finite and > 0, `I_min⁻¹ > 0`, `φ̂(0) > 0` (Lemma 1).
#[test]
fn invalid_settings_are_rejected() {
    for (i, name) in SbfcGains::NAMES.iter().enumerate() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut a = G.to_array();
            a[i] = bad;
            let err = Sbfc::new(
                2,
                SbfcGains::from_array(a),
                1.0,
                [0.1, 0.1],
                Adaptation::Euler,
            )
            .unwrap_err();
            assert!(
                matches!(err, Error::Invalid { field, .. } if field == *name),
                "{err:?}"
            );
        }
    }
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(Sbfc::new(2, G, bad, [0.1, 0.1], Adaptation::Euler).is_err());
        assert!(Sbfc::new(2, G, 1.0, [bad, 0.1], Adaptation::Euler).is_err());
        assert!(Sbfc::new(2, G, 1.0, [0.1, bad], Adaptation::Euler).is_err());
    }
    let sbfc = Sbfc::new(2, G, 1.0, [0.1, 0.1], Adaptation::Euler).unwrap();
    assert!(sbfc.with_gains(SbfcGains { delta1: 0.0, ..G }).is_err());
    assert_eq!(SbfcGains::from_array(G.to_array()), G);
}

/// Theory hooks: `Ψ1 = min(δ1, k1σ1)`, `Ψ2 = min(Ψ1, λ̄_min δ2, k2σ2)` (eq. 41, 45).
#[test]
fn psi_rates() {
    assert!(close(G.psi1(), 7.84));
    assert!(close(G.psi2(1.0), 1.824));
    assert!(close(G.psi2(0.01), 0.75));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// Lemma 1, induction step: from any φ̂_k > 0 and any state, one Euler update with
    /// `kσTs < 1` (what `check_period` accepts) and one exact update with any Ts keep φ̂ > 0.
    #[test]
    fn phi_hat_stays_positive_one_step(
        g in proptest::array::uniform8(0.01..100.0_f64),
        phi in proptest::array::uniform2(1e-6..1e3_f64),
        e in proptest::array::uniform4(-10.0..10.0_f64),
        ts_frac in 0.0..0.999_f64,
        ts_exact in 1e-6..10.0_f64,
    ) {
        let gains = SbfcGains::from_array(g);
        let zero = [0.0, 0.0];
        let x_of = |ts| input(ts, &e[..2], &e[2..], &zero, &zero, &zero);
        // Euler with the largest period allowed scaled by ts_frac.
        let ts = ts_frac / (g[6] * g[4]).max(g[7] * g[5]);
        let euler = Sbfc::new(2, gains, 3.0, phi, Adaptation::Euler).unwrap();
        prop_assert!(euler.check_period(ts).is_ok());
        let mut s = euler.init_state();
        let mut tc = [0.0; 2];
        euler.step(&mut s, &x_of(ts), &mut tc);
        prop_assert!(s.phi_hat.iter().all(|&p| p > 0.0 && p.is_finite()), "{:?}", s.phi_hat);

        let exact = Sbfc::new(2, gains, 3.0, phi, Adaptation::Exact).unwrap();
        let mut s = exact.init_state();
        exact.step(&mut s, &x_of(ts_exact), &mut tc);
        prop_assert!(s.phi_hat.iter().all(|&p| p > 0.0 && p.is_finite()), "{:?}", s.phi_hat);
    }

    /// Lemma 1 over a run: 200 samples with random errors, both adaptations, φ̂ > 0 throughout,
    /// and Euler with a small Ts agrees with Exact (the exact law is the limit of Euler).
    #[test]
    fn phi_hat_stays_positive_over_a_run(
        errors in proptest::collection::vec(proptest::array::uniform4(-1.0..1.0_f64), 200),
    ) {
        let zero = [0.0, 0.0];
        let ts = 1e-4;
        let euler = Sbfc::new(2, G, 4.7, [0.1, 0.1], Adaptation::Euler).unwrap();
        let exact = Sbfc::new(2, G, 4.7, [0.1, 0.1], Adaptation::Exact).unwrap();
        let (mut se, mut sx) = (euler.init_state(), exact.init_state());
        let mut tc = [0.0; 2];
        for e in &errors {
            let x = input(ts, &e[..2], &e[2..], &zero, &zero, &zero);
            euler.step(&mut se, &x, &mut tc);
            exact.step(&mut sx, &x, &mut tc);
            prop_assert!(se.phi_hat.iter().chain(&sx.phi_hat).all(|&p| p > 0.0));
        }
        for j in 0..2 {
            let (a, b) = (se.phi_hat[j], sx.phi_hat[j]);
            prop_assert!((a - b).abs() <= 1e-3 * b.abs(), "φ̂{}: Euler {a} vs exact {b}", j + 1);
        }
    }
}

/// Closed-loop sanity of the theory (Theorem: uniform exponential convergence of ‖Q‖ to a
/// neighbourhood, with torque limits and faults): the paper's gains on the cdc2024 arm with its
/// disturbance, from q(0) = 0 (saturating at ±80 N·m first), then an incipient fault on joint 1
/// from 2 s and an abrupt stuck fault on joint 2 from 3 s (the D4 schedule, compressed in
/// time). The error is small before the faults and stays bounded after them; φ̂ > 0 (Lemma 1)
/// and the torque never exceeds the limit.
#[test]
fn closed_loop_tracks_with_limits_and_faults() {
    use sbfc::case_study;
    use sbfc::sim::metrics::{Band, CostKind, Recorder};
    use sbfc::sim::{Outcome, Simulator};

    let plant = case_study::plant((2.0, 3.0));
    let task = common::fixtures::task(5.0);
    let sbfc = case_study::sbfc(&plant.robot);
    let mut rec = Recorder::new(2, task.dt, task.steps() as usize, sbfc.signal_info());
    let out = Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut rec)
        .unwrap();
    assert_eq!(out, Outcome::Completed { k: 50_000 });
    let phase = |name: &str, start, end| {
        rec.phase(
            &common::phase(name, start, end),
            Band::default(),
            CostKind::Rms,
        )
        .unwrap()
    };
    let start = phase("start", 0.0, 1.0);
    assert_eq!(start.peak_torque, 80.0, "saturates from q(0) = 0");
    assert!(start.e_peak >= 1.0, "starts 1 rad away");
    let healthy = phase("healthy", 1.5, 2.0);
    let faulty = phase("faulty", 3.0, 5.0);
    assert!(healthy.tracking_error < 0.01, "{healthy:?}");
    assert!(faulty.e_peak < 0.05, "{faulty:?}");
    assert!(faulty.peak_torque <= 80.0);
    assert_eq!(rec.stability(None).lemma1, Some(true));
}

/// Online tuning switches gains without touching φ̂ (docs/controller.md, "Switching gains"): `with_gains` keeps `I_min⁻¹`,
/// `φ̂(0)` and the adaptation, and a state advanced under the old gains continues under the new
/// ones exactly as eq. 23–24 with the new gains and the carried φ̂ say.
#[test]
fn with_gains_keeps_everything_else() {
    let a = Sbfc::new(2, G, 2.0, [0.3, 0.4], Adaptation::Exact).unwrap();
    let new = SbfcGains {
        delta1: 10.0,
        delta2: 20.0,
        ..G
    };
    let b = a.with_gains(new).unwrap();
    assert_eq!((b.gains(), b.i_min_inv(), b.dof()), (&new, 2.0, 2));
    assert_eq!(b.init_state(), a.init_state());
    let (q, zero) = ([0.1, 0.0], [0.0, 0.0]);
    let x = input(1e-3, &q, &zero, &zero, &zero, &zero);
    let mut s = a.init_state();
    let mut tc = [0.0; 2];
    a.step(&mut s, &x, &mut tc);
    let phi = s.phi_hat;
    b.step(&mut s, &x, &mut tc);
    // Q1 = (0.1, 0), κ1 = −½ (10 + 0.2 φ̂1) Q1, Q2 = −κ1, T_c = −½ (20 + 3.5 φ̂2) · 2 · Q2.
    let q2 = 0.5 * (10.0 + 0.2 * phi[0]) * 0.1;
    assert!(close(tc[0], -(20.0 + 3.5 * phi[1]) * q2), "{tc:?}");
    assert_eq!(tc[1], 0.0);
}
