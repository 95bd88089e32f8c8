//! Unit tests of the trigonometric kernels: constants, reduction, special values, kernels,
//! the SSE2 path against the portable one.

use super::*;

/// Distance in ulps between two finite doubles (±0 are the same point).
fn ulps(a: f64, b: f64) -> u64 {
    fn key(v: f64) -> i64 {
        let i = v.to_bits() as i64;
        if i < 0 { i64::MIN - i } else { i }
    }
    key(a).abs_diff(key(b))
}

#[test]
fn constants_split_pi_over_2() {
    // The parts are ordered, disjoint in magnitude and add up to π/2 at f64 precision.
    assert_eq!(PIO2_1 + PIO2_1T, std::f64::consts::FRAC_PI_2);
    assert_eq!(PIO2_1 + (PIO2_2 + PIO2_2T), std::f64::consts::FRAC_PI_2);
    const { assert!(PIO2_1T > PIO2_2 && PIO2_2 > PIO2_2T && PIO2_2T > PIO2_3) };
    // 33-bit parts: at most 33 significant bits, so n·Pk is exact for |n| ≤ 2^20.
    for p in [PIO2_1, PIO2_2, PIO2_3] {
        assert!(p.to_bits().trailing_zeros() >= 52 - 32, "{p:e}");
    }
    assert_eq!(INV_PIO2, std::f64::consts::FRAC_2_PI);
    assert_eq!(FAST_PATH_LIMIT, std::f64::consts::FRAC_PI_2 * 1048576.0);
}

#[test]
fn reduction_quadrant_and_small_remainder() {
    for k in [
        -1_048_576i32,
        -12345,
        -3,
        -2,
        -1,
        0,
        1,
        2,
        3,
        4,
        5,
        999_999,
        1_048_576,
    ] {
        let x = f64::from(k) * std::f64::consts::FRAC_PI_2 + 0.25;
        let (n, y0, y1) = rem_pio2(x);
        assert_eq!(n, k as u32, "x = {x}");
        assert!(
            y0.abs() <= std::f64::consts::FRAC_PI_4 + 1e-9,
            "x = {x}, y0 = {y0}"
        );
        assert!(y1.abs() <= y0.abs() * f64::EPSILON, "x = {x}");
    }
}

