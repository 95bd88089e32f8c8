//! The baselines of Table I (docs/baselines.md): computed torque, PD + gravity, the su2020 stand-in
//! (integral terminal sliding mode) and humaloja2021 (VDC with decentralized observers).
//!
//! Hand-computed steps write the equations out with explicit arithmetic (the two-link `M, C, G`
//! from docs/model.md), never calling the library for the expected value.

mod common;

use std::f64::consts::PI;

use common::baselines::{Baselines, ControllerCheck};
use common::fixtures::{healthy_cdc2024_plant, task};
use common::{assert_close2, close, phase};
use sbfc::Error;
use sbfc::case_study;
use sbfc::control::{
    ComputedTorque, ComputedTorqueGains, ControlInput, Controller, Gains, Humaloja2021,
    Humaloja2021Gains, Humaloja2021Options, Humaloja2021State, PdGravity, PdGravityGains, Su2020,
    Su2020Gains, Tunable, VdcGravity,
};
use sbfc::disturbance::Disturbance;
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::reference::{Omega, Reference, Sinusoid};
use sbfc::sim::metrics::{Band, CostKind, PhaseMetrics, Recorder};
use sbfc::sim::{Outcome, Plant, Simulator, Task};

// The sample of every hand-computed step.
const Q: [f64; 2] = [0.3, -0.2];
const QD: [f64; 2] = [0.1, 0.5];
const Q_D: [f64; 2] = [0.25, -0.1];
const QD_D: [f64; 2] = [0.2, 0.4];
const QDD_D: [f64; 2] = [0.7, -0.3];

/// The sample at `(q, q̇)` on the reference `(Q_D, QD_D, QDD_D)`.
fn input<'a>(ts: f64, q: &'a [f64], qd: &'a [f64]) -> ControlInput<'a> {
    common::input(ts, q, qd, &Q_D, &QD_D, &QDD_D)
}

/// The two-link formulas of docs/model.md for cdc2024 (m = 1, 1; l1 = 1; lc2 = 0.8; I = 0; g = 9.81), written out:
/// `(M, C q̇, G)`.
fn two_link_terms(q: [f64; 2], qd: [f64; 2]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    let (m1, m2, l1, lc1, lc2, g) = (1.0, 1.0, 1.0, 1.0, 0.8, 9.81);
    let c2 = q[1].cos();
    let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
    let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2);
    let m22 = m2 * lc2 * lc2;
    let h = -m2 * l1 * lc2 * q[1].sin();
    let c = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]];
    let cqd = [
        c[0][0] * qd[0] + c[0][1] * qd[1],
        c[1][0] * qd[0] + c[1][1] * qd[1],
    ];
    let g2 = m2 * lc2 * g * (q[0] + q[1]).cos();
    let g1 = (m1 * lc1 + m2 * l1) * g * q[0].cos() + g2;
    ([[m11, m12], [m12, m22]], cqd, [g1, g2])
}

// ---------------------------------------------------------------- computed torque

/// `T_c = M(q)(ẍ_d − K_d ė − K_p e) + C q̇ + G` with K_p = 400, K_d = 40:
/// e = (0.05, −0.1), ė = (−0.1, 0.1), a = (0.7 + 4 − 20, −0.3 − 4 + 40) = (−15.3, 35.7).
#[test]
fn computed_torque_one_step_by_hand() {
    let ct = ComputedTorque::new(TwoLink::cdc2024(), ComputedTorqueGains::DEFAULT).unwrap();
    let (kp, kd) = (400.0, 40.0);
    let e = [Q[0] - Q_D[0], Q[1] - Q_D[1]];
    let e_dot = [QD[0] - QD_D[0], QD[1] - QD_D[1]];
    let a = [
        QDD_D[0] - kd * e_dot[0] - kp * e[0],
        QDD_D[1] - kd * e_dot[1] - kp * e[1],
    ];
    assert!(close(a[0], -15.3) && close(a[1], 35.7), "{a:?}");
    let (m, cqd, g) = two_link_terms(Q, QD);
    let want = [
        m[0][0] * a[0] + m[0][1] * a[1] + cqd[0] + g[0],
        m[1][0] * a[0] + m[1][1] * a[1] + cqd[1] + g[1],
    ];
    let mut state = ct.init_state();
    let mut tc = [0.0; 2];
    ct.step(&mut state, &input(1e-4, &Q, &QD), &mut tc);
    assert_close2(&tc, want);
    // Static: the same sample again gives the same torque.
    ct.step(&mut state, &input(1e-4, &Q, &QD), &mut tc);
    assert_close2(&tc, want);
    assert!(ct.signal_info().is_empty());
}

