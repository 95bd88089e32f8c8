//! The closed-form two-link dynamics (docs/model.md, eq. 1) against an independent derivation.
//!
//! The reference here is a Lagrangian model written from scratch in this file: forward
//! kinematics of each link's centre of mass, its translational velocity `J_v,i q̇` (Jacobian
//! written from the kinematics, not from the library's `M`), the angular velocity of each link,
//! `T = ½ Σ (m_i ‖v_i‖² + I_i ω_i²)` and `V = Σ m_i g y_i`. From these, `M`, `G` and the
//! Coriolis/centrifugal terms are obtained by finite differences and the Euler–Lagrange
//! equations `τ = d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q`.

use proptest::prelude::*;
use sbfc::dynamics::{Manipulator, TwoLink, max_eigenvalue};
use std::f64::consts::PI;

/// An arm whose every term of the two-link formulas (docs/model.md) is non-zero and distinct (distributed masses,
/// `lc ≠ l`, `I ≠ 0`, `m1 ≠ m2`), so that a swapped or missing term cannot cancel out.
fn general_arm() -> TwoLink {
    TwoLink::new([1.7, 0.9], [1.1, 0.7], [0.45, 0.3], [0.12, 0.05], 9.81).unwrap()
}

fn arms() -> Vec<TwoLink> {
    vec![general_arm(), TwoLink::cdc2024(), TwoLink::humaloja2021()]
}

/// Independent model: kinetic energy from forward kinematics (planar, vertical plane).
fn kinetic(a: &TwoLink, q: [f64; 2], qd: [f64; 2]) -> f64 {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    // Centre of mass 1 at lc1 (c1, s1): velocity lc1 q̇1 (−s1, c1).
    let v1 = [-a.com()[0] * s1 * qd[0], a.com()[0] * c1 * qd[0]];
    // Centre of mass 2 at l1 (c1, s1) + lc2 (c12, s12).
    let w2 = qd[0] + qd[1];
    let v2 = [
        -a.lengths()[0] * s1 * qd[0] - a.com()[1] * s12 * w2,
        a.lengths()[0] * c1 * qd[0] + a.com()[1] * c12 * w2,
    ];
    let sq = |v: [f64; 2]| v[0] * v[0] + v[1] * v[1];
    0.5 * (a.masses()[0] * sq(v1) + a.masses()[1] * sq(v2))
        + 0.5 * (a.inertias()[0] * qd[0] * qd[0] + a.inertias()[1] * w2 * w2)
}

/// Independent model: potential energy `Σ m_i g y_i`.
fn potential(a: &TwoLink, q: [f64; 2]) -> f64 {
    let y1 = a.com()[0] * q[0].sin();
    let y2 = a.lengths()[0] * q[0].sin() + a.com()[1] * (q[0] + q[1]).sin();
    a.gravity() * (a.masses()[0] * y1 + a.masses()[1] * y2)
}

/// `M_ij = ∂²T/∂q̇_i∂q̇_j`. `T` is exactly quadratic in `q̇`, so the second difference with unit
/// steps has no truncation error: `M_ii = 2 T(e_i)`, `M_ij = T(e_i + e_j) − T(e_i) − T(e_j)`.
fn mass_from_energy(a: &TwoLink, q: [f64; 2]) -> [[f64; 2]; 2] {
    let t = |qd| kinetic(a, q, qd);
    let (t1, t2, t12) = (t([1.0, 0.0]), t([0.0, 1.0]), t([1.0, 1.0]));
    let m12 = t12 - t1 - t2;
    [[2.0 * t1, m12], [m12, 2.0 * t2]]
}

/// `G = ∂V/∂q` by central differences (step 1e-5: truncation ~1e-10, rounding ~1e-11).
fn gravity_from_energy(a: &TwoLink, q: [f64; 2]) -> [f64; 2] {
    let h = 1e-5;
    let dv = |i: usize| {
        let (mut qp, mut qm) = (q, q);
        qp[i] += h;
        qm[i] -= h;
        (potential(a, qp) - potential(a, qm)) / (2.0 * h)
    };
    [dv(0), dv(1)]
}

