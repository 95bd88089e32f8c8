//! Accuracy of `sbfc::math::{sin, cos, sin_cos}` against std (glibc here).
//!
//! `cargo test -p sbfc --test trig -- --nocapture` prints, per input range, the maximum ulp
//! difference and the fraction of results bit-identical to std; the tests fail if any
//! difference exceeds 1 ulp or `sin_cos` differs from `(sin, cos)`.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sbfc::math::{FAST_PATH_LIMIT, cos, sin, sin_cos};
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
    f64::from_bits(x.to_bits().wrapping_add_signed(if x > 0.0 { k } else { -k }))
}

const N: usize = 200_000;

#[test]
fn primary_interval() {
    sweep("[-pi/4, pi/4]", 1, N, |r| r.random_range(-FRAC_PI_4..=FRAC_PI_4));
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
        if x == 0.0 { r.random_range(-1e-3..1e-3) } else { nudge(x, r.random_range(-40..=40)) }
    });
    sweep("near k*pi/2, |k| <= 2^20", 5, N / 2, |r| {
        let k = r.random_range(1i32..=1 << 20) * if r.random::<bool>() { 1 } else { -1 };
        nudge(f64::from(k) * FRAC_PI_2, r.random_range(-40..=40))
    });
}

#[test]
fn tiny_and_subnormal() {
    sweep("tiny 2^-1022..2^-20", 6, N / 2, |r| log_uniform(r, -1022, -20));
    sweep("subnormal", 7, N / 4, |r| {
        let bits = r.random_range(1u64..1 << 52);
        let v = f64::from_bits(bits);
        if r.random::<bool>() { v } else { -v }
    });
    for x in [0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, f64::MIN_POSITIVE] {
        assert_eq!(sin(x).to_bits(), x.sin().to_bits(), "sin({x:e})");
        assert_eq!(cos(x).to_bits(), x.cos().to_bits(), "cos({x:e})");
        let (s, c) = sin_cos(x);
        assert_eq!((s.to_bits(), c.to_bits()), (x.sin().to_bits(), x.cos().to_bits()));
    }
}

#[test]
fn large_below_threshold() {
    sweep("[0.9, 1]*limit", 8, N / 2, |r| {
        let v = r.random_range(0.9 * FAST_PATH_LIMIT..=FAST_PATH_LIMIT);
        if r.random::<bool>() { v } else { -v }
    });
    sweep("log-uniform 2^-30..2^20", 9, N / 2, |r| log_uniform(r, -30, 20));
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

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