// ---------------------------------------------------------------- PD + gravity

/// `T_c = −K_p e − K_d ė + G(q)` with K_p = 150, K_d = 12:
/// (−7.5 + 1.2, 15 − 1.2) + G = (−6.3, 13.8) + G.
#[test]
fn pd_gravity_one_step_by_hand() {
    let gains = PdGravityGains {
        kp: 150.0,
        kd: 12.0,
    };
    let pd = PdGravity::new(TwoLink::cdc2024(), gains).unwrap();
    let (_, _, g) = two_link_terms(Q, QD);
    let want = [
        -150.0 * (Q[0] - Q_D[0]) - 12.0 * (QD[0] - QD_D[0]) + g[0],
        -150.0 * (Q[1] - Q_D[1]) - 12.0 * (QD[1] - QD_D[1]) + g[1],
    ];
    assert!(close(want[0] - g[0], -6.3) && close(want[1] - g[1], 13.8));
    let mut state = pd.init_state();
    let mut tc = [0.0; 2];
    pd.step(&mut state, &input(1e-4, &Q, &QD), &mut tc);
    assert_close2(&tc, want);
}

// ---------------------------------------------------------------- su2020 stand-in

fn sig(x: f64, a: f64) -> f64 {
    if x >= 0.0 { x.powf(a) } else { -(-x).powf(a) }
}

/// Two samples with the default su2020 gains (k1 = 25, k2 = 10, α2 = 0.7, K = 20, η = 2, φ = 0.05),
/// Ts = 1e-3. Sample 0: `z_0 = −ė_0` so `s_0 = 0`; `a = ẍ_d − k1 sig^α1(e) − k2 sig^α2(ė)`;
/// then `z_1 = z_0 + Ts (k1 sig^α1(e_0) + k2 sig^α2(ė_0))`. Sample 1 (another measurement):
/// `s_1 = ė_1 + z_1`, joint 1 inside the boundary layer (|s| < φ), joint 2 outside.
#[test]
fn su2020_two_steps_by_hand() {
    let g = Su2020Gains::DEFAULT;
    let su = Su2020::new(TwoLink::cdc2024(), g).unwrap();
    let ts = 1e-3;
    let (k1, k2, alpha2, k, eta, phi) = (25.0, 10.0, 0.7, 20.0, 2.0, 0.05);
    let alpha1 = alpha2 / (2.0 - alpha2);
    assert!(close(g.alpha1(), 0.7 / 1.3));

    let mut state = su.init_state();
    let mut tc = [0.0; 2];
    let mut sig_out = [f64::NAN];
    su.signals(&state, &input(ts, &Q, &QD), &mut sig_out);
    assert_eq!(su.signal_info()[0].name, "s_norm");
    assert_eq!(sig_out[0], 0.0, "s(0) = 0");

    // Sample 0.
    let e0 = [Q[0] - Q_D[0], Q[1] - Q_D[1]];
    let ed0 = [QD[0] - QD_D[0], QD[1] - QD_D[1]];
    let rate0 = [
        k1 * sig(e0[0], alpha1) + k2 * sig(ed0[0], alpha2),
        k1 * sig(e0[1], alpha1) + k2 * sig(ed0[1], alpha2),
    ];
    let a0 = [QDD_D[0] - rate0[0], QDD_D[1] - rate0[1]];
    let (m, cqd, gv) = two_link_terms(Q, QD);
    let want0 = [
        m[0][0] * a0[0] + m[0][1] * a0[1] + cqd[0] + gv[0],
        m[1][0] * a0[0] + m[1][1] * a0[1] + cqd[1] + gv[1],
    ];
    su.step(&mut state, &input(ts, &Q, &QD), &mut tc);
    assert_close2(&tc, want0);
    let z1 = [-ed0[0] + ts * rate0[0], -ed0[1] + ts * rate0[1]];
    assert_close2(&state.z, z1);
    assert!(state.started);

    // Sample 1.
    let (q1, qd1) = ([0.31, -0.21], [0.12, 0.3]);
    let e1 = [q1[0] - Q_D[0], q1[1] - Q_D[1]];
    let ed1 = [qd1[0] - QD_D[0], qd1[1] - QD_D[1]];
    let s1 = [ed1[0] + z1[0], ed1[1] + z1[1]];
    assert!(s1[0].abs() < phi && s1[1].abs() > phi, "{s1:?}");
    let sat = |x: f64| x.clamp(-1.0, 1.0);
    let rate1 = [
        k1 * sig(e1[0], alpha1) + k2 * sig(ed1[0], alpha2),
        k1 * sig(e1[1], alpha1) + k2 * sig(ed1[1], alpha2),
    ];
    let a1 = [
        QDD_D[0] - rate1[0] - k * s1[0] - eta * (s1[0] / phi),
        QDD_D[1] - rate1[1] - k * s1[1] - eta * s1[1].signum(),
    ];
    assert!(close(sat(s1[1] / phi), s1[1].signum()));
    let (m, cqd, gv) = two_link_terms(q1, qd1);
    let want1 = [
        m[0][0] * a1[0] + m[0][1] * a1[1] + cqd[0] + gv[0],
        m[1][0] * a1[0] + m[1][1] * a1[1] + cqd[1] + gv[1],
    ];
    su.signals(&state, &input(ts, &q1, &qd1), &mut sig_out);
    assert!(close(sig_out[0], (s1[0] * s1[0] + s1[1] * s1[1]).sqrt()));
    su.step(&mut state, &input(ts, &q1, &qd1), &mut tc);
    assert_close2(&tc, want1);
    assert_close2(&state.z, [z1[0] + ts * rate1[0], z1[1] + ts * rate1[1]]);
}