/// `∂T/∂q̇` — exact by a central difference with unit step, `T` being quadratic in `q̇`.
fn momentum(a: &TwoLink, q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
    let p = |i: usize| {
        let (mut vp, mut vm) = (qd, qd);
        vp[i] += 1.0;
        vm[i] -= 1.0;
        (kinetic(a, q, vp) - kinetic(a, q, vm)) / 2.0
    };
    [p(0), p(1)]
}

/// `τ = d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q` along `q(t) = q + q̇ t + ½ q̈ t²` (Euler–Lagrange), with
/// every derivative by central differences.
fn euler_lagrange(a: &TwoLink, q: [f64; 2], qd: [f64; 2], qdd: [f64; 2]) -> [f64; 2] {
    let h = 1e-5;
    let at = |s: f64| {
        let qs = [
            q[0] + qd[0] * s + 0.5 * qdd[0] * s * s,
            q[1] + qd[1] * s + 0.5 * qdd[1] * s * s,
        ];
        let vs = [qd[0] + qdd[0] * s, qd[1] + qdd[1] * s];
        momentum(a, qs, vs)
    };
    let (pp, pm) = (at(h), at(-h));
    let g = gravity_from_energy(a, q);
    let dt_dq = |i: usize| {
        let (mut qp, mut qm) = (q, q);
        qp[i] += h;
        qm[i] -= h;
        (kinetic(a, qp, qd) - kinetic(a, qm, qd)) / (2.0 * h)
    };
    [
        (pp[0] - pm[0]) / (2.0 * h) - dt_dq(0) + g[0],
        (pp[1] - pm[1]) / (2.0 * h) - dt_dq(1) + g[1],
    ]
}

fn close(a: f64, b: f64, tol: f64, scale: f64) -> bool {
    (a - b).abs() <= tol * scale.max(1.0)
}

