//! The axes of a panel: our ticks ([`scale`](super::super::scale)) drive plotters'
//! coordinates, label areas sized from the real tick labels, grid lines and the frame.

use std::ops::Range;

use anyhow::Result;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;

use super::super::Panel;
use super::super::scale::{self, Axis};
use super::{
    AXIS, AXIS_DESC, Backend, Canvas, GRID, GRID_MINOR, LOG_TICK_SPACING, PAD, Plot, TICK, Target,
    X_TICK_SPACING, Y_TICK_SPACING, text_width,
};

/// A panel's chart: plotters' frame on our axes.
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

/// The x and y axes of `p`, as many ticks as fit `area`. Tick density needs the plot size,
/// which needs the label widths: the plot size is estimated here from fixed reserves, and
/// [`chart`] then sizes the label areas from the real labels.
pub(super) fn ticks<DB: Backend>(area: &Canvas<DB>, p: &Panel, t: Target) -> (Axis, Axis) {
    let (w, h) = area.dim_in_pixel();
    let x_range = x_range(p);
    let (y_lo, y_hi) = y_range(p);
    let per = |len: u32, reserved: i32, spacing: i32| {
        ((len as i32 - t.px(reserved)) / t.px(spacing)).max(2) as usize
    };
    let xa = Axis::linear(x_range.0, x_range.1, per(w, 100, X_TICK_SPACING));
    let ya = if p.log_y {
        Axis::log(y_lo, y_hi, per(h, 60, LOG_TICK_SPACING))
    } else {
        Axis::linear(y_lo, y_hi, per(h, 60, Y_TICK_SPACING))
    };
    (xa, ya)
}

/// The chart in `area` with margins and label areas that fit the widest y tick label (text
/// measured on `cell`) and the axis descriptions.
pub(super) fn chart<'a, DB: Backend>(
    cell: &Canvas<DB>,
    area: &'a Canvas<DB>,
    p: &Panel,
    (xa, ya): (&Axis, &Axis),
    t: Target,
) -> Result<Chart<'a, DB>> {
    let tick_font = t.font(TICK, FontStyle::Normal);
    let y_tick_w = ya
        .major
        .iter()
        .map(|&v| text_width(cell, &ya.label(v), &tick_font))
        .max()
        .unwrap_or(0);
    let desc = |s: &str| {
        if s.is_empty() {
            0
        } else {
            AXIS_DESC as i32 + 8
        }
    };
    let chart = ChartBuilder::on(area)
        .margin_top(t.px(6))
        .margin_right(t.px(24))
        .margin_left(t.px(PAD))
        .margin_bottom(t.px(4))
        .x_label_area_size(t.px(TICK as i32 + 12 + desc(&p.x_label)))
        .y_label_area_size(y_tick_w + t.px(14 + desc(&p.y_label)))
        .build_cartesian_2d(xa.clone(), ya.clone())?;
    Ok(chart)
}

/// Grid lines (labelled ticks bold, the others light), tick labels and axis descriptions,
/// then the frame around the plot, drawn on `root`.
pub(super) fn draw_mesh<DB: Backend>(
    root: &Canvas<DB>,
    chart: &mut Chart<DB>,
    p: &Panel,
    (xa, ya): (&Axis, &Axis),
    (px_x, px_y): &Plot,
    t: Target,
) -> Result<()> {
    let x_fmt = |v: &f64| xa.label(*v);
    let y_fmt = |v: &f64| ya.label(*v);
    let mut mesh = chart.configure_mesh();
    mesh.bold_line_style(t.pen(GRID, 1))
        .light_line_style(t.pen(GRID_MINOR, 1))
        .axis_style(t.pen(AXIS, 1))
        .set_all_tick_mark_size(t.px(5))
        .label_style(t.font(TICK, FontStyle::Normal))
        .axis_desc_style(t.font(AXIS_DESC, FontStyle::Normal))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt);
    if !p.x_label.is_empty() {
        mesh.x_desc(p.x_label.as_str());
    }
    if !p.y_label.is_empty() {
        mesh.y_desc(p.y_label.as_str());
    }
    mesh.draw()?;
    let frame = [(px_x.start, px_y.start), (px_x.end, px_y.end)];
    root.draw(&Rectangle::new(frame, t.pen(AXIS, 1)))?;
    Ok(())
}

/// Our axes drive plotters' coordinates: the same linear mapping as its `f64` ranges
/// ([`RangedCoordf64`](plotters::coord::types::RangedCoordf64)), with our ticks as bold (labelled) and light grid lines.
impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        let len = f64::from(limit.1 - limit.0);
        let offset = if len >= 0.0 {
            (len * t + 1e-3).floor()
        } else {
            (len * t - 1e-3).ceil()
        };
        // Far outside values (only ever clipped away) must not overflow.
        limit.0 + offset.clamp(-1e7, 1e7) as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// The x range: the finite samples' extent, else the annotations', else `0..1`.
fn x_range(p: &Panel) -> (f64, f64) {
    let data = p.series.iter().flat_map(|s| s.x.iter().copied());
    if scale::extent(data.clone()).is_some() {
        return scale::auto_linear(data, false, (0.0, 1.0));
    }
    let notes = p
        .vlines
        .iter()
        .map(|v| v.x)
        .chain(p.bands.iter().flat_map(|b| [b.start, b.end]));
    scale::auto_linear(notes, false, (0.0, 1.0))
}

/// The y range in plotting units (see [`Panel`]).
fn y_range(p: &Panel) -> (f64, f64) {
    if let Some((lo, hi)) = p.y_range {
        return (Axis::to_plot(p.log_y, lo), Axis::to_plot(p.log_y, hi));
    }
    let values = p
        .series
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .chain(p.hlines.iter().map(|h| h.y));
    if p.log_y {
        scale::auto_log(values)
    } else {
        scale::auto_linear(values, true, (0.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use plotters::coord::types::RangedCoordf64;

    use super::*;

    #[test]
    fn axis_mapping_matches_plotters_and_saturates() {
        let a = Axis::linear(0.0, 10.0, 5);
        assert_eq!(a.map(&0.0, (100, 300)), 100);
        assert_eq!(a.map(&5.0, (100, 300)), 200);
        assert_eq!(a.map(&10.0, (300, 100)), 100); // y axes run upwards
        assert_eq!(a.map(&1e300, (100, 300)), 100 + 10_000_000);
        let plotters: RangedCoordf64 = (0.0..10.0).into();
        assert_eq!(a.map(&3.3, (7, 512)), plotters.map(&3.3, (7, 512)));
    }
}
