//! `forward_dynamics` of a `SerialChain` (the AVX2 kernel `aba_avx2.rs` on a CPU with AVX2)
//! has the bits of the portable scalar ABA (`forward_dynamics_portable`, `aba.rs`) for every
//! `q̈` entry: UR5, Panda, a chain with prismatic and continuous joints, a 60-joint chain and
//! mass-scaled copies, over random states with exact and negative zeros, tiny and huge values
//! (docs/performance.md, "URDF chains"). A NaN is compared as a NaN (its sign bit is not
//! specified on either path).

mod common;
#[path = "long_chain/mod.rs"]
mod long_chain;

use common::fixtures;
use sbfc::dynamics::Manipulator;
use sbfc::dynamics::urdf::{ChainOptions, SerialChain};

fn mixed() -> SerialChain {
    let options = ChainOptions {
        gravity: [0.3, -1.0, -9.7],
        locked_joints: vec![("wrist_lock".into(), 0.6)],
    };
    let urdf = include_str!("../../../fixtures/urdf/mixed.urdf");
    SerialChain::from_urdf_str(urdf, &options).expect("mixed chain loads")
}

fn long() -> SerialChain {
    let urdf = long_chain::long_chain_urdf(60);
    SerialChain::from_urdf_str(&urdf, &ChainOptions::default()).expect("long chain loads")
}

/// A 64-bit LCG (Knuth's constants); each draw is one of: uniform in `[-scale, scale)` (most
/// often), `+0`, `−0`, a tiny or subnormal value, or a huge one.
struct Draw(u64);

impl Draw {
    fn next(&mut self, scale: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        match self.0 >> 59 {
            0 => 0.0,
            1 => -0.0,
            2 => u * 1e-310,
            3 => u * 1e-160,
            4 => u * 1e6,
            5 => u * 1e150,
            _ => u * scale,
        }
    }
}

fn same(got: f64, want: f64) -> bool {
    got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan())
}

/// `calls` random states through both paths; returns how many `q̈` entries were finite.
fn check(chain: &SerialChain, seed: u64, calls: usize) -> usize {
    let n = chain.dof();
    let mut ws = chain.workspace();
    let mut scalar_ws = chain.workspace();
    let mut rng = Draw(seed);
    let (mut got, mut want) = (vec![0.0; n], vec![0.0; n]);
    let mut finite = 0;
    for call in 0..calls {
        let q: Vec<f64> = (0..n).map(|_| rng.next(6.0)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.next(8.0)).collect();
        let tau: Vec<f64> = (0..n).map(|_| rng.next(60.0)).collect();
        chain.forward_dynamics(&mut ws, &q, &qd, &tau, &mut got);
        chain.forward_dynamics_portable(&mut scalar_ws, &q, &qd, &tau, &mut want);
        for i in 0..n {
            assert!(
                same(got[i], want[i]),
                "{} call {call} joint {i}: {:e} ({:#x}) vs scalar {:e} ({:#x})\nq {q:?}\nqd {qd:?}\ntau {tau:?}",
                chain.name(),
                got[i],
                got[i].to_bits(),
                want[i],
                want[i].to_bits()
            );
            finite += usize::from(want[i].is_finite());
        }
    }
    finite
}

/// On an x86-64 CPU with AVX2 the comparison is between two different codes.
#[test]
fn avx2_kernel_is_used_where_available() {
    let ws = fixtures::panda().workspace();
    #[cfg(target_arch = "x86_64")]
    assert_eq!(
        ws.forward_dynamics_is_avx2(),
        is_x86_feature_detected!("avx2")
    );
    #[cfg(not(target_arch = "x86_64"))]
    assert!(!ws.forward_dynamics_is_avx2());
}

#[test]
fn avx2_aba_equals_scalar_aba_ur5_panda() {
    for (k, chain) in [fixtures::ur5(), fixtures::panda()].iter().enumerate() {
        let finite = check(chain, 100 + k as u64, 4000);
        // Most states are ordinary: the comparison is not only between NaNs.
        assert!(finite > chain.dof() * 2000, "{finite}");
    }
}

#[test]
fn avx2_aba_equals_scalar_aba_prismatic_and_long_chains() {
    check(&mixed(), 7, 4000);
    check(&long(), 8, 300);
}

