//! Axis ranges, tick positions and tick labels.
//!
//! An [`Axis`] works in *plotting units*: the data itself on a linear axis, `log10` of the data
//! on a logarithmic one. Everything downstream (decimation, clipping, the chart's coordinate
//! system) sees plotting units only, so a log axis is just a linear axis over transformed data
//! whose tick labels read `10⁻³`, `10⁻²`, …

/// One resolved axis: visible interval and ticks, all in plotting units.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// Labelled ticks (with a grid line each).
    pub major: Vec<f64>,
    /// Unlabelled fainter grid lines (log axes: 2×, 3×, … 9× each decade).
    pub minor: Vec<f64>,
    /// Spacing of the major ticks on a linear axis; sets the decimals of the labels.
    step: f64,
}

/// Relative spread below which a set of values counts as constant.
const FLAT: f64 = 1e-12;
/// Margin added on both sides of an automatic linear range, as a fraction of the span.
const MARGIN: f64 = 0.05;
/// Largest magnitude shown on a linear axis, so that spans stay finite.
const HUGE: f64 = 1e300;
/// Margin added on both sides of an automatic log range, as a fraction of the span in decades.
const LOG_MARGIN: f64 = 0.02;

impl Axis {
    /// Maps a data value to plotting units; NaN where the axis cannot show it
    /// (non-finite, or ≤ 0 on a log axis).
    pub fn to_plot(log: bool, v: f64) -> f64 {
        match (log, v.is_finite()) {
            (_, false) => f64::NAN,
            (false, true) => v,
            (true, true) if v > 0.0 => v.log10(),
            (true, true) => f64::NAN,
        }
    }

    /// A linear axis over exactly `[lo, hi]` (`lo < hi`) with at most `max_ticks` ticks.
    pub fn linear(lo: f64, hi: f64, max_ticks: usize) -> Self {
        let step = nice_step(lo, hi, max_ticks);
        let major = multiples(lo, hi, step);
        Self {
            lo,
            hi,
            log: false,
            major,
            minor: Vec::new(),
            step,
        }
    }

    /// A log axis over exactly `[lo, hi]` decades (`lo < hi`, plotting units).
    pub fn log(lo: f64, hi: f64, max_ticks: usize) -> Self {
        let max_ticks = max_ticks.max(2);
        let decades: Vec<f64> = (lo.ceil() as i64..=hi.floor() as i64)
            .map(|k| k as f64)
            .collect();
        let (major, minor) = if decades.len() >= 2 {
            let stride = decades.len().div_ceil(max_ticks) as i64;
            let (major, skipped): (Vec<f64>, Vec<f64>) = decades
                .iter()
                .partition(|&&k| (k as i64).rem_euclid(stride) == 0);
            let minor = if stride == 1 && hi - lo <= 8.0 {
                mantissa_points(lo, hi, 2)
            } else {
                skipped
            };
            (major, minor)
        } else {
            // Less than a decade in view: label 1×, 2×, … 9× instead.
            let all = mantissa_points(lo, hi, 1);
            let stride = all.len().div_ceil(max_ticks).max(1);
            let major = all.iter().copied().step_by(stride).collect();
            (major, all)
        };
        Self {
            lo,
            hi,
            log: true,
            major,
            minor,
            step: 1.0,
        }
    }

    /// The label of a major tick at `v` (plotting units).
    pub fn label(&self, v: f64) -> String {
        if self.log {
            log_label(v)
        } else {
            linear_label(v, self.step, self.lo.abs().max(self.hi.abs()))
        }
    }
}

/// Automatic linear range of `values` (non-finite ones ignored): the extent with a small
/// margin, or `fallback` without data. A constant gets a visible range around it.
pub(super) fn auto_linear(
    values: impl IntoIterator<Item = f64>,
    margin: bool,
    fallback: (f64, f64),
) -> (f64, f64) {
    let (lo, hi) = match extent(values) {
        None => fallback,
        Some((lo, hi)) if is_flat(lo, hi) => {
            let c = 0.5 * (lo + hi);
            let half = if c == 0.0 { 1.0 } else { 0.1 * c.abs() };
            (c - half, c + half)
        }
        Some((lo, hi)) if margin => {
            let pad = MARGIN * (hi - lo);
            (lo - pad, hi + pad)
        }
        Some(range) => range,
    };
    // Keep the span finite for values near ±f64::MAX.
    (lo.max(-HUGE), hi.min(HUGE))
}

