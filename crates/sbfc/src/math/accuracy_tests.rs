//! Accuracy of `math::{sin, cos, sin_cos}` against std (glibc here).
//!
//! `cargo test -p sbfc --lib math -- --nocapture` prints, per input range, the maximum ulp
//! difference and the fraction of results bit-identical to std; the tests fail if any
//! difference exceeds 1 ulp or `sin_cos` differs from `(sin, cos)`.

use super::{FAST_PATH_LIMIT, cos, sin, sin_cos, sin_cos_add};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// Distance in ulps between two finite doubles (±0 count as the same point).
fn ulps(a: f64, b: f64) -> u64 {
    fn key(v: f64) -> i64 {
        let i = v.to_bits() as i64;
        if i < 0 { i64::MIN - i } else { i }
    }
    key(a).abs_diff(key(b))
}

#[derive(Default)]
struct Stats {
    n: u64,
    max_sin: u64,
    max_cos: u64,
    exact_sin: u64,
    exact_cos: u64,
    worst_sin_x: f64,
    worst_cos_x: f64,
}

impl Stats {
    fn add(&mut self, x: f64) {
        let (s, c) = sin_cos(x);
        assert_eq!(s.to_bits(), sin(x).to_bits(), "sin_cos({x:e}).0 != sin");
        assert_eq!(c.to_bits(), cos(x).to_bits(), "sin_cos({x:e}).1 != cos");
        let (es, ec) = (x.sin(), x.cos());
        let (ds, dc) = (ulps(s, es), ulps(c, ec));
        self.n += 1;
        if ds > self.max_sin {
            self.max_sin = ds;
            self.worst_sin_x = x;
        }
        if dc > self.max_cos {
            self.max_cos = dc;
            self.worst_cos_x = x;
        }
        self.exact_sin += u64::from(s.to_bits() == es.to_bits());
        self.exact_cos += u64::from(c.to_bits() == ec.to_bits());
    }

    fn report_and_check(&self, name: &str) {
        let pct = |k: u64| 100.0 * k as f64 / self.n as f64;
        println!(
            "{name:<28} n={:>7}  sin: max {} ulp, {:>8.4}% exact   cos: max {} ulp, {:>8.4}% exact",
            self.n,
            self.max_sin,
            pct(self.exact_sin),
            self.max_cos,
            pct(self.exact_cos)
        );
        assert!(self.n > 0);
        assert!(
            self.max_sin <= 1,
            "{name}: sin off by {} ulp at x = {:e}",
            self.max_sin,
            self.worst_sin_x
        );
        assert!(
            self.max_cos <= 1,
            "{name}: cos off by {} ulp at x = {:e}",
            self.max_cos,
            self.worst_cos_x
        );
    }
}

fn sweep(name: &str, seed: u64, count: usize, mut gen_x: impl FnMut(&mut ChaCha8Rng) -> f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut st = Stats::default();
    for _ in 0..count {
        st.add(gen_x(&mut rng));
    }
    st.report_and_check(name);
}

/// A double with a log-uniform magnitude in [2^lo, 2^hi) and a random sign.
fn log_uniform(rng: &mut ChaCha8Rng, lo: i32, hi: i32) -> f64 {
    let e = rng.random_range(lo..hi);
    let m: f64 = rng.random_range(1.0..2.0);
    let v = m * 2f64.powi(e);
    if rng.random::<bool>() { v } else { -v }
}

/// `x` moved by `k` ulps (towards +∞ for k > 0), for finite nonzero `x`.
fn nudge(x: f64, k: i64) -> f64 {
    f64::from_bits(
        x.to_bits()
            .wrapping_add_signed(if x > 0.0 { k } else { -k }),
    )
}

const N: usize = 200_000;

#[test]
fn primary_interval() {
    sweep("[-pi/4, pi/4]", 1, N, |r| {
        r.random_range(-FRAC_PI_4..=FRAC_PI_4)
    });
}

#[test]
fn ten() {
    sweep("[-10, 10]", 2, N, |r| r.random_range(-10.0..=10.0));
}

#[test]
fn thousand() {
    sweep("[-1e3, 1e3]", 3, N, |r| r.random_range(-1e3..=1e3));
}

