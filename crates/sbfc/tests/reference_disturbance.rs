//! The desired trajectory (eq. 30007, docs/task.md D12) and the case-study disturbance (eq. 3007).

use sbfc::disturbance::Disturbance;
use sbfc::reference::{Omega, Reference, Sinusoid};
use std::f64::consts::PI;

/// `x_d = [sin(ωt) − 1, sin(ωt + π/3)]` with both readings of ω (π/4 and 1/(4π)), and `ẋ_d`,
/// `ẍ_d` its analytic derivatives (checked against central differences of `x_d` and `ẋ_d`).
#[test]
fn cdc2024_reference_and_derivatives() {
    assert_eq!(Omega::PiOver4.value(), PI / 4.0);
    assert_eq!(Omega::OneOver4Pi.value(), 1.0 / (4.0 * PI));
    for omega in [Omega::PiOver4, Omega::OneOver4Pi, Omega::Value(3.0)] {
        let w = omega.value();
        let r = Reference::cdc2024(omega);
        assert_eq!(r.dof(), 2);
        let at = |t: f64| {
            let (mut a, mut b, mut c) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            r.sample(t, &mut a, &mut b, &mut c);
            (a, b, c)
        };
        for t in [0.0, 0.7, 2.0, 13.3] {
            let (q, qd, qdd) = at(t);
            assert!((q[0] - ((w * t).sin() - 1.0)).abs() < 1e-15);
            assert!((q[1] - (w * t + PI / 3.0).sin()).abs() < 1e-15);
            let h = 1e-5;
            let (qp, qdp, _) = at(t + h);
            let (qm, qdm, _) = at(t - h);
            for i in 0..2 {
                assert!(
                    (qd[i] - (qp[i] - qm[i]) / (2.0 * h)).abs() < 1e-8,
                    "ẋ_d{i} at {t}"
                );
                assert!(
                    (qdd[i] - (qdp[i] - qdm[i]) / (2.0 * h)).abs() < 1e-8,
                    "ẍ_d{i} at {t}"
                );
            }
        }
    }
    // q_d(0) = (−1, sin π/3): the initial error from q(0) = 0 that saturates the actuators.
    let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    Reference::cdc2024(Omega::PiOver4).sample(0.0, &mut q, &mut qd, &mut qdd);
    assert_eq!(q, [-1.0, (PI / 3.0).sin()]);
    // Invalid sinusoids are rejected.
    let s = Sinusoid {
        offset: 0.0,
        amplitude: 1.0,
        omega: -1.0,
        phase: 0.0,
    };
    assert!(Reference::new(vec![s]).is_err());
    assert!(
        Reference::new(vec![Sinusoid {
            omega: 1.0,
            phase: f64::NAN,
            ..s
        }])
        .is_err()
    );
}

/// eq. 3007 at a hand-picked state:
/// `d1 = 0.6 sin(0.8 q̇1 q2) + 3 sin(2t)`, `d2 = −1.6 sin(1.8 q2) + 1.3 sin(0.7 q̇2) − 0.2 q2`.
#[test]
fn cdc2024_disturbance_by_hand() {
    let (t, q, qd) = (0.4, [0.3, -0.5], [1.5, 2.0]);
    let mut d = [0.0; 2];
    Disturbance::Cdc2024.eval(t, &q, &qd, &mut d);
    let d1 = 0.6 * (0.8_f64 * 1.5 * -0.5).sin() + 3.0 * 0.8_f64.sin();
    let d2 = -1.6 * (1.8_f64 * -0.5).sin() + 1.3 * (0.7_f64 * 2.0).sin() + 0.1;
    assert!(
        (d[0] - d1).abs() < 1e-15 && (d[1] - d2).abs() < 1e-15,
        "{d:?}"
    );
    // Literal values (Python) against a shared mistake above.
    assert!((d[0] - 1.8132827886615472_f64).abs() < 1e-14, "{}", d[0]);
    assert_eq!(Disturbance::Cdc2024.dof(), Some(2));
    let mut z = [1.0; 2];
    Disturbance::None.eval(t, &q, &qd, &mut z);
    assert_eq!(z, [0.0; 2]);
    assert_eq!(Disturbance::None.dof(), None);
}

/// The generic friction disturbance: `−b q̇ − c tanh(q̇/0.01) + A sin(Ωt)` per joint.
#[test]
fn friction_disturbance() {
    let f = Disturbance::Friction {
        viscous: vec![0.5, 0.0],
        coulomb: vec![0.2, 1.0],
        amplitude: vec![0.0, 2.0],
        omega: vec![0.0, 3.0],
    };
    let mut d = [0.0; 2];
    f.eval(0.25, &[0.0, 0.0], &[1.0, -1e-3], &mut d);
    assert!((d[0] - (-0.5 - 0.2 * 100.0_f64.tanh())).abs() < 1e-15);
    // −c tanh(q̇/0.01) with c = 1, q̇ = −1e-3, plus A sin(Ωt).
    assert!((d[1] - (-(-0.1_f64).tanh() + 2.0 * 0.75_f64.sin())).abs() < 1e-15);
    assert_eq!(f.dof(), Some(2));
}
