//! Accuracy of `math::{exp, expm1}` against correctly rounded values and against std (glibc
//! here). `cargo test -p sbfc --lib exp_tests -- --nocapture` prints the tables of the module
//! docs.

use super::exp::{MINUS_ONE_BELOW, OVERFLOW_ABOVE, UNDERFLOW_BELOW};
use super::{exp, expm1};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Distance in ulps between two finite doubles (±0 count as the same point).
pub(super) fn ulps(a: f64, b: f64) -> u64 {
    fn key(v: f64) -> i64 {
        let i = v.to_bits() as i64;
        if i < 0 { i64::MIN - i } else { i }
    }
    key(a).abs_diff(key(b))
}

/// `(x, f(x) correctly rounded)` from `scripts/libm_fixtures.py` (mpmath, 100 digits).
fn fixture(text: &str) -> Vec<(f64, f64)> {
    let hex = |s: &str| f64::from_bits(u64::from_str_radix(s, 16).unwrap());
    text.lines()
        .map(|line| {
            let (x, y) = line.split_once(' ').unwrap();
            (hex(x), hex(y))
        })
        .collect()
}

/// Prints the worst ulps and the share correctly rounded of `ours` and of `std` on the fixture
/// `text`, and checks that `ours` is within 1 ulp everywhere (also for `tanh_tests`).
pub(super) fn against_fixture(name: &str, text: &str, ours: fn(f64) -> f64, std: fn(f64) -> f64) {
    let cases = fixture(text);
    assert!(cases.len() >= 6000);
    let (mut worst, mut worst_x, mut exact, mut std_worst, mut std_exact) = (0, 0.0, 0, 0, 0);
    for &(x, want) in &cases {
        let d = ulps(ours(x), want);
        if d > worst {
            (worst, worst_x) = (d, x);
        }
        exact += usize::from(d == 0);
        let ds = ulps(std(x), want);
        std_worst = std_worst.max(ds);
        std_exact += usize::from(ds == 0);
    }
    let pct = |k: usize| 100.0 * k as f64 / cases.len() as f64;
    println!(
        "{name} vs correctly rounded, n = {}: sbfc max {worst} ulp (at {worst_x:e}), {:.2} % \
         exact; std max {std_worst} ulp, {:.2} % exact",
        cases.len(),
        pct(exact),
        pct(std_exact)
    );
    assert!(worst <= 1, "{name}: {worst} ulp at x = {worst_x:e}");
}

#[test]
fn exp_within_one_ulp_of_the_correctly_rounded_value() {
    against_fixture(
        "exp",
        include_str!("../../../../fixtures/libm/exp.txt"),
        exp,
        f64::exp,
    );
}

#[test]
fn expm1_within_one_ulp_of_the_correctly_rounded_value() {
    against_fixture(
        "expm1",
        include_str!("../../../../fixtures/libm/expm1.txt"),
        expm1,
        f64::exp_m1,
    );
}

/// A named distribution of arguments.
pub(super) type Draw = (&'static str, fn(&mut ChaCha8Rng) -> f64);

/// 250 000 arguments from each of `ranges` (seeded): prints the largest distance of `ours`
/// from `std` and the share of identical results, and checks the distance is at most `max`.
pub(super) fn against_std(
    name: &str,
    ours: fn(f64) -> f64,
    std: fn(f64) -> f64,
    ranges: &[Draw],
    max: u64,
) {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for (range, draw) in ranges {
        let n = 250_000;
        let (mut worst, mut same) = (0, 0);
        for _ in 0..n {
            let x = draw(&mut rng);
            let d = ulps(ours(x), std(x));
            assert!(d <= max, "{name}({x:e}): {d} ulp from std");
            worst = worst.max(d);
            same += u64::from(d == 0);
        }
        let pct = 100.0 * same as f64 / n as f64;
        println!("{name} {range:<26} n = {n}: max {worst} ulp from std, {pct:.2} % identical");
    }
}

/// glibc's `exp` is almost always correctly rounded, so ours is within 1 ulp of it; both
/// `expm1`s reach 1 ulp of error, so they may be 2 ulp apart.
#[test]
fn close_to_std() {
    let ranges: [Draw; 4] = [
        ("uniform [-1, 1]", |r| r.random_range(-1.0..1.0)),
        ("uniform [-50, 10]", |r| r.random_range(-50.0..10.0)),
        ("uniform [-745, 709.7]", |r| r.random_range(-745.0..709.7)),
        ("log-uniform ±2^-40 … 2^3", |r| {
            2f64.powf(r.random_range(-40.0..3.0)) * if r.random() { 1.0 } else { -1.0 }
        }),
    ];
    against_std("exp", exp, f64::exp, &ranges, 1);
    against_std("expm1", expm1, f64::exp_m1, &ranges, 2);
}

#[test]
fn special_values() {
    assert_eq!(exp(0.0), 1.0);
    assert_eq!(exp(-0.0), 1.0);
    assert_eq!(expm1(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(expm1(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    assert_eq!(expm1(f64::INFINITY), f64::INFINITY);
    assert_eq!(expm1(f64::NEG_INFINITY), -1.0);
    assert!(exp(f64::NAN).is_nan() && expm1(f64::NAN).is_nan());
    assert_eq!(exp(OVERFLOW_ABOVE.next_up()), f64::INFINITY);
    assert!(exp(OVERFLOW_ABOVE).is_finite() && expm1(OVERFLOW_ABOVE).is_finite());
    assert_eq!(exp(UNDERFLOW_BELOW.next_down()), 0.0);
    assert!(exp(-740.0) > 0.0 && exp(-740.0) < f64::MIN_POSITIVE);
    for x in [MINUS_ONE_BELOW, -40.5, -700.0, -1e300] {
        assert_eq!(expm1(x), -1.0, "x = {x}");
    }
    for x in [5e-324, 1e-300, 1e-20, -1e-20, 2f64.powi(-54)] {
        assert_eq!(expm1(x), x, "tiny x = {x:e}");
    }
    assert_eq!(exp(1.0), std::f64::consts::E);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// `exp` is positive and `expm1` above −1, both of the sign-consistent order of `x`:
    /// `exp(x) ≥ 1` and `expm1(x) ≥ 0` exactly when `x ≥ 0`.
    #[test]
    fn bounds_and_signs(x in -800.0f64..720.0) {
        let (e, m) = (exp(x), expm1(x));
        prop_assert!(e >= 0.0 && m >= -1.0);
        prop_assert_eq!(e >= 1.0, x >= 0.0);
        prop_assert_eq!(m >= 0.0, x >= 0.0);
    }
}
