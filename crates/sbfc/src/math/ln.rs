//! `ln` for the Box–Muller draws of sensor noise and of online tuning, and the decay-rate fit:
//! the same bits on every CPU (glibc picks an FMA build of `log` on CPUs with FMA;
//! docs/simulation.md, "Determinism").
//!
//! # Algorithm
//!
//! fdlibm's `e_log.c` in the form of FreeBSD msun / musl (Sun Microsystems: "Developed at
//! SunPro, a Sun Microsystems, Inc. business. Permission to use, copy, modify, and distribute
//! this software is freely granted, provided that this notice is preserved."): `x = 2^k (1 + f)`
//! with `1 + f ∈ [√2/2, √2)`, `s = f/(2 + f)`, and
//! `ln(1 + f) = f − f²/2 + s (f²/2 + R(s²))` with fdlibm's minimax `R` (error below 2^-58.45),
//! plus `k ln 2` in two parts; subnormal `x` is scaled by 2^54 first. `ln(1) = +0`,
//! `ln(±0) = −∞`, `ln(x < 0) = NaN`, `ln(+∞) = +∞`, NaN is returned as it came. Only `+ − × ÷`.
//!
//! # Accuracy
//!
//! Against correctly rounded values (mpmath, 100 digits; `fixtures/libm/ln.txt`,
//! `scripts/libm_fixtures.py`): within 1 ulp (`cargo test -p sbfc --lib ln_tests -- --nocapture`
//! prints the figures).

const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000); // 6.93147180369123816490e-01
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76); // 1.90821492927058770002e-10
const LG1: f64 = f64::from_bits(0x3FE5_5555_5555_5593); // 6.666666666666735130e-01
const LG2: f64 = f64::from_bits(0x3FD9_9999_9997_FA04); // 3.999999999940941908e-01
const LG3: f64 = f64::from_bits(0x3FD2_4924_9422_9359); // 2.857142874366239149e-01
const LG4: f64 = f64::from_bits(0x3FCC_71C5_1D8E_78AF); // 2.222219843214978396e-01
const LG5: f64 = f64::from_bits(0x3FC7_4664_96CB_03DE); // 1.818357216161805012e-01
const LG6: f64 = f64::from_bits(0x3FC3_9A09_D078_C69F); // 1.531383769920937332e-01
const LG7: f64 = f64::from_bits(0x3FC2_F112_DF3E_5244); // 1.479819860511658591e-01

/// The natural logarithm of `x`, within 1 ulp of the correctly rounded value.
pub fn ln(x: f64) -> f64 {
    let mut x = x;
    let mut ui = x.to_bits();
    let mut hx = (ui >> 32) as u32;
    let mut k: i32 = 0;
    if hx < 0x0010_0000 || hx >> 31 != 0 {
        if ui << 1 == 0 {
            return f64::NEG_INFINITY; // ln(±0)
        }
        if hx >> 31 != 0 {
            return f64::NAN; // ln(x < 0), NaN with the sign bit set included
        }
        // Subnormal: scale up by 2^54.
        k -= 54;
        x *= f64::from_bits(0x4350_0000_0000_0000);
        ui = x.to_bits();
        hx = (ui >> 32) as u32;
    } else if hx >= 0x7FF0_0000 {
        return x; // +∞, NaN
    } else if hx == 0x3FF0_0000 && ui << 32 == 0 {
        return 0.0;
    }
    // Reduce x into [√2/2, √2).
    hx += 0x3FF0_0000 - 0x3FE6_A09E;
    k += (hx >> 20) as i32 - 0x3FF;
    hx = (hx & 0x000F_FFFF) + 0x3FE6_A09E;
    let x = f64::from_bits((u64::from(hx) << 32) | (ui & 0xFFFF_FFFF));
    let f = x - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let dk = f64::from(k);
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}