const ANGLE: std::ops::Range<f64> = -2.0 * PI..2.0 * PI;
const RATE: std::ops::Range<f64> = -5.0..5.0;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// `M(q)` is symmetric positive definite for every q (docs/model.md; needed by eq. 2).
    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q1 in ANGLE, q2 in ANGLE) {
        for arm in arms() {
            let mut m = [0.0; 4];
            arm.mass_matrix(&mut arm.workspace(), &[q1, q2], &mut m);
            prop_assert_eq!(m[1], m[2], "M12 = M21");
            // A symmetric 2 × 2 is positive definite iff M11 > 0 and det > 0.
            prop_assert!(m[0] > 0.0);
            let det = m[0] * m[3] - m[1] * m[2];
            prop_assert!(det > 1e-9 * m[0] * m[3], "det = {det}");
        }
    }

    /// The closed-form `M(q)` equals the Hessian `∂²T/∂q̇²` of the independently derived kinetic
    /// energy (point-mass Jacobians from forward kinematics), and `kinetic_energy = ½ q̇ᵀ M q̇`
    /// matches it too.
    #[test]
    fn mass_matrix_matches_lagrangian(q1 in ANGLE, q2 in ANGLE, v1 in RATE, v2 in RATE) {
        for arm in arms() {
            let mut m = [0.0; 4];
            arm.mass_matrix(&mut arm.workspace(), &[q1, q2], &mut m);
            let r = mass_from_energy(&arm, [q1, q2]);
            for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                prop_assert!(close(m[i + 2 * j], r[i][j], 1e-12, r[0][0]),
                    "M[{i}{j}] = {} vs {}", m[i + 2 * j], r[i][j]);
            }
            let t = arm.kinetic_energy(&mut arm.workspace(), &[q1, q2], &[v1, v2]);
            let t_ref = kinetic(&arm, [q1, q2], [v1, v2]);
            prop_assert!(close(t, t_ref, 1e-12, t_ref.abs()), "T = {t} vs {t_ref}");
        }
    }

    /// `G(q) = ∂V/∂q` (central differences of the independent `V`), and the library's potential
    /// energy equals the independent one up to a constant (compared through differences).
    #[test]
    fn gravity_is_gradient_of_potential(q1 in ANGLE, q2 in ANGLE) {
        for arm in arms() {
            let mut g = [0.0; 2];
            arm.gravity_torque(&mut arm.workspace(), &[q1, q2], &mut g);
            let r = gravity_from_energy(&arm, [q1, q2]);
            for i in 0..2 {
                prop_assert!(close(g[i], r[i], 1e-8, 10.0), "G{} = {} vs {}", i + 1, g[i], r[i]);
            }
            let v = arm.potential_energy(&mut arm.workspace(), &[q1, q2]) - arm.potential_energy(&mut arm.workspace(), &[0.0, 0.0]);
            let v_ref = potential(&arm, [q1, q2]) - potential(&arm, [0.0, 0.0]);
            prop_assert!(close(v, v_ref, 1e-12, 10.0), "V = {v} vs {v_ref}");
        }
    }

    /// `inverse_dynamics(q, q̇, q̈) = M q̈ + C q̇ + G` equals the Euler–Lagrange equations applied
    /// to the independent `T` and `V` — this checks the Coriolis/centrifugal terms `C(q, q̇) q̇`
    /// (with `q̈ = 0`, through `nonlinear_effects`) and all of eq. 1 together.
    #[test]
    fn inverse_dynamics_matches_euler_lagrange(
        q1 in ANGLE, q2 in ANGLE, v1 in RATE, v2 in RATE, a1 in -20.0..20.0, a2 in -20.0..20.0,
    ) {
        for arm in arms() {
            let (q, qd) = ([q1, q2], [v1, v2]);
            let mut tau = [0.0; 2];
            arm.inverse_dynamics(&mut arm.workspace(), &q, &qd, &[a1, a2], &mut tau);
            let r = euler_lagrange(&arm, q, qd, [a1, a2]);
            let mut h = [0.0; 2];
            arm.nonlinear_effects(&mut arm.workspace(), &q, &qd, &mut h);
            let r0 = euler_lagrange(&arm, q, qd, [0.0, 0.0]);
            for i in 0..2 {
                prop_assert!(close(tau[i], r[i], 1e-6, r[i].abs()), "τ{} = {} vs {}", i + 1, tau[i], r[i]);
                prop_assert!(close(h[i], r0[i], 1e-6, r0[i].abs()), "h{} = {} vs {}", i + 1, h[i], r0[i]);
            }
        }
    }

    /// Forward and inverse dynamics are inverse maps: `ID(q, q̇, FD(q, q̇, τ)) = τ` and
    /// `FD(q, q̇, ID(q, q̇, q̈)) = q̈`.
    #[test]
    fn forward_inverts_inverse_dynamics(
        q1 in ANGLE, q2 in ANGLE, v1 in RATE, v2 in RATE, t1 in -100.0..100.0, t2 in -100.0..100.0,
    ) {
        for arm in arms() {
            let (q, qd, tau) = ([q1, q2], [v1, v2], [t1, t2]);
            let mut qdd = [0.0; 2];
            arm.forward_dynamics(&mut arm.workspace(), &q, &qd, &tau, &mut qdd);
            let mut back = [0.0; 2];
            arm.inverse_dynamics(&mut arm.workspace(), &q, &qd, &qdd, &mut back);
            for i in 0..2 {
                prop_assert!(close(back[i], tau[i], 1e-10, 100.0), "τ{} = {} vs {}", i + 1, back[i], tau[i]);
            }
            let mut qdd2 = [0.0; 2];
            arm.forward_dynamics(&mut arm.workspace(), &q, &qd, &back, &mut qdd2);
            let scale = qdd[0].abs().max(qdd[1].abs());
            for i in 0..2 {
                prop_assert!(close(qdd2[i], qdd[i], 1e-9, scale), "q̈{} = {} vs {}", i + 1, qdd2[i], qdd[i]);
            }
        }
    }

    /// The `auto` inertia bound `I_min⁻¹ = max_q λmax(M(q))` (docs/controller.md D8, eq. 2) bounds λmax(M(q))
    /// at every q, so `I_min = 1/I_min⁻¹` is a valid lower bound of `λmin(M⁻¹)`.
    #[test]
    fn inverse_inertia_bound_bounds_every_state(q1 in ANGLE, q2 in ANGLE) {
        for arm in arms() {
            let mut m = [0.0; 4];
            arm.mass_matrix(&mut arm.workspace(), &[q1, q2], &mut m);
            let lmax = max_eigenvalue(2, &m);
            prop_assert!(lmax <= arm.inverse_inertia_bound() * (1.0 + 1e-14));
            prop_assert!((arm.max_mass_eigenvalue(q2.cos()) - lmax).abs() <= 1e-12 * lmax);
        }
    }
}

