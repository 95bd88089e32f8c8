//! `sbfc::math::{sin, cos, sin_cos, tanh, exp, expm1}` against std (glibc), inputs uniform in
//! [−10, 10].
//!
//! - `latency/*`: a dependent chain, each call's input is `x[i] + previous_result · 0`, so the
//!   time per element is the function's latency plus one multiply-add (same for both sides).
//! - `throughput/*`: independent calls over an array, results stored; time per element is
//!   the reciprocal throughput.
//! - `throughput_smooth/*`: the same over a slowly increasing ramp of angles (as in a
//!   simulation), where the quadrant branch in `sin`/`cos` is always predicted.
//! - `latency/sin_cos_add/*`: stepping an angle by small increments, `sin_cos_add` from the
//!   previous `(sin, cos)` versus `sin_cos` of the accumulated angle.
//!
//! Both groups process `LEN` elements per iteration: divide the reported time by `LEN`
//! (or read the `elem/s` figure) for ns per call.
//!
//! After criterion, a table of best-of-300-runs figures is printed (see `min_of_runs_table`).
//!
//! Run: `cargo bench -p sbfc --bench trig`.

use criterion::{Criterion, Throughput, criterion_group};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sbfc::math;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Long enough that the branch predictors cannot learn the random sequence (with 1024
/// elements repeated, they partly do, which flatters branchy code such as glibc's).
const LEN: usize = 1 << 14;

fn inputs() -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    (0..LEN).map(|_| rng.random_range(-10.0..=10.0)).collect()
}

fn ramp() -> Vec<f64> {
    (0..LEN)
        .map(|i| -10.0 + 20.0 * i as f64 / LEN as f64)
        .collect()
}

fn steps() -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..LEN).map(|_| rng.random_range(-1e-2..=1e-2)).collect()
}

fn chain(xs: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mut acc = 0.0;
    for &x in xs {
        acc = f(x + acc * 0.0);
    }
    acc
}

fn chain2(xs: &[f64], f: impl Fn(f64) -> (f64, f64)) -> f64 {
    let mut acc = 0.0;
    for &x in xs {
        let (s, c) = f(x + acc * 0.0);
        acc = s + c;
    }
    acc
}

fn map(xs: &[f64], out: &mut [f64], f: impl Fn(f64) -> f64) {
    for (o, &x) in out.iter_mut().zip(xs) {
        *o = f(x);
    }
}

fn map2(xs: &[f64], out: &mut [(f64, f64)], f: impl Fn(f64) -> (f64, f64)) {
    for (o, &x) in out.iter_mut().zip(xs) {
        *o = f(x);
    }
}

/// Pairs of benchmarks in the group `g`, one per row `name => |f| body, std's, ours;`:
/// `"{name}/std"` runs `body` with `f` bound to std's function, `"{name}/sbfc"` with `f` bound
/// to ours (a function item each, so each side is compiled as if written out).
macro_rules! bench_pairs {
    ($g:ident; $($name:literal => |$f:ident| $body:expr, $std:expr, $ours:expr;)*) => {$(
        $g.bench_function(concat!($name, "/std"), |b| {
            b.iter(|| {
                let $f = $std;
                $body
            })
        });
        $g.bench_function(concat!($name, "/sbfc"), |b| {
            b.iter(|| {
                let $f = $ours;
                $body
            })
        });
    )*};
}

fn bench_latency(c: &mut Criterion) {
    let xs = inputs();
    let mut g = c.benchmark_group("latency");
    g.throughput(Throughput::Elements(LEN as u64));
    bench_pairs! { g;
        "sin" => |f| chain(black_box(&xs), f), f64::sin, math::sin;
        "cos" => |f| chain(black_box(&xs), f), f64::cos, math::cos;
        "sin_cos" => |f| chain2(black_box(&xs), f), f64::sin_cos, math::sin_cos;
        "tanh" => |f| chain(black_box(&xs), f), f64::tanh, math::tanh;
        "exp" => |f| chain(black_box(&xs), f), f64::exp, math::exp;
        "expm1" => |f| chain(black_box(&xs), f), f64::exp_m1, math::expm1;
    }
    let ds = steps();
    g.bench_function("sin_cos_add/sin_cos", |b| {
        b.iter(|| {
            let (mut a, mut acc) = (0.5, 0.0);
            for &d in black_box(&ds) {
                a += d;
                let (s, c) = math::sin_cos(a);
                acc += s + c;
            }
            acc
        })
    });
    g.bench_function("sin_cos_add/sbfc", |b| {
        b.iter(|| {
            let (mut s, mut c) = math::sin_cos(0.5);
            for &d in black_box(&ds) {
                (s, c) = math::sin_cos_add(s, c, d);
            }
            s + c
        })
    });
    g.finish();
}

