//! From raw samples to the few polylines worth drawing.
//!
//! 1. [`polylines`] splits a series at non-finite points (gaps) and, when `x` is sorted and
//!    there are many more samples than pixel columns, keeps per column only the first, lowest,
//!    highest and last sample, in their original order. The drawn line then touches exactly the
//!    pixels the full series would (spikes survive), from at most four points per column.
//! 2. [`clip`] cuts each polyline to the visible box, so nothing is drawn over the axes when a
//!    fixed `y_range` hides part of the data.

/// A connected run of points, in plotting units.
pub(super) type Polyline = Vec<(f64, f64)>;

/// The visible box `[x0, x1] × [y0, y1]`, in plotting units.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bounds {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

/// Samples `(x[i], fy(y[i]))` split at non-finite points and decimated to `columns` pixel
/// columns over `x0..x1` (see the module docs). `x` and `y` have equal lengths.
pub(super) fn polylines(
    x: &[f64],
    y: &[f64],
    fy: impl Fn(f64) -> f64,
    (x0, x1): (f64, f64),
    columns: usize,
) -> Vec<Polyline> {
    debug_assert_eq!(x.len(), y.len());
    let sorted = x.iter().filter(|v| v.is_finite()).is_sorted();
    let decimate = sorted && columns > 0 && x.len() > 4 * columns && x1 > x0;
    let per_unit = columns as f64 / (x1 - x0);

    let mut out = Vec::new();
    let mut line = Polyline::new();
    let mut column: Option<Column> = None;
    for (i, (&xi, &yi)) in x.iter().zip(y).enumerate() {
        let yi = fy(yi);
        if !(xi.is_finite() && yi.is_finite()) {
            if let Some(c) = column.take() {
                c.flush(&mut line);
            }
            if !line.is_empty() {
                out.push(std::mem::take(&mut line));
            }
        } else if !decimate {
            line.push((xi, yi));
        } else {
            let col = ((xi - x0) * per_unit).floor() as i64;
            let p = Sample { i, x: xi, y: yi };
            match &mut column {
                Some(c) if c.col == col => c.add(p),
                _ => {
                    if let Some(c) = column.replace(Column::new(col, p)) {
                        c.flush(&mut line);
                    }
                }
            }
        }
    }
    if let Some(c) = column {
        c.flush(&mut line);
    }
    if !line.is_empty() {
        out.push(line);
    }
    out
}

#[derive(Debug, Clone, Copy)]
struct Sample {
    i: usize,
    x: f64,
    y: f64,
}

/// The samples of one pixel column that shape the drawn line.
struct Column {
    col: i64,
    first: Sample,
    min: Sample,
    max: Sample,
    last: Sample,
}

impl Column {
    fn new(col: i64, p: Sample) -> Self {
        Self {
            col,
            first: p,
            min: p,
            max: p,
            last: p,
        }
    }

    fn add(&mut self, p: Sample) {
        if p.y < self.min.y {
            self.min = p;
        }
        if p.y > self.max.y {
            self.max = p;
        }
        self.last = p;
    }

    /// Appends the column's distinct samples to `line` in their original order.
    fn flush(self, line: &mut Polyline) {
        let mut keep = [self.first, self.min, self.max, self.last];
        keep.sort_by_key(|p| p.i);
        let mut prev = None;
        for p in keep {
            if prev != Some(p.i) {
                line.push((p.x, p.y));
                prev = Some(p.i);
            }
        }
    }
}