#[test]
fn signed_zero_and_tiny() {
    assert_eq!(sin(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(cos(-0.0), 1.0);
    let (s, c) = sin_cos(-0.0);
    assert_eq!((s.to_bits(), c), ((-0.0f64).to_bits(), 1.0));
    for x in [
        1e-300,
        -1e-300,
        5e-324,
        -5e-324,
        f64::MIN_POSITIVE,
        1e-9,
        -3e-12,
    ] {
        assert_eq!(sin(x).to_bits(), x.sin().to_bits(), "{x:e}");
        assert_eq!(cos(x).to_bits(), x.cos().to_bits(), "{x:e}");
    }
}

#[test]
fn special_values_match_std() {
    let big = FAST_PATH_LIMIT;
    for x in [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        1e300,
        -1e22,
    ] {
        assert_eq!(sin(x).is_nan(), x.sin().is_nan());
        assert_eq!(cos(x).is_nan(), x.cos().is_nan());
        if !x.sin().is_nan() {
            assert_eq!(sin(x).to_bits(), x.sin().to_bits(), "{x:e}");
            assert_eq!(cos(x).to_bits(), x.cos().to_bits(), "{x:e}");
        }
    }
    let above = f64::from_bits(big.to_bits() + 1);
    assert_eq!(sin(above).to_bits(), above.sin().to_bits());
    assert_eq!(cos(-above).to_bits(), (-above).cos().to_bits());
    assert!(ulps(sin(big), big.sin()) <= 1);
    assert!(ulps(cos(-big), (-big).cos()) <= 1);
}

#[test]
fn polynomials_near_taylor() {
    let mut z: f64 = 0.0;
    while z <= 0.62 {
        let (w, w2) = (z * z, z * z * (z * z));
        let (a, b) = poly_both_scalar(z, w, w2);
        // −P_s ≈ (x − sin x)/x³ → 1/6 and Q_c ≈ (cos x − 1 + x²/2)/x⁴ → 1/24.
        assert!((a - 1.0 / 6.0).abs() <= z / 119.0 + 1e-15, "z = {z}: {a}");
        assert!((b - 1.0 / 24.0).abs() <= z / 719.0 + 1e-15, "z = {z}: {b}");
        z += 1.234_567e-5;
    }
}

#[test]
fn quadrant_fix_up() {
    let (s, c) = (0.25, 0.75);
    assert_eq!(quadrant(0, s, c), (s, c));
    assert_eq!(quadrant(1, s, c), (c, -s));
    assert_eq!(quadrant(2, s, c), (-s, -c));
    assert_eq!(quadrant(3, s, c), (-c, s));
    assert_eq!(quadrant(4, s, c), (s, c));
    assert_eq!(quadrant(u32::MAX, s, c), (-c, s)); // n = −1
}

#[test]
fn sse2_sin_cos_equals_portable() {
    let mut x = -30.0;
    while x < 30.0 {
        let r = reduce(x);
        let (s, c) = kernels_scalar(&r);
        let want = quadrant(r.n, s, c);
        let got = sin_cos(x);
        assert_eq!(
            (got.0.to_bits(), got.1.to_bits()),
            (want.0.to_bits(), want.1.to_bits())
        );
        x += 0.000_987_6;
    }
}

#[test]
fn sin_cos_is_sin_and_cos() {
    let mut x = -20.0;
    while x < 20.0 {
        let (s, c) = sin_cos(x);
        assert_eq!(s.to_bits(), sin(x).to_bits());
        assert_eq!(c.to_bits(), cos(x).to_bits());
        x += 0.001_234_5;
    }
}

#[test]
fn grid_within_one_ulp_of_std() {
    let mut worst = 0;
    let mut x = -10.0;
    while x < 10.0 {
        worst = worst.max(ulps(sin(x), x.sin())).max(ulps(cos(x), x.cos()));
        x += 0.000_731;
    }
    assert!(worst <= 1, "worst = {worst}");
}

/// Every lane of the AVX2 `sin_cos_x4` has the scalar `sin_cos`'s bits: random angles of
/// several ranges, angles next to multiples of π/2 (the scalar second round), and lanes
/// outside the fast path (huge, ±∞, NaN) mixed with ordinary ones.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_sin_cos_x4_is_sin_cos() {
    use rand::{RngExt, SeedableRng};
    use std::f64::consts::{FRAC_PI_2, PI};
    if !is_x86_feature_detected!("avx2") {
        eprintln!("no AVX2 on this CPU: sin_cos_x4 not tested");
        return;
    }
    let check = |x: [f64; 4]| {
        // SAFETY: AVX2 is present (checked above).
        let (s, c) = unsafe { avx2::sin_cos_x4(x) };
        for j in 0..4 {
            let (ws, wc) = sin_cos(x[j]);
            assert_eq!(
                (s[j].to_bits(), c[j].to_bits()),
                (ws.to_bits(), wc.to_bits()),
                "lane {j} of {x:?}"
            );
        }
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let special = [
        0.0,
        -0.0,
        5e-324,
        -1e-310,
        1e-8,
        FRAC_PI_2,
        -PI,
        FAST_PATH_LIMIT,
        -FAST_PATH_LIMIT,
        2.0 * FAST_PATH_LIMIT,
        f64::INFINITY,
        f64::NAN,
    ];
    for _ in 0..100_000 {
        let mut x = [0.0; 4];
        for v in &mut x {
            *v = match rng.random_range(0..6) {
                0 => rng.random_range(-4.0..4.0),
                1 => rng.random_range(-100.0..100.0),
                2 => rng.random_range(-1e6..1e6),
                3 => {
                    // Within 40 ulp of k·π/2: the scalar reduction takes its second round.
                    let k = rng.random_range(-64i32..64);
                    let base = f64::from(k) * FRAC_PI_2;
                    f64::from_bits((base.to_bits() as i64 + rng.random_range(-40..40)) as u64)
                }
                4 => special[rng.random_range(0..special.len())],
                _ => rng.random_range(-0.8..0.8),
            };
        }
        check(x);
    }
}