/// `sig^a(0) = 0` (no NaN at zero error), and on the reference with zero initial error the
/// torque is the nominal inverse dynamics of the reference.
#[test]
fn su2020_on_the_reference_is_feedforward() {
    let su = Su2020::new(TwoLink::cdc2024(), Su2020Gains::DEFAULT).unwrap();
    let mut state = su.init_state();
    let mut tc = [0.0; 2];
    let x = input(1e-4, &Q_D, &QD_D);
    for _ in 0..3 {
        su.step(&mut state, &x, &mut tc);
    }
    let (m, cqd, g) = two_link_terms(Q_D, QD_D);
    let want = [
        m[0][0] * QDD_D[0] + m[0][1] * QDD_D[1] + cqd[0] + g[0],
        m[1][0] * QDD_D[0] + m[1][1] * QDD_D[1] + cqd[1] + g[1],
    ];
    assert_close2(&tc, want);
    assert_eq!(state.z, [0.0, 0.0]);
}

// ---------------------------------------------------------------- humaloja2021 (VDC)

/// The VDC law of docs/baselines.md written out for cdc2024 (m = 1, 1; l1 = 1; l2 = lc2 = 0.8; g = 9.81; Im = 0.1) with
/// λ = 10, K_L = 100, K_J = 10 (the defaults) and the physical gravity
/// vector (`gravity_x = true`) or the first-specified one without it (I20).
fn vdc_by_hand(
    q_hat: [f64; 2],
    v_hat: [f64; 2],
    q_d: [f64; 2],
    qd_d: [f64; 2],
    qdd_d: [f64; 2],
    gravity_x: bool,
    im: f64,
) -> [f64; 2] {
    let (m1, m2, l1, l2, g) = (1.0, 1.0, 1.0, 0.8, 9.81);
    let (lambda, k_l, k_j) = (10.0, 100.0, 10.0);
    let qr_dot = [
        qd_d[0] + lambda * (q_d[0] - q_hat[0]),
        qd_d[1] + lambda * (q_d[1] - q_hat[1]),
    ];
    let qr_ddot = [
        qdd_d[0] + lambda * (qd_d[0] - v_hat[0]),
        qdd_d[1] + lambda * (qd_d[1] - v_hat[1]),
    ];
    let (s2, c2) = (q_hat[1].sin(), q_hat[1].cos());
    let (s12, c12) = ((q_hat[0] + q_hat[1]).sin(), (q_hat[0] + q_hat[1]).cos());
    let u = [l1 * s2, l1 * c2, 1.0];
    let v2r = [
        u[0] * qr_dot[0],
        u[1] * qr_dot[0],
        u[2] * qr_dot[0] + qr_dot[1],
    ];
    let v2h = [u[0] * v_hat[0], u[1] * v_hat[0], u[2] * v_hat[0] + v_hat[1]];
    // d/dt of V2r with dq̂2/dt ≈ v̂2.
    let v2r_dot = [
        l1 * c2 * v_hat[1] * qr_dot[0] + l1 * s2 * qr_ddot[0],
        -l1 * s2 * v_hat[1] * qr_dot[0] + l1 * c2 * qr_ddot[0],
        qr_ddot[0] + qr_ddot[1],
    ];
    let mm = [
        [m2, 0.0, 0.0],
        [0.0, m2, m2 * l2],
        [0.0, m2 * l2, m2 * l2 * l2],
    ];
    let w = v2h[2];
    let cc = [
        [0.0, -m2 * w, -m2 * l2 * w],
        [m2 * w, 0.0, 0.0],
        [m2 * l2 * w, 0.0, 0.0],
    ];
    let grav = [
        if gravity_x { m2 * g * s12 } else { 0.0 },
        m2 * g * c12,
        m2 * l2 * g * c12,
    ];
    let mut f2r = [0.0; 3];
    for r in 0..3 {
        let mut acc = 0.0;
        for c in 0..3 {
            acc += mm[r][c] * v2r_dot[c] + cc[r][c] * v2r[c];
        }
        f2r[r] = acc + k_l * (v2r[r] - v2h[r]) + grav[r];
    }
    let tau2r = f2r[2];
    let tau1r = u[0] * f2r[0]
        + u[1] * f2r[1]
        + u[2] * f2r[2]
        + m1 * l1 * g * q_hat[0].cos()
        + m1 * l1 * l1 * qr_ddot[0]
        + k_l * (qr_dot[0] - v_hat[0]);
    [
        im * qr_ddot[0] + k_j * (qr_dot[0] - v_hat[0]) + tau1r,
        im * qr_ddot[1] + k_j * (qr_dot[1] - v_hat[1]) + tau2r,
    ]
}

