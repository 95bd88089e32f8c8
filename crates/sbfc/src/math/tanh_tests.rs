//! Accuracy of `math::tanh` against correctly rounded values and against std (glibc here).
//!
//! `cargo test -p sbfc --lib tanh -- --nocapture` prints the tables of the module docs.

use super::tanh;
use super::tanh::{POLYNOMIAL_BELOW, SATURATED_FROM};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Distance in ulps between two finite doubles (±0 count as the same point).
fn ulps(a: f64, b: f64) -> u64 {
    fn key(v: f64) -> i64 {
        let i = v.to_bits() as i64;
        if i < 0 { i64::MIN - i } else { i }
    }
    key(a).abs_diff(key(b))
}

/// `(x, tanh x correctly rounded)` from `scripts/libm_fixtures.py` (mpmath, 100 digits).
fn fixture() -> Vec<(f64, f64)> {
    let hex = |s: &str| f64::from_bits(u64::from_str_radix(s, 16).unwrap());
    include_str!("../../../../fixtures/libm/tanh.txt")
        .lines()
        .map(|line| {
            let (x, t) = line.split_once(' ').unwrap();
            (hex(x), hex(t))
        })
        .collect()
}

#[test]
fn within_one_ulp_of_the_correctly_rounded_value() {
    let cases = fixture();
    assert_eq!(cases.len(), 6000);
    let (mut worst, mut worst_x, mut exact, mut std_exact, mut std_worst) = (0, 0.0, 0, 0, 0);
    for &(x, expected) in &cases {
        let d = ulps(tanh(x), expected);
        if d > worst {
            (worst, worst_x) = (d, x);
        }
        exact += usize::from(d == 0);
        let ds = ulps(x.tanh(), expected);
        std_exact += usize::from(ds == 0);
        std_worst = std_worst.max(ds);
    }
    let pct = |k: usize| 100.0 * k as f64 / cases.len() as f64;
    println!(
        "vs correctly rounded, n = {}: sbfc max {worst} ulp (at {worst_x:e}), {:.2} % exact; \
         std max {std_worst} ulp, {:.2} % exact",
        cases.len(),
        pct(exact),
        pct(std_exact)
    );
    assert!(worst <= 1, "{worst} ulp at x = {worst_x:e}");
}

/// glibc's own error reaches 2 ulp (previous test), so the two may be 2 ulp apart.
#[test]
fn within_two_ulp_of_std() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    type Draw = fn(&mut ChaCha8Rng) -> f64;
    let ranges: [(&str, Draw); 4] = [
        ("uniform [-1, 1]", |r| r.random_range(-1.0..1.0)),
        ("uniform [-20, 20]", |r| r.random_range(-20.0..20.0)),
        ("log-uniform 2^-30 … 2^5", |r| {
            2f64.powf(r.random_range(-30.0..5.0))
        }),
        ("uniform [0.9, 1.1]", |r| r.random_range(0.9..1.1)),
    ];
    for (name, draw) in ranges {
        let n = 250_000;
        let (mut worst, mut exact) = (0, 0);
        for _ in 0..n {
            let x = draw(&mut rng);
            let d = ulps(tanh(x), x.tanh());
            assert!(d <= 2, "{d} ulp from std at x = {x:e}");
            worst = worst.max(d);
            exact += u64::from(d == 0);
        }
        println!(
            "{name:<26} n = {n}: max {worst} ulp from std, {:.2} % identical",
            100.0 * exact as f64 / n as f64
        );
    }
}

#[test]
fn special_values() {
    assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(tanh(f64::INFINITY), 1.0);
    assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
    assert!(tanh(f64::NAN).is_nan());
    for x in [f64::MIN_POSITIVE, 5e-324, 1e-300, 1e-20, 2f64.powi(-27)] {
        assert_eq!(tanh(x), x, "tiny x = {x:e}");
        assert_eq!(tanh(-x), -x, "tiny x = {x:e}");
    }
    for x in [SATURATED_FROM, 19.5, 22.0, 1e3, f64::MAX] {
        assert_eq!(tanh(x), 1.0, "x = {x}");
        assert_eq!(tanh(-x), -1.0, "x = {x}");
    }
}

/// Across each branch point, the 2000 doubles on either side are non-decreasing.
#[test]
fn monotone_across_the_branch_points() {
    for point in [POLYNOMIAL_BELOW, SATURATED_FROM] {
        let mut x = point;
        for _ in 0..2000 {
            x = x.next_down();
        }
        let mut last = tanh(x);
        for _ in 0..4000 {
            x = x.next_up();
            let t = tanh(x);
            assert!(
                t >= last,
                "tanh decreases at x = {x:e} (branch point {point})"
            );
            last = t;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Odd, bounded by 1, and of the sign of its argument.
    #[test]
    fn odd_and_bounded(x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL) {
        let t = tanh(x);
        prop_assert_eq!(tanh(-x).to_bits(), (-t).to_bits());
        prop_assert!(t.abs() <= 1.0);
        prop_assert_eq!(t.is_sign_negative(), x.is_sign_negative());
    }
}
