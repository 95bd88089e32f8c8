//! `LaneDynamics for SerialChain` through the public API: lane `j` of
//! `forward_dynamics_lanes` has the bits of the scalar `forward_dynamics` (`FIRST`) and
//! `forward_dynamics_near` (later RK4 stages) for lane `j`'s state, for UR5 and Panda, on
//! 1, 2, 4 and 8 lanes, whatever the other lanes hold (docs/performance.md, "URDF chains").

mod common;

use common::fixtures;
use sbfc::dynamics::urdf::SerialChain;
use sbfc::dynamics::{LaneDynamics, Lanes, Manipulator};

fn robots() -> Vec<SerialChain> {
    vec![fixtures::ur5(), fixtures::panda()]
}

/// Uniform in `[-scale, scale)` from a 64-bit LCG (Knuth's constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, scale: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
    }
}

#[inline(always)]
fn check<const L: usize, const FIRST: bool>(robot: &SerialChain, seed: u64) {
    let n = robot.dof();
    let mut rng = Lcg(seed);
    let mut ws = robot.lane_workspace::<L>();
    let mut scalar = robot.workspace();
    for _ in 0..25 {
        let mut draw = |scale: f64| -> Vec<Lanes<L>> {
            (0..n)
                .map(|_| Lanes::from_fn(|_| rng.next(scale)))
                .collect()
        };
        let (q, qd, tau) = (draw(4.0), draw(6.0), draw(50.0));
        let mut qdd = vec![Lanes::<L>::default(); n];
        robot.forward_dynamics_lanes::<L, FIRST>(&mut ws, &q, &qd, &tau, &mut qdd);
        for j in 0..L {
            let lane = |v: &[Lanes<L>]| -> Vec<f64> { v.iter().map(|x| x.lane(j)).collect() };
            let mut want = vec![0.0; n];
            if FIRST {
                robot.forward_dynamics(&mut scalar, &lane(&q), &lane(&qd), &lane(&tau), &mut want);
            } else {
                robot.forward_dynamics_near(
                    &mut scalar,
                    &lane(&q),
                    &lane(&qd),
                    &lane(&tau),
                    &mut want,
                );
            }
            for i in 0..n {
                assert_eq!(
                    qdd[i].lane(j).to_bits(),
                    want[i].to_bits(),
                    "{}, L = {L}, lane {j}, joint {i}",
                    robot.name()
                );
            }
        }
    }
}

#[test]
fn every_lane_has_the_scalar_bits() {
    for (k, robot) in robots().iter().enumerate() {
        let s = 100 * k as u64;
        check::<1, true>(robot, s);
        check::<2, true>(robot, s + 1);
        check::<4, true>(robot, s + 2);
        check::<8, true>(robot, s + 3);
        check::<1, false>(robot, s + 4);
        check::<2, false>(robot, s + 5);
        check::<4, false>(robot, s + 6);
        check::<8, false>(robot, s + 7);
    }
}

/// The same with the kernel compiled for AVX2 and AVX-512 (where the CPU has them), as the
/// batched simulator compiles it: wider registers, the same bits.
#[cfg(target_arch = "x86_64")]
#[test]
fn every_lane_has_the_scalar_bits_with_avx() {
    #[target_feature(enable = "avx2")]
    fn avx2(robot: &SerialChain) {
        check::<4, true>(robot, 7);
        check::<8, false>(robot, 8);
    }
    #[target_feature(enable = "avx512f")]
    fn avx512(robot: &SerialChain) {
        check::<8, true>(robot, 9);
        check::<4, false>(robot, 10);
    }
    for robot in robots() {
        if is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            unsafe { avx2(&robot) }
        }
        if is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F.
            unsafe { avx512(&robot) }
        }
    }
}

/// A diverged lane (NaN or overflowing state) beside finite ones: the finite lanes keep their
/// bits; where the scalar result is NaN the lane's is NaN too, though not always the same NaN
/// (which operand's NaN an IEEE operation passes on is the compiler's choice, and it orders
/// the operands of `a + b` or `a · b` as it likes on either path: the sign bit differs).
#[test]
fn a_diverged_lane_is_nan_where_the_scalar_is_and_leaves_the_others_alone() {
    for robot in robots() {
        let n = robot.dof();
        let mut ws = robot.lane_workspace::<4>();
        let mut scalar = robot.workspace();
        let q: Vec<Lanes<4>> = (0..n)
            .map(|i| Lanes([0.3 * i as f64, f64::NAN, 1e300, 0.1]))
            .collect();
        let qd: Vec<Lanes<4>> = (0..n)
            .map(|i| Lanes([0.5, 0.2, 1e300, if i == 2 { f64::INFINITY } else { 1.0 }]))
            .collect();
        let tau: Vec<Lanes<4>> = (0..n).map(|_| Lanes([1.0, 2.0, -3.0, 4.0])).collect();
        let mut qdd = vec![Lanes::<4>::default(); n];
        robot.forward_dynamics_lanes::<4, true>(&mut ws, &q, &qd, &tau, &mut qdd);
        for j in 0..4 {
            let lane = |v: &[Lanes<4>]| -> Vec<f64> { v.iter().map(|x| x.lane(j)).collect() };
            let mut want = vec![0.0; n];
            robot.forward_dynamics(&mut scalar, &lane(&q), &lane(&qd), &lane(&tau), &mut want);
            for i in 0..n {
                let got = qdd[i].lane(j);
                assert!(
                    got.to_bits() == want[i].to_bits() || (got.is_nan() && want[i].is_nan()),
                    "{}, lane {j}, joint {i}: {got} vs {}",
                    robot.name(),
                    want[i]
                );
                if j == 0 {
                    assert!(got.is_finite());
                }
            }
        }
    }
}