/// One sample with the first-specified gains (L1 = 210, L2 = 200; I19) from observer state
/// q̂ = (0.29, −0.21), v̂ = (0.12, 0.45), measurement q = Q, Ts = 1e-4: torque from docs/baselines.md (both gravity vectors), then the Euler observer update
/// `q̂ += Ts (v̂ + L1 e_o)`, `v̂ += Ts L2 e_o` with `e_o = q − q̂` = (0.01, 0.01). The measured
/// q̇ is never read: NaN there changes nothing.
#[test]
fn humaloja2021_one_step_by_hand() {
    let (q_hat, v_hat) = ([0.29, -0.21], [0.12, 0.45]);
    let ts = 1e-4;
    for (gravity, gravity_x) in [(VdcGravity::Physical, true), (VdcGravity::ZeroX, false)] {
        let options = Humaloja2021Options { im: 0.1, gravity };
        let vdc = Humaloja2021::new(
            &TwoLink::cdc2024(),
            Humaloja2021Gains::SLOW_OBSERVER,
            options,
        )
        .unwrap();
        let mut state = Humaloja2021State {
            q_hat,
            v_hat,
            started: true,
        };
        let nan = [f64::NAN; 2];
        let x = input(ts, &Q, &nan);
        let mut sig = [0.0; 4];
        vdc.signals(&state, &x, &mut sig);
        assert_eq!(sig, [0.29, -0.21, 0.12, 0.45]);
        let mut tc = [0.0; 2];
        vdc.step(&mut state, &x, &mut tc);
        let want = vdc_by_hand(q_hat, v_hat, Q_D, QD_D, QDD_D, gravity_x, 0.1);
        assert_close2(&tc, want);
        let e_o = [Q[0] - q_hat[0], Q[1] - q_hat[1]];
        assert!(close(e_o[0], 0.01) && close(e_o[1], 0.01));
        assert_close2(
            &state.q_hat,
            [
                q_hat[0] + ts * (v_hat[0] + 210.0 * e_o[0]),
                q_hat[1] + ts * (v_hat[1] + 210.0 * e_o[1]),
            ],
        );
        assert_close2(
            &state.v_hat,
            [
                v_hat[0] + ts * 200.0 * e_o[0],
                v_hat[1] + ts * 200.0 * e_o[1],
            ],
        );
        // Literal values (Python, double precision) guard against a shared mistake above.
        assert_close2(&state.q_hat, [0.290222, -0.209745]);
        assert_close2(&state.v_hat, [0.1202, 0.4502]);
    }
}