#[test]
fn avx2_aba_equals_scalar_aba_mass_scaled() {
    for (k, factor) in [0.5, 1.7, 1e-3, 40.0].into_iter().enumerate() {
        for (m, chain) in [fixtures::ur5(), fixtures::panda(), mixed()]
            .iter()
            .enumerate()
        {
            check(
                &chain.with_mass_scale(factor),
                1000 + 10 * k as u64 + m as u64,
                1000,
            );
        }
    }
}

/// A workspace made for one chain serves a mass-scaled copy of it (the model's constants are
/// read from the chain at every call), and the results do not depend on what the workspace
/// held before.
#[test]
fn avx2_aba_workspace_reuse() {
    let panda = fixtures::panda();
    let heavy = panda.with_mass_scale(3.0);
    let n = panda.dof();
    let mut ws = panda.workspace();
    let mut fresh = panda.workspace();
    let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.7 - 0.3 * i as f64).collect();
    let tau: Vec<f64> = (0..n).map(|i| 5.0 - 1.3 * i as f64).collect();
    let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    panda.forward_dynamics(&mut ws, &q, &qd, &tau, &mut a);
    heavy.forward_dynamics(&mut ws, &q, &qd, &tau, &mut a);
    heavy.forward_dynamics(&mut fresh, &q, &qd, &tau, &mut b);
    heavy.forward_dynamics_portable(&mut fresh, &q, &qd, &tau, &mut c);
    for i in 0..n {
        assert_eq!(a[i].to_bits(), b[i].to_bits());
        assert_eq!(a[i].to_bits(), c[i].to_bits());
    }
}

/// Without gravity, at rest and without torque every `q̈` is a signed zero, and which zero it
/// is depends on every signed zero on the way (a `0 · x` skipped, or a `+0` added where the
/// scalar code adds nothing, would show here).
#[test]
fn avx2_aba_equals_scalar_aba_signed_zeros() {
    let no_gravity = ChainOptions {
        gravity: [0.0, 0.0, 0.0],
        locked_joints: vec![
            ("panda_finger_joint1".into(), 0.0),
            ("panda_finger_joint2".into(), 0.0),
        ],
    };
    let panda = include_str!("../../../fixtures/urdf/panda.urdf");
    let mixed_urdf = include_str!("../../../fixtures/urdf/mixed.urdf");
    let mixed_options = ChainOptions {
        gravity: [0.0, 0.0, 0.0],
        locked_joints: vec![("wrist_lock".into(), 0.6)],
    };
    let chains = [
        SerialChain::from_urdf_str(panda, &no_gravity).expect("Panda loads"),
        SerialChain::from_urdf_str(mixed_urdf, &mixed_options).expect("mixed chain loads"),
    ];
    for (k, chain) in chains.iter().enumerate() {
        let n = chain.dof();
        let (mut ws, mut scalar_ws) = (chain.workspace(), chain.workspace());
        let mut rng = Draw(77 + k as u64);
        let (mut got, mut want) = (vec![0.0; n], vec![0.0; n]);
        let mut negative = 0;
        for call in 0..2000 {
            let q: Vec<f64> = (0..n).map(|_| rng.next(6.0)).collect();
            let zero = |rng: &mut Draw| if rng.next(1.0) < 0.0 { -0.0 } else { 0.0 };
            let qd: Vec<f64> = (0..n).map(|_| zero(&mut rng)).collect();
            let tau: Vec<f64> = (0..n).map(|_| zero(&mut rng)).collect();
            chain.forward_dynamics(&mut ws, &q, &qd, &tau, &mut got);
            chain.forward_dynamics_portable(&mut scalar_ws, &q, &qd, &tau, &mut want);
            for i in 0..n {
                assert_eq!(
                    got[i].to_bits(),
                    want[i].to_bits(),
                    "{} call {call} joint {i}\nq {q:?}\nqd {qd:?}\ntau {tau:?}",
                    chain.name()
                );
                assert_eq!(want[i], 0.0);
                negative += usize::from(want[i].is_sign_negative());
            }
        }
        // Both zeros occur: the comparison sees signs.
        assert!(negative > 0 && negative < 2000 * n, "{negative}");
    }
}
