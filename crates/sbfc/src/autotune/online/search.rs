//! Where candidates come from: the start, the warm initial population, and the refresh on
//! re-arming. Every draw comes from the one seeded generator, in the order written here.
//!
//! * **Start.** The controller's gains ([`Start::Base`]) or [`Start::Gains`], clamped into the
//!   bounds; or ([`Start::Random`]) one uniform draw per gain, gain by gain.
//! * **Initial population** of `n`: member 0 is the start; then `round(local · (n − 1))`
//!   members *around* it, each gain `g · exp(spread · z)` with `z ~ N(0, 1)` (Box–Muller from
//!   two uniforms, gain by gain) clamped into the bounds; the rest uniform in the box, gain by
//!   gain.
//! * **Refresh** (re-arming): the worse half of the population (by its last costs, ties to the
//!   higher index) is drawn again, the first half of those around the incumbent, the rest
//!   uniform; their costs become `+∞` until scored.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::{OnlineSettings, Start};
use crate::tune::Population;

/// The first incumbent.
pub(super) fn start(rng: &mut ChaCha8Rng, s: &OnlineSettings, base: &[f64]) -> Vec<f64> {
    let given = match &s.start {
        Start::Base => base,
        Start::Gains(g) => g,
        Start::Random => return s.bounds.iter().map(|&b| uniform(rng, b)).collect(),
    };
    given
        .iter()
        .zip(&s.bounds)
        .map(|(&v, &(lo, hi))| v.clamp(lo, hi))
        .collect()
}

/// The initial population's positions, flat and row-major (module docs).
pub(super) fn initial_population(
    rng: &mut ChaCha8Rng,
    s: &OnlineSettings,
    start: &[f64],
) -> Vec<f64> {
    let n = s.population;
    let around = ((s.local * (n - 1) as f64).round() as usize).min(n - 1);
    let mut x = start.to_vec();
    for i in 1..n {
        if i <= around {
            x.extend(near(rng, s, start));
        } else {
            x.extend(s.bounds.iter().map(|&b| uniform(rng, b)));
        }
    }
    x
}

/// Draws the worse half of `population` again (module docs).
pub(super) fn refresh(
    rng: &mut ChaCha8Rng,
    s: &OnlineSettings,
    population: &Population,
    incumbent: &[f64],
) -> Population {
    let n = population.len();
    let mut order: Vec<usize> = (0..n).collect();
    // Best first; equal costs keep the lower index first, so the higher index is redrawn.
    order.sort_by(|&a, &b| {
        population
            .cost(a)
            .total_cmp(&population.cost(b))
            .then(a.cmp(&b))
    });
    let redraw = &order[n - n / 2..];
    let mut x = population.positions().to_vec();
    let mut cost = population.costs().to_vec();
    let d = population.dimension();
    for (j, &i) in redraw.iter().enumerate() {
        let row: Vec<f64> = if j < redraw.len().div_ceil(2) {
            near(rng, s, incumbent)
        } else {
            s.bounds.iter().map(|&b| uniform(rng, b)).collect()
        };
        x[i * d..(i + 1) * d].copy_from_slice(&row);
        cost[i] = f64::INFINITY;
    }
    Population::new(d, x, cost)
}

/// `lo + u (hi − lo)`, `u ~ U[0, 1)`.
fn uniform(rng: &mut ChaCha8Rng, (lo, hi): (f64, f64)) -> f64 {
    let u: f64 = rng.random();
    (lo + u * (hi - lo)).clamp(lo, hi)
}

/// Every gain of `x` times `exp(spread · z)`, clamped.
fn near(rng: &mut ChaCha8Rng, s: &OnlineSettings, x: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(&s.bounds)
        .map(|(&v, &(lo, hi))| (v * crate::math::exp(s.spread * normal(rng))).clamp(lo, hi))
        .collect()
}

/// A standard normal draw (Box–Muller, cosine branch) from two uniforms.
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random();
    let u2: f64 = rng.random();
    (-2.0 * crate::math::ln(1.0 - u1)).sqrt() * crate::math::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::autotune::{OnlineStrategy, Start};

    fn settings(n: usize) -> OnlineSettings {
        let mut s = OnlineSettings::new(OnlineStrategy::lookahead(), vec![(1.0, 10.0); 3]);
        s.population = n;
        s
    }

    #[test]
    fn the_initial_population_is_warm_and_bounded() {
        let s = settings(9);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let start = start(&mut rng, &s, &[2.0, 20.0, 0.5]);
        assert_eq!(start, [2.0, 10.0, 1.0], "clamped into the bounds");
        let x = initial_population(&mut rng, &s, &start);
        assert_eq!(x.len(), 27);
        assert_eq!(&x[..3], start.as_slice());
        assert!(x.iter().all(|v| (1.0..=10.0).contains(v)));
        // Members 1–4 lie around the start: each gain within e^{±4 spread} of it or on a bound.
        for row in x[3..15].chunks(3) {
            for (v, s0) in row.iter().zip(&start) {
                let r = (v / s0).ln().abs();
                assert!(r <= 4.0 * s.spread || *v == 1.0 || *v == 10.0, "{row:?}");
            }
        }
        // The same seed gives the same population.
        let mut again = ChaCha8Rng::seed_from_u64(3);
        let start = super::start(&mut again, &s, &[2.0, 20.0, 0.5]);
        assert_eq!(initial_population(&mut again, &s, &start), x);
    }

    #[test]
    fn a_random_start_is_one_uniform_draw_per_gain() {
        let mut s = settings(4);
        s.start = Start::Random;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let x = start(&mut rng, &s, &[2.0, 2.0, 2.0]);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let want: Vec<f64> = (0..3)
            .map(|_| 1.0 + 9.0 * rand::RngExt::random::<f64>(&mut rng))
            .collect();
        assert_eq!(x, want);
    }

    #[test]
    fn refresh_redraws_the_worse_half() {
        let s = settings(6);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let x: Vec<f64> = (0..18).map(|i| 1.0 + (i % 9) as f64).collect();
        let cost = vec![0.5, 3.0, 0.1, 2.0, 2.0, 0.2];
        let p = Population::new(3, x.clone(), cost);
        let q = refresh(&mut rng, &s, &p, &[2.0, 2.0, 2.0]);
        // Worst three: 1 (3.0), then 3 and 4 (2.0, the higher index last).
        for i in 0..6 {
            let redrawn = [1, 3, 4].contains(&i);
            assert_eq!(q.cost(i).is_infinite(), redrawn, "member {i}");
            assert_eq!(q.member(i) == p.member(i), !redrawn, "member {i}");
        }
    }
}
