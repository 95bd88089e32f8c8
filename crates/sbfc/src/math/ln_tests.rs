//! Accuracy of `math::ln` against correctly rounded values and against std (glibc here).
//! `cargo test -p sbfc --lib ln_tests -- --nocapture` prints the figures.

use super::exp_tests::{Draw, against_fixture, against_std};
use super::ln;
use proptest::prelude::*;
use rand::RngExt;

#[test]
fn within_one_ulp_of_the_correctly_rounded_value() {
    against_fixture(
        "ln",
        include_str!("../../../../fixtures/libm/ln.txt"),
        ln,
        f64::ln,
    );
}

/// Both are within 1 ulp of the correctly rounded value, so they may be 2 ulp apart.
#[test]
fn within_two_ulp_of_std() {
    let ranges: [Draw; 3] = [
        ("uniform (0, 1]", |r| 1.0 - r.random::<f64>()),
        ("uniform [0.5, 2]", |r| r.random_range(0.5..2.0)),
        ("log-uniform 2^-1000 … 2^1000", |r| {
            2f64.powf(r.random_range(-1000.0..1000.0))
        }),
    ];
    against_std("ln", ln, f64::ln, &ranges, 2);
}

#[test]
fn special_values() {
    assert_eq!(ln(1.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(ln(0.0), f64::NEG_INFINITY);
    assert_eq!(ln(-0.0), f64::NEG_INFINITY);
    assert!(ln(-1.0).is_nan() && ln(f64::NEG_INFINITY).is_nan() && ln(f64::NAN).is_nan());
    assert_eq!(ln(f64::INFINITY), f64::INFINITY);
    assert_eq!(ln(std::f64::consts::E), 1.0);
    assert_eq!(ln(2.0), std::f64::consts::LN_2);
    assert_eq!(ln(5e-324), (5e-324f64).ln());
    assert_eq!(ln(f64::MAX), f64::MAX.ln());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Increasing and of the sign of `x − 1`.
    #[test]
    fn monotone_and_signed(x in proptest::num::f64::POSITIVE | proptest::num::f64::SUBNORMAL) {
        let (l, next) = (ln(x), ln(x.next_up()));
        prop_assert!(next >= l || x.next_up().is_infinite());
        prop_assert_eq!(l > 0.0, x > 1.0);
        prop_assert_eq!(l < 0.0, x < 1.0);
    }
}