#[test]
fn near_multiples_of_pi_over_2() {
    // k·π/2 (rounded), then a few ulps either way: where reduction cancels the most and the
    // second and third Cody–Waite rounds are exercised.
    sweep("near k*pi/2, |k| <= 64", 4, N / 2, |r| {
        let k = r.random_range(-64i32..=64);
        let x = f64::from(k) * FRAC_PI_2;
        if x == 0.0 {
            r.random_range(-1e-3..1e-3)
        } else {
            nudge(x, r.random_range(-40..=40))
        }
    });
    sweep("near k*pi/2, |k| <= 2^20", 5, N / 2, |r| {
        let k = r.random_range(1i32..=1 << 20) * if r.random::<bool>() { 1 } else { -1 };
        nudge(f64::from(k) * FRAC_PI_2, r.random_range(-40..=40))
    });
}

#[test]
fn tiny_and_subnormal() {
    sweep("tiny 2^-1022..2^-20", 6, N / 2, |r| {
        log_uniform(r, -1022, -20)
    });
    sweep("subnormal", 7, N / 4, |r| {
        let bits = r.random_range(1u64..1 << 52);
        let v = f64::from_bits(bits);
        if r.random::<bool>() { v } else { -v }
    });
    for x in [
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        1e-300,
        -1e-300,
        f64::MIN_POSITIVE,
    ] {
        assert_eq!(sin(x).to_bits(), x.sin().to_bits(), "sin({x:e})");
        assert_eq!(cos(x).to_bits(), x.cos().to_bits(), "cos({x:e})");
        let (s, c) = sin_cos(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (x.sin().to_bits(), x.cos().to_bits())
        );
    }
}

#[test]
fn large_below_threshold() {
    sweep("[0.9, 1]*limit", 8, N / 2, |r| {
        let v = r.random_range(0.9 * FAST_PATH_LIMIT..=FAST_PATH_LIMIT);
        if r.random::<bool>() { v } else { -v }
    });
    sweep("log-uniform 2^-30..2^20", 9, N / 2, |r| {
        log_uniform(r, -30, 20)
    });
    // The last doubles inside the fast path, and the first ones past it (std's answer).
    let mut st = Stats::default();
    for k in 0..1000 {
        st.add(nudge(FAST_PATH_LIMIT, -k));
        st.add(-nudge(FAST_PATH_LIMIT, -k));
    }
    st.report_and_check("last 1000 below limit");
    for k in 1..1000 {
        let x = nudge(FAST_PATH_LIMIT, k);
        assert_eq!(sin(x).to_bits(), x.sin().to_bits());
        assert_eq!(cos(-x).to_bits(), (-x).cos().to_bits());
    }
}

#[test]
fn special_values_identical_to_std() {
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    for x in [
        f64::NAN,
        -f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN,
        1e300,
        1e22,
        -1e22,
        2f64.powi(60),
        FAST_PATH_LIMIT * 2.0,
    ] {
        assert!(same(sin(x), x.sin()), "sin({x:e})");
        assert!(same(cos(x), x.cos()), "cos({x:e})");
        let (s, c) = sin_cos(x);
        assert!(same(s, x.sin()) && same(c, x.cos()), "sin_cos({x:e})");
    }
}