/// D8 (docs/controller.md): for `cdc2024` the bound is λmax(M) at q2 = 0, `I_min⁻¹ = 4.745124725…`. By hand:
/// M(q2 = 0) = [[4.24, 1.44], [1.44, 0.64]], λmax = 2.44 + sqrt(1.8² + 1.44²).
#[test]
fn cdc2024_inertia_bound_by_hand() {
    let expected = 2.44 + (1.8_f64 * 1.8 + 1.44 * 1.44).sqrt();
    let bound = TwoLink::cdc2024().inverse_inertia_bound();
    assert!((bound - expected).abs() < 1e-12, "{bound} vs {expected}");
    assert!((bound - 4.745124725).abs() < 1e-9, "{bound}");
    // The sampled estimate (trait default) cannot exceed the exact maximum.
    let sampled = sbfc::dynamics::sampled_max_eigenvalue(&TwoLink::cdc2024(), 1000, 0);
    assert!(sampled <= bound * (1.0 + 1e-14) && sampled > 0.99 * bound);
}

/// The presets are those of D2 (docs/model.md) (point masses at the distal ends, massless links).
#[test]
fn presets_match_spec() {
    let c = TwoLink::preset("cdc2024").unwrap();
    assert_eq!(
        (c.masses(), c.lengths(), c.com(), c.inertias(), c.gravity()),
        ([1.0, 1.0], [1.0, 0.8], [1.0, 0.8], [0.0, 0.0], 9.81)
    );
    let h = TwoLink::preset("humaloja2021").unwrap();
    assert_eq!(
        (h.masses(), h.lengths(), h.com(), h.inertias(), h.gravity()),
        ([1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [0.0, 0.0], 9.81)
    );
    assert!(TwoLink::preset("nope").is_none());
    assert_eq!(c.dof(), 2);
    assert_eq!(c.joints().len(), 2);
}

/// The workspace's trigonometric caches and the `_near` variant (used by the simulator's
/// later RK4 stages) change nothing beyond rounding: a reused workspace gives the bits of a
/// fresh one, `forward_dynamics_near` those of `forward_dynamics`, and both agree with the
/// closed form evaluated with std's `sin`/`cos` to 1e-13 relative.
#[test]
fn cached_forward_dynamics_is_pure_and_accurate() {
    let arm = TwoLink::cdc2024();
    let mut ws = arm.workspace();
    let mut worst: f64 = 0.0;
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for k in 0..20_000 {
        // Slow drifts (cache hits), jumps (refills), and far angles (direct path).
        let base = if k % 100 == 0 { 1e7 } else { 20.0 };
        let q = [base * next() + 1e-4 * f64::from(k % 7), 8.0 * next()];
        let (qd, tau) = ([5.0 * next(), 5.0 * next()], [80.0 * next(), 80.0 * next()]);
        let (mut a, mut b, mut c) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        arm.forward_dynamics(&mut ws, &q, &qd, &tau, &mut a);
        arm.forward_dynamics_near(&mut ws, &q, &qd, &tau, &mut b);
        arm.forward_dynamics(&mut arm.workspace(), &q, &qd, &tau, &mut c);
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        assert_eq!(a.map(f64::to_bits), c.map(f64::to_bits));
        // The closed form with std's trigonometry.
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let [m11, m12, m22] = arm.mass_entries(c2);
        let [b1, b2] = arm.bias(s2, c1, c1 * c2 - s1 * s2, qd);
        let (r1, r2) = (tau[0] - b1, tau[1] - b2);
        let det = m11 * m22 - m12 * m12;
        let want = [(m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det];
        for i in 0..2 {
            worst = worst.max((a[i] - want[i]).abs() / want[i].abs().max(1.0));
        }
    }
    assert!(worst <= 1e-13, "worst relative difference {worst:e}");
}