/// The first sample starts the observer at the measurement: `q̂ = q`, `v̂ = 0`; with `e_o = 0`
/// the update leaves `q̂ = q`, `v̂ = 0`.
#[test]
fn humaloja2021_first_sample_starts_the_observer() {
    let vdc = Humaloja2021::new(
        &TwoLink::cdc2024(),
        Humaloja2021Gains::DEFAULT,
        Humaloja2021Options::default(),
    )
    .unwrap();
    let mut state = vdc.init_state();
    assert!(!state.started);
    let x = input(1e-4, &Q, &QD);
    let mut sig = [f64::NAN; 4];
    vdc.signals(&state, &x, &mut sig);
    assert_eq!(sig, [Q[0], Q[1], 0.0, 0.0]);
    let mut tc = [0.0; 2];
    vdc.step(&mut state, &x, &mut tc);
    assert_close2(&tc, vdc_by_hand(Q, [0.0; 2], Q_D, QD_D, QDD_D, true, 0.1));
    assert_eq!(
        state,
        Humaloja2021State {
            q_hat: Q,
            v_hat: [0.0; 2],
            started: true
        }
    );
}

/// Virtual power flow adds up: with exact estimates (`q̂ = q`, `v̂ = q̇`), `x_d = q`, `ẋ_d = q̇`
/// and `Im = 0`, VDC's torque is the arm's inverse dynamics `M q̈_d + C q̇ + G` (physical
/// gravity), for both presets; the first-specified gravity vector (I20) is short on joint 1 by
/// `m2 l1 g sin q2 sin(q1 + q2)`.
#[test]
fn humaloja2021_is_inverse_dynamics_with_exact_estimates() {
    let q = [0.7, -1.3];
    let qd = [-0.4, 0.9];
    let qdd = [2.0, -1.5];
    for arm in [TwoLink::cdc2024(), TwoLink::humaloja2021()] {
        for gravity in [VdcGravity::Physical, VdcGravity::ZeroX] {
            let vdc = Humaloja2021::new(
                &arm,
                Humaloja2021Gains::DEFAULT,
                Humaloja2021Options { im: 0.0, gravity },
            )
            .unwrap();
            let mut state = Humaloja2021State {
                q_hat: q,
                v_hat: qd,
                started: true,
            };
            let x = common::input(1e-4, &q, &qd, &q, &qd, &qdd);
            let mut tc = [0.0; 2];
            vdc.step(&mut state, &x, &mut tc);
            let mut tau = [0.0; 2];
            arm.inverse_dynamics(&mut arm.workspace(), &q, &qd, &qdd, &mut tau);
            if gravity == VdcGravity::ZeroX {
                tau[0] -= arm.masses()[1]
                    * arm.lengths()[0]
                    * arm.gravity()
                    * q[1].sin()
                    * (q[0] + q[1]).sin();
            }
            assert!(
                (tc[0] - tau[0]).abs() < 1e-12 && (tc[1] - tau[1]).abs() < 1e-12,
                "{gravity:?}: {tc:?} vs {tau:?}"
            );
        }
    }
}

/// VDC exists only for the two-link arm: generic code finds it behind `M: Manipulator`.
#[test]
fn humaloja2021_arm_of_a_generic_robot() {
    use sbfc::dynamics::{ChainOptions, SerialChain};
    let arm = TwoLink::humaloja2021();
    assert_eq!(Humaloja2021::arm_of(&arm), Some(&arm));
    let text = include_str!("../../../fixtures/urdf/two_link.urdf");
    let chain = SerialChain::from_urdf_str(text, &ChainOptions::default()).unwrap();
    assert!(Humaloja2021::arm_of(&chain).is_none());
}

/// `check_period`: the forward-Euler observer's Jury conditions.
#[test]
fn humaloja2021_check_period() {
    let make = |l1: f64, l2: f64| {
        Humaloja2021::new(
            &TwoLink::cdc2024(),
            Humaloja2021Gains {
                l1,
                l2,
                ..Humaloja2021Gains::DEFAULT
            },
            Humaloja2021Options::default(),
        )
        .unwrap()
    };
    assert!(make(210.0, 200.0).check_period(1e-4).is_ok());
    assert!(make(210.0, 200.0).check_period(1e-3).is_ok());
    // Ts L1 = 2.1 > 2 − Ts² L2.
    assert!(make(210.0, 200.0).check_period(1e-2).is_err());
    // Ts L2 = L1: |det| = 1.
    let err = make(0.1, 1000.0).check_period(1e-4).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Invalid {
                field: "Ts L2 / L1",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(make(0.2, 1000.0).check_period(1e-4).is_ok());
}

// ---------------------------------------------------------------- Tunable and validation

fn round_trip<C: Tunable + PartialEq + std::fmt::Debug>(c: &C, names: &[&str]) {
    assert_eq!(c.gain_names(), names);
    assert_eq!(c.gain_vector().len(), names.len());
    assert_eq!(&c.with_gain_vector(&c.gain_vector()).unwrap(), c);
    assert!(matches!(
        c.with_gain_vector(&[1.0]),
        Err(Error::Size { got: 1, .. })
    ));
    for i in 0..names.len() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut x = c.gain_vector();
            x[i] = bad;
            let err = c.with_gain_vector(&x).unwrap_err();
            assert!(
                matches!(err, Error::Invalid { field, .. } if field == names[i]),
                "{}: {err:?}",
                names[i]
            );
        }
    }
}