/// For each binade 2^e ≤ |x| < 2^(e+1), e = 0..=20, the double closest to a multiple of π/2
/// (found by exhaustive search over all k in exact integer arithmetic) and its two neighbours,
/// with the correctly rounded sin and cos (computed with 400-bit mpmath): `(x, sin, cos)` bits.
/// These maximise cancellation in the reduction (up to ~66 bits at 29·π/2).
const HARDEST: [(u64, u64, u64); 63] = [
    (0x3FF921FB54442D17, 0x3FF0000000000000, 0x3CB469898CC51702), // 1 * pi/2 -1 ulp
    (0x3FF921FB54442D18, 0x3FF0000000000000, 0x3C91A62633145C07), // 1 * pi/2 +0 ulp
    (0x3FF921FB54442D19, 0x3FF0000000000000, 0xBCA72CECE675D1FD), // 1 * pi/2 +1 ulp
    (0x400921FB54442D17, 0x3CC469898CC51702, 0xBFF0000000000000), // 2 * pi/2 -1 ulp
    (0x400921FB54442D18, 0x3CA1A62633145C07, 0xBFF0000000000000), // 2 * pi/2 +0 ulp
    (0x400921FB54442D19, 0xBCB72CECE675D1FD, 0xBFF0000000000000), // 2 * pi/2 +1 ulp
    (0x4012D97C7F3321D1, 0xBFF0000000000000, 0xBCD34F272993D141), // 3 * pi/2 -1 ulp
    (0x4012D97C7F3321D2, 0xBFF0000000000000, 0xBCAA79394C9E8A0A), // 3 * pi/2 +0 ulp
    (0x4012D97C7F3321D3, 0xBFF0000000000000, 0x3CC961B1ACD85D7D), // 3 * pi/2 +1 ulp
    (0x4022D97C7F3321D1, 0x3CE34F272993D141, 0xBFF0000000000000), // 6 * pi/2 -1 ulp
    (0x4022D97C7F3321D2, 0x3CBA79394C9E8A0A, 0xBFF0000000000000), // 6 * pi/2 +0 ulp
    (0x4022D97C7F3321D3, 0xBCD961B1ACD85D7D, 0xBFF0000000000000), // 6 * pi/2 +1 ulp
    (0x403DD85A7410F58C, 0xBFF0000000000000, 0xBCEA7AA6AE5416A4), // 19 * pi/2 -1 ulp
    (0x403DD85A7410F58D, 0xBFF0000000000000, 0x3CC6156546AFA570), // 19 * pi/2 +0 ulp
    (0x403DD85A7410F58E, 0xBFF0000000000000, 0x3CF2C2ACA8D5F4AE), // 19 * pi/2 +1 ulp
    (0x4046C6CBC45DC8DD, 0x3FF0000000000000, 0x3CFFFF494F2539B3), // 29 * pi/2 -1 ulp
    (0x4046C6CBC45DC8DE, 0x3FF0000000000000, 0xBC26D61B58C99C43), // 29 * pi/2 +0 ulp
    (0x4046C6CBC45DC8DF, 0x3FF0000000000000, 0xBD00005B586D6326), // 29 * pi/2 +1 ulp
    (0x4056C6CBC45DC8DD, 0x3D0FFF494F2539B3, 0xBFF0000000000000), // 58 * pi/2 -1 ulp
    (0x4056C6CBC45DC8DE, 0xBC36D61B58C99C43, 0xBFF0000000000000), // 58 * pi/2 +0 ulp
    (0x4056C6CBC45DC8DF, 0xBD10005B586D6326, 0xBFF0000000000000), // 58 * pi/2 +1 ulp
    (0x4066C6CBC45DC8DD, 0xBD1FFF494F2539B3, 0x3FF0000000000000), // 116 * pi/2 -1 ulp
    (0x4066C6CBC45DC8DE, 0x3C46D61B58C99C43, 0x3FF0000000000000), // 116 * pi/2 +0 ulp
    (0x4066C6CBC45DC8DF, 0x3D20005B586D6326, 0x3FF0000000000000), // 116 * pi/2 +1 ulp
    (0x4076C6CBC45DC8DD, 0xBD2FFF494F2539B3, 0x3FF0000000000000), // 232 * pi/2 -1 ulp
    (0x4076C6CBC45DC8DE, 0x3C56D61B58C99C43, 0x3FF0000000000000), // 232 * pi/2 +0 ulp
    (0x4076C6CBC45DC8DF, 0x3D30005B586D6326, 0x3FF0000000000000), // 232 * pi/2 +1 ulp
    (0x4086C6CBC45DC8DD, 0xBD3FFF494F2539B3, 0x3FF0000000000000), // 464 * pi/2 -1 ulp
    (0x4086C6CBC45DC8DE, 0x3C66D61B58C99C43, 0x3FF0000000000000), // 464 * pi/2 +0 ulp
    (0x4086C6CBC45DC8DF, 0x3D40005B586D6326, 0x3FF0000000000000), // 464 * pi/2 +1 ulp
    (0x4096C6CBC45DC8DD, 0xBD4FFF494F2539B3, 0x3FF0000000000000), // 928 * pi/2 -1 ulp
    (0x4096C6CBC45DC8DE, 0x3C76D61B58C99C43, 0x3FF0000000000000), // 928 * pi/2 +0 ulp
    (0x4096C6CBC45DC8DF, 0x3D50005B586D6326, 0x3FF0000000000000), // 928 * pi/2 +1 ulp
    (0x40A6C6CBC45DC8DD, 0xBD5FFF494F2539B3, 0x3FF0000000000000), // 1856 * pi/2 -1 ulp
    (0x40A6C6CBC45DC8DE, 0x3C86D61B58C99C43, 0x3FF0000000000000), // 1856 * pi/2 +0 ulp
    (0x40A6C6CBC45DC8DF, 0x3D60005B586D6326, 0x3FF0000000000000), // 1856 * pi/2 +1 ulp
    (0x40B6C6CBC45DC8DD, 0xBD6FFF494F2539B3, 0x3FF0000000000000), // 3712 * pi/2 -1 ulp
    (0x40B6C6CBC45DC8DE, 0x3C96D61B58C99C43, 0x3FF0000000000000), // 3712 * pi/2 +0 ulp
    (0x40B6C6CBC45DC8DF, 0x3D70005B586D6326, 0x3FF0000000000000), // 3712 * pi/2 +1 ulp
    (0x40C6C6CBC45DC8DD, 0xBD7FFF494F2539B3, 0x3FF0000000000000), // 7424 * pi/2 -1 ulp
    (0x40C6C6CBC45DC8DE, 0x3CA6D61B58C99C43, 0x3FF0000000000000), // 7424 * pi/2 +0 ulp
    (0x40C6C6CBC45DC8DF, 0x3D80005B586D6326, 0x3FF0000000000000), // 7424 * pi/2 +1 ulp
    (0x40D635E3D74BEFC9, 0xBFF0000000000000, 0xBD9000342A82FC81), // 14479 * pi/2 -1 ulp
    (0x40D635E3D74BEFCA, 0xBFF0000000000000, 0xBCAA15417E407485), // 14479 * pi/2 +0 ulp
    (0x40D635E3D74BEFCB, 0xBFF0000000000000, 0x3D8FFF97AAFA06FE), // 14479 * pi/2 +1 ulp
    (0x40E67E57CDD4DC53, 0xBFF0000000000000, 0xBD9FFFD8D215995A), // 29327 * pi/2 -1 ulp
    (0x40E67E57CDD4DC54, 0xBFF0000000000000, 0x3CA396F53352C401), // 29327 * pi/2 +0 ulp
    (0x40E67E57CDD4DC55, 0xBFF0000000000000, 0x3DA0001396F53353), // 29327 * pi/2 +1 ulp
    (0x40F65A1DD290660E, 0x3FF0000000000000, 0x3DB0001049C6E497), // 58285 * pi/2 -1 ulp
    (0x40F65A1DD290660F, 0x3FF0000000000000, 0x3CB049C6E4971285), // 58285 * pi/2 +0 ulp
    (0x40F65A1DD2906610, 0x3FF0000000000000, 0xBDAFFFDF6C7236D2), // 58285 * pi/2 +1 ulp
    (0x410BF9B3C6059D23, 0x3FF0000000000000, 0x3DC0000B640997C2), // 145897 * pi/2 -1 ulp
    (0x410BF9B3C6059D24, 0x3FF0000000000000, 0x3CB6C8132F84C309), // 145897 * pi/2 +0 ulp
    (0x410BF9B3C6059D25, 0x3FF0000000000000, 0xBDBFFFE937ECD07B), // 145897 * pi/2 +1 ulp
    (0x41139C6FD67805A6, 0xBFF0000000000000, 0xBDD00000CC477F0C), // 204551 * pi/2 -1 ulp
    (0x41139C6FD67805A7, 0xBFF0000000000000, 0xBC8988EFE18FF83F), // 204551 * pi/2 +0 ulp
    (0x41139C6FD67805A8, 0xBFF0000000000000, 0x3DCFFFFE677101E7), // 204551 * pi/2 +1 ulp
    (0x41239C6FD67805A6, 0x3DE00000CC477F0C, 0xBFF0000000000000), // 409102 * pi/2 -1 ulp
    (0x41239C6FD67805A7, 0x3C9988EFE18FF83F, 0xBFF0000000000000), // 409102 * pi/2 +0 ulp
    (0x41239C6FD67805A8, 0xBDDFFFFE677101E7, 0xBFF0000000000000), // 409102 * pi/2 +1 ulp
    (0x413921FB54442D17, 0xBDF469898CC51702, 0x3FF0000000000000), // 1048576 * pi/2 -1 ulp
    (0x413921FB54442D18, 0xBDD1A62633145C07, 0x3FF0000000000000), // 1048576 * pi/2 +0 ulp
    (0x413921FB54442D19, 0x3DE72CECE675D1FD, 0x3FF0000000000000), // 1048576 * pi/2 +1 ulp
];