/// Automatic log range, in decades, of the positive finite `values`: whole decades around the
/// data, plus a small margin so curves do not run along the frame.
pub(super) fn auto_log(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = match extent(values.into_iter().map(|v| Axis::to_plot(true, v))) {
        None => (-1.0, 1.0),
        Some((lo, hi)) => {
            let (lo, hi) = (lo.floor(), hi.ceil());
            if lo == hi {
                (lo - 1.0, hi + 1.0)
            } else {
                (lo, hi)
            }
        }
    };
    let pad = LOG_MARGIN * (hi - lo);
    (lo - pad, hi + pad)
}

/// Smallest and largest finite value, if any.
pub(super) fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

fn is_flat(lo: f64, hi: f64) -> bool {
    hi - lo <= FLAT * lo.abs().max(hi.abs())
}

/// The smallest step of 1, 2, 2.5 or 5 × 10ᵏ that puts at most `max_ticks` multiples in
/// `[lo, hi]`.
fn nice_step(lo: f64, hi: f64, max_ticks: usize) -> f64 {
    let max_ticks = max_ticks.max(2);
    let base = 10f64.powf(((hi - lo) / max_ticks as f64).log10().floor() - 1.0);
    (0..4)
        .flat_map(|e| [1.0, 2.0, 2.5, 5.0].map(|m| m * base * 10f64.powi(e)))
        .find(|&step| multiples(lo, hi, step).len() <= max_ticks)
        .unwrap_or(hi - lo)
}

/// The multiples of `step` in `[lo, hi]`, with exact zeros.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = 1e-9 * step;
    let (first, last) = (((lo - eps) / step).ceil(), ((hi + eps) / step).floor());
    (first as i64..=last as i64)
        .map(|k| k as f64 * step)
        .map(|v| if v.abs() < eps { 0.0 } else { v })
        .collect()
}

/// `log10(m × 10ᵏ)` for `m` in `first..=9` and every decade `k` meeting `[lo, hi]`.
fn mantissa_points(lo: f64, hi: f64, first: u32) -> Vec<f64> {
    (lo.floor() as i64..=hi.floor() as i64)
        .flat_map(|k| (first..=9).map(move |m| k as f64 + f64::from(m).log10()))
        .filter(|&v| v >= lo && v <= hi)
        .collect()
}