/// The parts of `line` inside `b`. A single point is kept if it lies inside.
pub(super) fn clip(line: &[(f64, f64)], b: Bounds) -> Vec<Polyline> {
    let inside = |&(x, y): &(f64, f64)| x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1;
    if line.len() == 1 {
        return if inside(&line[0]) {
            vec![line.to_vec()]
        } else {
            Vec::new()
        };
    }
    let mut out = Vec::new();
    let mut run = Polyline::new();
    for w in line.windows(2) {
        match clip_segment(w[0], w[1], b) {
            None => {
                if !run.is_empty() {
                    out.push(std::mem::take(&mut run));
                }
            }
            Some((p, q)) => {
                if run.last() != Some(&p) {
                    if !run.is_empty() {
                        out.push(std::mem::take(&mut run));
                    }
                    run.push(p);
                }
                run.push(q);
                if q != w[1] {
                    out.push(std::mem::take(&mut run));
                }
            }
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Liang–Barsky: the part of segment `p–q` inside `b`, if any. Unclipped ends are returned
/// bit-for-bit, so consecutive segments still join.
fn clip_segment(p: (f64, f64), q: (f64, f64), b: Bounds) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    if !(dx.is_finite() && dy.is_finite()) {
        return None; // from near f64::MAX to near f64::MIN: nothing sensible to draw
    }
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (den, num) in [
        (-dx, p.0 - b.x0),
        (dx, b.x1 - p.0),
        (-dy, p.1 - b.y0),
        (dy, b.y1 - p.1),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (p.0 + t * dx, p.1 + t * dy);
    let a = if t0 == 0.0 { p } else { at(t0) };
    let c = if t1 == 1.0 { q } else { at(t1) };
    Some((a, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: Bounds = Bounds {
        x0: 0.0,
        x1: 10.0,
        y0: -1.0,
        y1: 1.0,
    };

    #[test]
    fn short_series_pass_through_and_split_at_non_finite_points() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0];
        let y = [0.0, 1.0, f64::NAN, 3.0, f64::INFINITY, 5.0, 6.0];
        let lines = polylines(&x, &y, |v| v, (0.0, 6.0), 100);
        assert_eq!(
            lines,
            [
                vec![(0.0, 0.0), (1.0, 1.0)],
                vec![(3.0, 3.0)],
                vec![(6.0, 6.0)]
            ]
        );
        assert!(polylines(&[], &[], |v| v, (0.0, 1.0), 100).is_empty());
    }

    #[test]
    fn long_series_keep_at_most_four_points_per_column_and_every_extreme() {
        let n = 300_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
        let mut y: Vec<f64> = x.iter().map(|t| (7.0 * t).sin()).collect();
        y[123_457] = 50.0; // a one-sample spike
        y[200_001] = -40.0;
        let lines = polylines(&x, &y, |v| v, (0.0, 30.0), 800);
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert!(line.len() <= 4 * 801, "{} points", line.len());
        assert!(line.contains(&(x[123_457], 50.0)));
        assert!(line.contains(&(x[200_001], -40.0)));
        assert_eq!(line.first(), Some(&(0.0, 0.0)));
        assert_eq!(line.last(), Some(&(x[n - 1], y[n - 1])));
        assert!(line.windows(2).all(|w| w[0].0 <= w[1].0), "order kept");
    }

    #[test]
    fn unsorted_x_is_not_decimated() {
        let x: Vec<f64> = (0..1000).map(|i| ((i * 37) % 1000) as f64).collect();
        let lines = polylines(&x, &x, |v| v, (0.0, 1000.0), 10);
        assert_eq!(lines[0].len(), 1000);
    }

    #[test]
    fn clipping_cuts_lines_at_the_box_and_splits_where_they_leave_it() {
        let line = [(0.0, 0.0), (2.0, 2.0), (4.0, 0.0), (5.0, 0.5)];
        let parts = clip(&line, B);
        assert_eq!(
            parts,
            [
                vec![(0.0, 0.0), (1.0, 1.0)],
                vec![(3.0, 1.0), (4.0, 0.0), (5.0, 0.5)]
            ]
        );
        assert!(clip(&[(0.0, 5.0), (10.0, 5.0)], B).is_empty());
        assert_eq!(clip(&[(1.0, 0.0)], B), [vec![(1.0, 0.0)]]);
        assert!(clip(&[(1.0, 3.0)], B).is_empty());
    }
}
