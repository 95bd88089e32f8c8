//! Accuracy of `math::tanh` against correctly rounded values and against std (glibc here).
//!
//! `cargo test -p sbfc --lib tanh -- --nocapture` prints the tables of the module docs.

use super::exp_tests::{Draw, against_fixture, against_std};
use super::tanh;
use super::tanh::{POLYNOMIAL_BELOW, SATURATED_FROM};
use proptest::prelude::*;
use rand::RngExt;

#[test]
fn within_one_ulp_of_the_correctly_rounded_value() {
    against_fixture(
        "tanh",
        include_str!("../../../../fixtures/libm/tanh.txt"),
        tanh,
        f64::tanh,
    );
}

/// glibc's own error reaches 2 ulp (previous test), so the two may be 2 ulp apart.
#[test]
fn within_two_ulp_of_std() {
    let ranges: [Draw; 4] = [
        ("uniform [-1, 1]", |r| r.random_range(-1.0..1.0)),
        ("uniform [-20, 20]", |r| r.random_range(-20.0..20.0)),
        ("log-uniform 2^-30 … 2^5", |r| {
            2f64.powf(r.random_range(-30.0..5.0))
        }),
        ("uniform [0.9, 1.1]", |r| r.random_range(0.9..1.1)),
    ];
    against_std("tanh", tanh, f64::tanh, &ranges, 2);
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