/// Decimals needed to write multiples of `step` exactly (at most 12).
fn decimals(step: f64) -> usize {
    (0..12)
        .find(|&d| {
            let scaled = step * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(12)
}

/// `v` with as many decimals as the tick spacing needs, scientific when the axis magnitude
/// `max_abs` is very large or very small, and with a true minus sign.
fn linear_label(v: f64, step: f64, max_abs: f64) -> String {
    let text = if (1e-3..1e5).contains(&max_abs) {
        format!("{:.*}", decimals(step), v + 0.0) // + 0.0: no "-0"
    } else if v == 0.0 {
        "0".into()
    } else {
        let exp = max_abs.log10().floor() as i32;
        format!("{:.*e}", decimals(step / 10f64.powi(exp)), v)
    };
    text.replace('-', "−")
}

/// `10ᵏ` for a decade, `m×10ᵏ` between decades.
fn log_label(v: f64) -> String {
    let k = v.floor();
    let m = 10f64.powf(v - k).round();
    let (m, k) = if m >= 10.0 { (1.0, k + 1.0) } else { (m, k) };
    let power = format!("10{}", superscript(k as i64));
    if m == 1.0 {
        power
    } else {
        format!("{m}×{power}")
    }
}

fn superscript(k: i64) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(a: &Axis) -> Vec<String> {
        a.major.iter().map(|&v| a.label(v)).collect()
    }

    #[test]
    fn linear_ticks_are_round_and_labelled_with_the_needed_decimals() {
        let a = Axis::linear(-0.07, 1.03, 6);
        assert_eq!(labels(&a), ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let a = Axis::linear(-95.0, 95.0, 8);
        assert_eq!(labels(&a), ["−75", "−50", "−25", "0", "25", "50", "75"]);
        let a = Axis::linear(0.0, 20.0, 9);
        assert_eq!(
            labels(&a),
            [
                "0.0", "2.5", "5.0", "7.5", "10.0", "12.5", "15.0", "17.5", "20.0"
            ]
        );
        // Several ticks even when the range is a little over two steps.
        let a = Axis::linear(-1.6, 1.6, 3);
        assert_eq!(labels(&a), ["−1", "0", "1"]);
        assert_eq!(Axis::linear(-1e-17, 1.0, 3).label(0.0), "0.0");
    }

    #[test]
    fn tiny_and_huge_linear_axes_use_scientific_labels() {
        let a = Axis::linear(0.0, 4e-6, 5);
        assert_eq!(labels(&a), ["0", "1e−6", "2e−6", "3e−6", "4e−6"]);
        let a = Axis::linear(-3e6, 0.0, 4);
        assert_eq!(labels(&a), ["−3e6", "−2e6", "−1e6", "0"]);
    }

    #[test]
    fn log_ticks_are_decades_with_minor_lines() {
        let a = Axis::log(-4.1, 0.1, 10);
        assert_eq!(labels(&a), ["10⁻⁴", "10⁻³", "10⁻²", "10⁻¹", "10⁰"]);
        // 2×…9× of the four decades in view, and 8×, 9× 10⁻⁵ just below 10⁻⁴.
        assert_eq!(a.minor.len(), 4 * 8 + 2);
        // Many decades: every other one is labelled, the rest become minor lines.
        let a = Axis::log(-16.0, 0.0, 6);
        assert_eq!(a.major.len(), 6);
        assert_eq!(a.label(a.major[0]), "10⁻¹⁵");
        assert!(a.minor.len() >= 10);
    }

    #[test]
    fn log_axis_within_one_decade_labels_mantissas() {
        let a = Axis::log(1.9e-3f64.log10(), 8.1e-3f64.log10(), 10);
        assert_eq!(
            labels(&a),
            [
                "2×10⁻³",
                "3×10⁻³",
                "4×10⁻³",
                "5×10⁻³",
                "6×10⁻³",
                "7×10⁻³",
                "8×10⁻³"
            ]
        );
    }

    #[test]
    fn auto_ranges_ignore_non_finite_values_and_widen_constants() {
        let nan = f64::NAN;
        assert_eq!(auto_linear([1.0, nan, 3.0], false, (0.0, 1.0)), (1.0, 3.0));
        let (lo, hi) = auto_linear([1.0, f64::INFINITY, 3.0], true, (0.0, 1.0));
        assert!((lo - 0.9).abs() < 1e-12 && (hi - 3.1).abs() < 1e-12);
        assert_eq!(auto_linear([80.0; 3], true, (0.0, 1.0)), (72.0, 88.0));
        assert_eq!(auto_linear([0.0; 3], true, (0.0, 1.0)), (-1.0, 1.0));
        assert_eq!(auto_linear([nan], true, (0.0, 1.0)), (0.0, 1.0));
    }

    #[test]
    fn auto_log_range_covers_whole_decades_of_positive_values() {
        let (lo, hi) = auto_log([0.0, -1.0, f64::NAN, 3e-4, 0.5]);
        assert!(lo < -4.0 && lo > -4.2, "{lo}");
        assert!(hi > 0.0 && hi < 0.2, "{hi}");
        let (lo, hi) = auto_log([1e-3; 4]);
        assert!(lo < -4.0 && hi > -2.0);
        let (lo, hi) = auto_log([0.0, -2.0]);
        assert!((lo + 1.04).abs() < 1e-12 && (hi - 1.04).abs() < 1e-12);
    }

    #[test]
    fn to_plot_rejects_what_an_axis_cannot_show() {
        assert_eq!(Axis::to_plot(true, 100.0), 2.0);
        assert!(Axis::to_plot(true, 0.0).is_nan());
        assert!(Axis::to_plot(true, -1.0).is_nan());
        assert!(Axis::to_plot(false, f64::INFINITY).is_nan());
        assert_eq!(Axis::to_plot(false, -1.0), -1.0);
    }
}