#[test]
fn hardest_reductions_vs_correctly_rounded() {
    let mut exact = 0;
    for &(xb, sb, cb) in &HARDEST {
        for sign in [1.0, -1.0] {
            let x = sign * f64::from_bits(xb);
            let (s_cr, c_cr) = (sign * f64::from_bits(sb), f64::from_bits(cb));
            let (s, c) = sin_cos(x);
            assert!(
                ulps(s, s_cr) <= 1,
                "sin({x:e}) = {s:e}, correctly rounded {s_cr:e}"
            );
            assert!(
                ulps(c, c_cr) <= 1,
                "cos({x:e}) = {c:e}, correctly rounded {c_cr:e}"
            );
            assert!(ulps(s, x.sin()) <= 1 && ulps(c, x.cos()) <= 1, "x = {x:e}");
            exact += usize::from(s == s_cr) + usize::from(c == c_cr);
        }
    }
    println!(
        "hardest reductions: {exact}/{} results correctly rounded",
        4 * HARDEST.len()
    );
}

/// `sin_cos_add(sin a, cos a, d)` against std's `sin(a + d)`, `cos(a + d)`, with `a + d`
/// exact in f64 (`d` is re-derived as `(a + d) − a`, exact by Sterbenz for `|a| ≥ 2|d|`).
fn sweep_add(name: &str, seed: u64, dmax: f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut n, mut max_ulp, mut within1, mut exact, mut max_abs) = (0u64, 0u64, 0u64, 0u64, 0f64);
    let mut max_ulp_big = 0u64; // over results with |value| ≥ 1/4
    while n < 200_000 {
        let a: f64 = rng.random_range(-10.0..=10.0);
        if a.abs() < 2.0 * dmax {
            continue;
        }
        let t = a + rng.random_range(-dmax..=dmax);
        let d = t - a;
        assert_eq!(a + d, t);
        let (s, c) = sin_cos_add(a.sin(), a.cos(), d);
        let (es, ec) = (t.sin(), t.cos());
        for (got, want) in [(s, es), (c, ec)] {
            let u = ulps(got, want);
            max_ulp = max_ulp.max(u);
            if want.abs() >= 0.25 {
                max_ulp_big = max_ulp_big.max(u);
            }
            within1 += u64::from(u <= 1);
            exact += u64::from(u == 0);
            max_abs = max_abs.max((got - want).abs() / 2f64.powi(-53));
        }
        n += 1;
    }
    let pct = |k: u64| 100.0 * k as f64 / (2 * n) as f64;
    println!(
        "sin_cos_add {name:<16} n={n}: max {max_ulp} ulp, {:.4}% within 1 ulp, {:.4}% exact, \
         max |error| {max_abs:.3}·2^-53, max {max_ulp_big} ulp where |result| >= 1/4",
        pct(within1),
        pct(exact)
    );
    assert!(max_abs <= 1.5, "{name}: absolute error {max_abs}·2^-53");
    assert!(
        max_ulp_big <= 1,
        "{name}: {max_ulp_big} ulp on a result >= 1/4"
    );
    assert!(
        pct(within1) >= 99.5,
        "{name}: only {}% within 1 ulp",
        pct(within1)
    );
}