#[test]
fn tunable_round_trips_and_rejects_invalid_gains() {
    let arm = TwoLink::cdc2024();
    let Baselines {
        computed_torque: ct,
        pd_gravity: pd,
        su2020: su,
        ..
    } = Baselines::defaults(&arm);
    round_trip(&ct, &["kp", "kd"]);
    let other = ct.with_gain_vector(&[9.0, 3.0]).unwrap();
    assert_eq!(other.gains(), &ComputedTorqueGains { kp: 9.0, kd: 3.0 });
    round_trip(&pd, &["kp", "kd"]);
    round_trip(&su, &["k1", "k2", "alpha2", "k", "eta", "phi"]);
    // 0 < α2 < 1.
    for bad in [1.0, 1.5] {
        let mut x = su.gain_vector();
        x[2] = bad;
        assert!(matches!(
            su.with_gain_vector(&x),
            Err(Error::Invalid {
                field: "alpha2",
                ..
            })
        ));
    }

    let options = Humaloja2021Options {
        im: 0.2,
        gravity: VdcGravity::ZeroX,
    };
    let vdc = Humaloja2021::new(&arm, Humaloja2021Gains::DEFAULT, options).unwrap();
    round_trip(&vdc, &["lambda", "k_l", "k_j", "l1", "l2"]);
    // The fixed settings survive a gain change.
    let tuned = vdc.with_gain_vector(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    assert_eq!(tuned.options(), &options);
    assert_eq!(tuned.gains().to_array(), [1.0, 2.0, 3.0, 4.0, 5.0]);
    assert!(
        Humaloja2021::new(
            &arm,
            Humaloja2021Gains::DEFAULT,
            Humaloja2021Options {
                im: -0.1,
                ..options
            }
        )
        .is_err()
    );
    // A massless second link cannot even be built: its mass matrix is singular.
    assert!(TwoLink::new([1.0, 0.0], [1.0, 0.8], [1.0, 0.8], [0.0; 2], 9.81).is_err());
    // VDC needs each link's mass away from its joint (lc > 0).
    let at_joint = TwoLink::new([1.0, 1.0], [1.0, 0.8], [0.0, 0.8], [0.1; 2], 9.81).unwrap();
    assert!(Humaloja2021::new(&at_joint, Humaloja2021Gains::DEFAULT, options).is_err());
}

/// The defaults and bounds of docs/baselines.md, and every default lies inside its bounds.
#[test]
fn defaults_and_bounds() {
    assert_eq!(
        Su2020Gains::DEFAULT.to_array(),
        [25.0, 10.0, 0.7, 20.0, 2.0, 0.05]
    );
    assert_eq!(
        Humaloja2021Gains::SLOW_OBSERVER.to_array(),
        [10.0, 100.0, 10.0, 210.0, 200.0]
    );
    assert!(
        Humaloja2021Gains::NARROW_BOUNDS
            .iter()
            .all(|&(_, lo, hi)| (lo, hi) == (0.1, 1000.0))
    );
    // The default observer: a double pole at −300 rad/s (L1 = 2ω, L2 = ω²).
    assert_eq!(
        Humaloja2021Gains::DEFAULT.to_array(),
        [10.0, 100.0, 10.0, 600.0, 90_000.0]
    );
    assert_eq!(
        Humaloja2021Gains::BOUNDS[..3],
        Humaloja2021Gains::NARROW_BOUNDS[..3]
    );
    assert_eq!(Su2020Gains::BOUNDS[2], ("alpha2", 0.1, 0.95));
    assert_eq!(Su2020Gains::BOUNDS[5], ("phi", 1e-3, 1.0));
    fn inside<G: Gains>(gains: G, bounds: &[(&str, f64, f64)]) {
        let (names, x) = (G::NAMES, gains.to_vec());
        assert_eq!(names.len(), bounds.len());
        for ((name, (b, lo, hi)), v) in names.iter().zip(bounds).zip(&x) {
            assert_eq!(name, b);
            assert!(lo <= v && v <= hi && *lo > 0.0, "{name} = {v}");
        }
    }
    inside(ComputedTorqueGains::DEFAULT, &ComputedTorqueGains::BOUNDS);
    inside(PdGravityGains::DEFAULT, &PdGravityGains::BOUNDS);
    inside(Su2020Gains::DEFAULT, &Su2020Gains::BOUNDS);
    inside(Humaloja2021Gains::DEFAULT, &Humaloja2021Gains::BOUNDS);
    inside(
        Humaloja2021Gains::SLOW_OBSERVER,
        &Humaloja2021Gains::NARROW_BOUNDS,
    );
}

// ---------------------------------------------------------------- closed loops

fn metrics<C: Controller>(
    plant: &Plant<TwoLink>,
    task: &Task,
    c: &C,
    phases: &[(&str, f64, f64)],
) -> Vec<PhaseMetrics> {
    let mut rec = Recorder::new(2, task.dt, task.steps() as usize, c.signal_info());
    let out = Simulator::new(plant, task)
        .unwrap()
        .run(c, &mut rec)
        .unwrap();
    assert_eq!(out, Outcome::Completed { k: task.steps() });
    phases
        .iter()
        .map(|&(name, start, end)| {
            rec.phase(&phase(name, start, end), Band::default(), CostKind::Rms)
                .unwrap()
        })
        .collect()
}

/// Every baseline tracks a slow reference (ω = 0.2 rad/s, amplitude 0.2 rad) on the healthy
/// cdc2024 arm with ±80 N·m limits, no disturbance, starting on the reference: the largest
/// ‖e1‖∞ over [3 s, 4 s) is below its bound. Computed torque and su2020 have the exact model
/// (error ~ sampling only); PD + gravity lags by ~ M ẍ_d / K_p; VDC carries `Im` = 0.1 as a
/// model mismatch and its observer's lag.
fn slow_reference_case() -> (Plant<TwoLink>, Task) {
    let sin = |offset, phase| Sinusoid {
        offset,
        amplitude: 0.2,
        omega: 0.2,
        phase,
    };
    let reference = Reference::new(vec![sin(-0.5, 0.0), sin(0.5, PI / 3.0)]).unwrap();
    let (mut q0, mut qd0, mut qdd0) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    reference.sample(0.0, &mut q0, &mut qd0, &mut qdd0);
    let task = Task {
        reference,
        q0,
        qd0,
        ..task(4.0)
    };
    let plant = Plant {
        disturbance: Disturbance::None,
        ..healthy_cdc2024_plant()
    };
    (plant, task)
}

/// The largest ‖e1‖∞ over [3 s, 4 s) of the slow-reference case, below a bound per baseline
/// and unsaturated.
struct TracksTheSlowReference {
    case: (Plant<TwoLink>, Task),
    checked: Vec<String>,
}

impl ControllerCheck for TracksTheSlowReference {
    fn check<C: Tunable>(&mut self, name: &str, c: &C) {
        let bound = match name {
            "computed_torque" | "su2020" => 1e-6,
            "pd_gravity" => 1e-3,
            "humaloja2021" => 1e-4,
            other => panic!("no bound for {other}"),
        };
        let (plant, task) = &self.case;
        let m = metrics(plant, task, c, &[("last", 3.0, 4.0)]);
        let e = m[0].tracking_error;
        eprintln!("{name}: tracking error {e:.3e} rad (bound {bound:.0e})");
        assert!(e < bound, "{name}: {:?}", m[0]);
        assert!(m[0].peak_torque < 80.0, "{name}: unsaturated");
        self.checked.push(name.into());
    }
}

#[test]
fn baselines_track_a_slow_reference_on_the_healthy_arm() {
    let mut check = TracksTheSlowReference {
        case: slow_reference_case(),
        checked: Vec::new(),
    };
    Baselines::defaults(&check.case.0.robot).each(&mut check);
    assert_eq!(
        check.checked,
        ["computed_torque", "pd_gravity", "su2020", "humaloja2021"]
    );
}

/// Why the default observer gains are faster (docs/baselines.md, I19) (`Humaloja2021Gains::DEFAULT`): with
/// the first-specified L1 = 210, L2 = 200 the kinematic observer lags ≈ 1 s and the same slow-reference
/// case saturates and loses the reference.
#[test]
fn humaloja2021_spec_observer_gains_do_not_track() {
    let (plant, task) = slow_reference_case();
    let vdc = Humaloja2021::new(
        &plant.robot,
        Humaloja2021Gains::SLOW_OBSERVER,
        Humaloja2021Options::default(),
    )
    .unwrap();
    let m = metrics(&plant, &task, &vdc, &[("last", 3.0, 4.0)]);
    assert!(m[0].tracking_error > 0.1, "{:?}", m[0]);
    assert!(m[0].saturated_fraction > 0.5, "{:?}", m[0]);
}

/// The full cdc2024 case (the D4 fault schedule, eq. 3007 disturbance, ω = π/4, q(0) = 0,
/// 30 s) for every baseline with its default gains, SBFC with the paper's gains beside them.
/// Prints Table I's quantities per phase. Slow (≈ 5 × 300 000 steps): run with
/// `cargo test -p sbfc --release --test baselines -- --ignored --nocapture`.
#[test]
#[ignore]
fn cdc2024_full_case_report() {
    let plant = case_study::plant(case_study::FAULT_ONSETS);
    let sbfc = case_study::sbfc(&plant.robot);
    let b = Baselines::defaults(&plant.robot);
    let vdc = b.humaloja2021.as_ref().unwrap();
    let vdc_literal = Humaloja2021::new(
        &plant.robot,
        Humaloja2021Gains::DEFAULT,
        Humaloja2021Options {
            gravity: VdcGravity::ZeroX,
            ..Humaloja2021Options::default()
        },
    )
    .unwrap();
    let phases = [
        ("healthy", 0.0, 10.0),
        ("one_faulty", 10.0, 15.0),
        ("two_faulty", 15.0, 30.0),
    ];
    for omega in [Omega::PiOver4, Omega::OneOver4Pi] {
        let task = case_study::task(omega, 30.0);
        let rows = [
            ("sbfc (paper gains)", metrics(&plant, &task, &sbfc, &phases)),
            ("humaloja2021", metrics(&plant, &task, vdc, &phases)),
            (
                "humaloja2021 (G without x term)",
                metrics(&plant, &task, &vdc_literal, &phases),
            ),
            (
                "su2020 (stand-in)",
                metrics(&plant, &task, &b.su2020, &phases),
            ),
            (
                "computed_torque",
                metrics(&plant, &task, &b.computed_torque, &phases),
            ),
            ("pd_gravity", metrics(&plant, &task, &b.pd_gravity, &phases)),
        ];
        println!(
            "\nomega = {omega:?}: tracking error (rad) / tracking speed (s) / peak |S(T)| / sat. fraction"
        );
        for (name, m) in &rows {
            let cells: Vec<String> = m
                .iter()
                .map(|p| {
                    let speed = p
                        .tracking_speed
                        .map_or("not settled".to_string(), |s| format!("{s:.3}"));
                    format!(
                        "{}: {:.2e} / {} / {:.1} / {:.3}",
                        p.name, p.tracking_error, speed, p.peak_torque, p.saturated_fraction
                    )
                })
                .collect();
            println!("{name:32} {}", cells.join(" | "));
        }
    }
}

/// The episodic tuner's problem accepts every baseline (`Tunable` + its `BOUNDS`): the default
/// gains cost a finite `J` on a short healthy cdc2024 episode, rejected gains cost `+∞`, and
/// so does a VDC observer that is unstable at the control period (`check_period`).
#[test]
fn baselines_plug_into_the_episodic_tuner() {
    use sbfc::autotune::Episode;
    use sbfc::tune::Problem;
    let plant = healthy_cdc2024_plant();
    let task = task(2.0);
    fn check<C: Tunable>(plant: &Plant<TwoLink>, task: &Task, c: &C, bad: &[f64]) {
        let bounds = C::Gains::default_bounds();
        let problem = Episode::new(plant, task, c, bounds, CostKind::Rms, (1.0, 2.0));
        let j = problem.cost(&c.gain_vector());
        assert!(j.is_finite() && j < 0.1, "{:?}: J = {j}", c.gain_names());
        assert_eq!(problem.cost(bad), f64::INFINITY);
    }
    let b = Baselines::defaults(&plant.robot);
    check(&plant, &task, &b.computed_torque, &[0.0, 1.0]);
    check(&plant, &task, &b.pd_gravity, &[1.0, -1.0]);
    let alpha2_is_one = [25.0, 10.0, 1.0, 20.0, 2.0, 0.05];
    check(&plant, &task, &b.su2020, &alpha2_is_one);
    // Ts L2 = 1000 > L1 = 100: the Euler observer is unstable at 10 kHz.
    let vdc = b.humaloja2021.as_ref().unwrap();
    check(&plant, &task, vdc, &[10.0, 100.0, 10.0, 100.0, 1e7]);
}