fn bench_throughput(c: &mut Criterion) {
    throughput_group(c, "throughput", inputs());
    throughput_group(c, "throughput_smooth", ramp());
}

fn throughput_group(c: &mut Criterion, name: &str, xs: Vec<f64>) {
    let mut out = vec![0.0; LEN];
    let mut out2 = vec![(0.0, 0.0); LEN];
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(LEN as u64));
    bench_pairs! { g;
        "sin" => |f| map(black_box(&xs), black_box(&mut out), f), f64::sin, math::sin;
        "cos" => |f| map(black_box(&xs), black_box(&mut out), f), f64::cos, math::cos;
        "sin_cos" => |f| map2(black_box(&xs), black_box(&mut out2), f),
            f64::sin_cos, math::sin_cos;
        "tanh" => |f| map(black_box(&xs), black_box(&mut out), f), f64::tanh, math::tanh;
        "exp" => |f| map(black_box(&xs), black_box(&mut out), f), f64::exp, math::exp;
        "expm1" => |f| map(black_box(&xs), black_box(&mut out), f), f64::exp_m1, math::expm1;
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(800))
        .measurement_time(Duration::from_secs(2))
        .sample_size(40)
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_latency, bench_throughput
}

/// Best of `RUNS` runs, ns per element: on a shared, loaded machine the minimum is far
/// more reproducible than criterion's mean (which includes time the core was taken away).
const RUNS: usize = 300;

fn best_ns(mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_nanos() as f64 / LEN as f64);
    }
    best
}

/// One row of the table: std's and our ns per element.
fn row(name: &str, t: [f64; 2]) {
    println!(
        "{name:<26} std {:>6.2}   sbfc {:>6.2}   std/sbfc {:.2}",
        t[0],
        t[1],
        t[0] / t[1]
    );
}

/// Rows of the table, one per `name => |f| body, std's, ours;`: [`best_ns`] of `body` with `f`
/// bound to std's function, then to ours.
macro_rules! rows {
    ($($name:expr => |$f:ident| $body:expr, $std:expr, $ours:expr;)*) => {$(
        row(
            $name,
            [
                best_ns(|| {
                    let $f = $std;
                    $body
                }),
                best_ns(|| {
                    let $f = $ours;
                    $body
                }),
            ],
        );
    )*};
}

fn min_of_runs_table() {
    let (xs, smooth) = (inputs(), ramp());
    let mut out = vec![0.0; LEN];
    let mut out2 = vec![(0.0, 0.0); LEN];
    println!("\nbest of {RUNS} runs, ns per call (LEN = {LEN}):");
    rows! {
        "latency sin" => |f| { black_box(chain(black_box(&xs), f)); }, f64::sin, math::sin;
        "latency cos" => |f| { black_box(chain(black_box(&xs), f)); }, f64::cos, math::cos;
        "latency sin_cos" => |f| { black_box(chain2(black_box(&xs), f)); },
            f64::sin_cos, math::sin_cos;
        "latency tanh" => |f| { black_box(chain(black_box(&xs), f)); }, f64::tanh, math::tanh;
        "latency exp" => |f| { black_box(chain(black_box(&xs), f)); }, f64::exp, math::exp;
        "latency expm1" => |f| { black_box(chain(black_box(&xs), f)); },
            f64::exp_m1, math::expm1;
        "throughput tanh" => |f| map(black_box(&xs), black_box(&mut out), f),
            f64::tanh, math::tanh;
        "throughput exp" => |f| map(black_box(&xs), black_box(&mut out), f), f64::exp, math::exp;
        "throughput expm1" => |f| map(black_box(&xs), black_box(&mut out), f),
            f64::exp_m1, math::expm1;
    }
    for (label, v) in [("", &xs), (" smooth", &smooth)] {
        rows! {
            &format!("throughput{label} sin") => |f| map(black_box(v), black_box(&mut out), f),
                f64::sin, math::sin;
            &format!("throughput{label} cos") => |f| map(black_box(v), black_box(&mut out), f),
                f64::cos, math::cos;
            &format!("throughput{label} sin_cos") =>
                |f| map2(black_box(v), black_box(&mut out2), f), f64::sin_cos, math::sin_cos;
        }
    }
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    min_of_runs_table();
}