#[test]
fn sin_cos_add_vs_direct() {
    sweep_add("|d| <= 1e-2", 10, 1e-2);
    sweep_add("|d| <= 1e-4", 11, 1e-4);
    // Tiny d leaves the inputs unchanged; d = 0 is the identity.
    let (s, c) = sin_cos_add(0.6, 0.8, 0.0);
    assert_eq!((s, c), (0.6, 0.8));
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 20_000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn prop_within_one_ulp(x in -FAST_PATH_LIMIT..=FAST_PATH_LIMIT) {
        prop_assert!(ulps(sin(x), x.sin()) <= 1, "sin({:e})", x);
        prop_assert!(ulps(cos(x), x.cos()) <= 1, "cos({:e})", x);
    }

    #[test]
    fn prop_any_f64(x in any::<f64>()) {
        let (s, c) = sin_cos(x);
        if x.is_finite() {
            prop_assert!(ulps(s, x.sin()) <= 1, "sin({:e})", x);
            prop_assert!(ulps(c, x.cos()) <= 1, "cos({:e})", x);
            prop_assert_eq!(s.is_sign_negative(), x.sin().is_sign_negative());
        } else {
            prop_assert!(s.is_nan() && x.sin().is_nan());
            prop_assert!(c.is_nan() && x.cos().is_nan());
        }
    }
}
