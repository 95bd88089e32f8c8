//! Drawing a [`Figure`] on a plotters backend.
//!
//! Plotters supplies the canvas, the axis frame and the text rasteriser; the layout (a header
//! with title and legend above each chart, label areas sized from the real labels), the ticks
//! ([`scale`]) and the lines ([`decimate`]) are ours. Lines are mapped to pixels here and drawn
//! in pixel coordinates, so consecutive duplicates never reach the rasteriser.
//!
//! All lengths below are in output pixels; a [`Target`] multiplies them by its scale, so the
//! PNG can be drawn at twice its size and averaged down (antialiased lines).

use std::ops::Range;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::decimate::{self, Bounds};
use super::scale::{self, Axis};
use super::{FONT, Figure, LineStyle, PALETTE, Panel, Series};

/// Height of the strip holding the figure title.
pub(super) const FIGURE_TITLE_HEIGHT: u32 = 44;

// Text sizes (plotters' unit: about 1.24 × the em size).
const FIGURE_TITLE: f64 = 26.0;
const PANEL_TITLE: f64 = 20.0;
const AXIS_DESC: f64 = 18.0;
const TICK: f64 = 16.0;
const LEGEND: f64 = 17.0;
const NOTE: f64 = 15.0;

// Layout.
const PAD: i32 = 8;
const TITLE_ROW: i32 = 26;
const LEGEND_ROW: i32 = 22;
const LEGEND_SAMPLE: i32 = 30;
const LEGEND_GAP: i32 = 20;
/// Pixels per labelled tick, at least.
const X_TICK_SPACING: i32 = 80;
const Y_TICK_SPACING: i32 = 45;
const LOG_TICK_SPACING: i32 = 32;

const SERIES_WIDTH: u32 = 2;
const TEXT: RGBColor = RGBColor(0x22, 0x22, 0x22);
const AXIS: RGBColor = RGBColor(0x55, 0x55, 0x55);
const ANNOTATION: RGBColor = RGBColor(0x44, 0x44, 0x44);
const GRID: RGBAColor = RGBAColor(0, 0, 0, 0.12);
const GRID_MINOR: RGBAColor = RGBAColor(0, 0, 0, 0.05);
/// Alternating band fills (pale blue, pale sand).
const BAND_FILLS: [RGBColor; 2] = [RGBColor(0xE3, 0xEC, 0xF7), RGBColor(0xF6, 0xEC, 0xDD)];

/// How lines reach the backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stroke {
    /// One element per segment: plotters fills a wide polyline as one polygon, which tears
    /// into holes and long spikes where a dense line doubles back on itself.
    Segments,
    /// One element per polyline (SVG strokes it properly and stays compact).
    Paths,
}

/// A backend's needs: how much larger than the output it is drawn, and how lines are stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Target {
    pub scale: u32,
    pub stroke: Stroke,
}

impl Target {
    /// Drawn at twice the size, then averaged down 2 × 2.
    pub const PNG: Self = Self {
        scale: 2,
        stroke: Stroke::Segments,
    };
    /// Drawn in half-pixel units, shown at the nominal size.
    pub const SVG: Self = Self {
        scale: 2,
        stroke: Stroke::Paths,
    };

    fn px(self, v: i32) -> i32 {
        v * self.scale as i32
    }

    fn font(self, size: f64, style: FontStyle) -> TextStyle<'static> {
        let desc = FontDesc::new(FontFamily::Name(FONT), size * f64::from(self.scale), style);
        TextStyle::from(desc).color(&TEXT)
    }

    fn pen<C: Color>(self, color: C, width: u32) -> ShapeStyle {
        color.stroke_width(width * self.scale)
    }
}

type Canvas<DB> = DrawingArea<DB, Shift>;
type Px = (i32, i32);

/// Draws the whole figure on `root`, which is `t.scale` × [`Figure::size`].
pub(super) fn figure<DB>(root: &Canvas<DB>, fig: &Figure, t: Target) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        let (top, body) = root.split_vertically(t.px(FIGURE_TITLE_HEIGHT as i32));
        let (w, h) = top.dim_in_pixel();
        let style = t
            .font(FIGURE_TITLE, FontStyle::Bold)
            .pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(&fig.title, &style, (w as i32 / 2, h as i32 / 2 + t.px(2)))?;
        body
    };
    let cols = fig.columns.clamp(1, fig.panels.len().max(1));
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let cells = body.split_evenly((rows, cols));
    for (k, (panel, cell)) in fig.panels.iter().zip(&cells).enumerate() {
        draw_panel(root, cell, panel, t)
            .map_err(|e| e.context(format!("panel {} ({:?})", k + 1, panel.title)))?;
    }
    Ok(())
}

fn text_width<DB>(area: &Canvas<DB>, text: &str, style: &TextStyle) -> i32
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    area.estimate_text_size(text, style)
        .map_or(0, |(w, _)| w as i32)
}

/// A reference line's pixel position (y for an [`HLine`], x for a [`VLine`]) and label.
///
/// [`HLine`]: super::HLine
/// [`VLine`]: super::VLine
type RefLine<'p> = (i32, &'p str);

/// One panel in `cell`; lines are drawn on `root` in absolute pixels.
fn draw_panel<DB>(root: &Canvas<DB>, cell: &Canvas<DB>, p: &Panel, t: Target) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let colors = assign_colors(&p.series);
    let header = draw_header(cell, p, &colors, t)?;
    let (_, area) = cell.split_vertically(header);
    let (w, h) = area.dim_in_pixel();

    // Tick density needs the plot size, which needs the label widths: estimate the plot size
    // first, then size the label areas from the real labels.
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
    let mut chart = ChartBuilder::on(&area)
        .margin_top(t.px(6))
        .margin_right(t.px(24))
        .margin_left(t.px(PAD))
        .margin_bottom(t.px(4))
        .x_label_area_size(t.px(TICK as i32 + 12 + desc(&p.x_label)))
        .y_label_area_size(y_tick_w + t.px(14 + desc(&p.y_label)))
        .build_cartesian_2d(xa.clone(), ya.clone())?;
    let (px_x, px_y) = chart.plotting_area().get_pixel_range();

    // Bands under everything else, then grid and axes.
    for (k, b) in p.bands.iter().enumerate() {
        if let Some((a, c)) = visible_band(b.start, b.end, xa.lo, xa.hi) {
            let corners = [
                chart.backend_coord(&(a, ya.hi)),
                chart.backend_coord(&(c, ya.lo)),
            ];
            let fill = BAND_FILLS[k % BAND_FILLS.len()].filled();
            root.draw(&Rectangle::new(corners, fill))?;
        }
    }
    let x_fmt = |v: &f64| xa.label(*v);
    let y_fmt = |v: &f64| ya.label(*v);
    let mut mesh = chart.configure_mesh();
    mesh.bold_line_style(t.pen(GRID, 1))
        .light_line_style(t.pen(GRID_MINOR, 1))
        .axis_style(t.pen(AXIS, 1))
        .set_all_tick_mark_size(t.px(5))
        .label_style(tick_font)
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

    // Reference lines, then the data on top.
    let to_px = |x: f64, y: f64| chart.backend_coord(&(x, y));
    let hlines: Vec<RefLine> = p
        .hlines
        .iter()
        .map(|h| (Axis::to_plot(p.log_y, h.y), h.label.as_str()))
        .filter(|(y, _)| *y >= ya.lo && *y <= ya.hi)
        .map(|(y, label)| (to_px(xa.lo, y).1, label))
        .collect();
    let vlines: Vec<RefLine> = p
        .vlines
        .iter()
        .filter(|v| v.x >= xa.lo && v.x <= xa.hi)
        .map(|v| (to_px(v.x, ya.lo).0, v.label.as_str()))
        .collect();
    let pen = t.pen(ANNOTATION, 1);
    for &(y, _) in &hlines {
        let line = [(px_x.start, y), (px_x.end, y)];
        draw_line(root, &line, pen, LineStyle::Dashed, t)?;
    }
    for &(x, _) in &vlines {
        let line = [(x, px_y.start), (x, px_y.end)];
        draw_line(root, &line, pen, LineStyle::Dotted, t)?;
    }

    let bounds = Bounds {
        x0: xa.lo,
        x1: xa.hi,
        y0: ya.lo,
        y1: ya.hi,
    };
    // One decimation column per output pixel.
    let columns = ((px_x.end - px_x.start) / t.px(1)).max(1) as usize;
    draw_series(root, p, &colors, bounds, columns, to_px, t)?;

    // Annotation labels last, on a light box so lines do not run through them.
    let plot = (px_x, px_y);
    let bands: Vec<(Range<i32>, &str)> = p
        .bands
        .iter()
        .filter_map(|b| {
            let (a, c) = visible_band(b.start, b.end, xa.lo, xa.hi)?;
            Some((to_px(a, ya.lo).0..to_px(c, ya.lo).0, b.label.as_str()))
        })
        .collect();
    draw_labels(root, plot, &bands, &hlines, &vlines, t)
}

/// The panel's series: decimated to `columns` over the x range of `bounds`, clipped to
/// `bounds`, mapped to pixels by `to_px`.
fn draw_series<DB>(
    root: &Canvas<DB>,
    p: &Panel,
    colors: &[RGBColor],
    bounds: Bounds,
    columns: usize,
    to_px: impl Fn(f64, f64) -> Px,
    t: Target,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let fy = |v| Axis::to_plot(p.log_y, v);
    for (s, &color) in p.series.iter().zip(colors) {
        let pen = t.pen(color, SERIES_WIDTH);
        for line in decimate::polylines(s.x, s.y, fy, (bounds.x0, bounds.x1), columns) {
            for part in decimate::clip(&line, bounds) {
                let mut px: Vec<Px> = part.iter().map(|&(x, y)| to_px(x, y)).collect();
                px.dedup();
                if px.len() == 1 {
                    // An isolated sample: a dot, so it does not vanish.
                    root.draw(&Circle::new(px[0], pen.stroke_width, pen.filled()))?;
                } else {
                    draw_line(root, &px, pen, s.style, t)?;
                }
            }
        }
    }
    Ok(())
}

/// Panel title and legend at the top of `cell`; returns their height.
fn draw_header<DB>(cell: &Canvas<DB>, p: &Panel, colors: &[RGBColor], t: Target) -> Result<i32>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let (w, h) = cell.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let mut y = t.px(PAD);
    if !p.title.is_empty() {
        let style = t
            .font(PANEL_TITLE, FontStyle::Bold)
            .pos(Pos::new(HPos::Center, VPos::Top));
        cell.draw_text(&p.title, &style, (w / 2, y))?;
        y += t.px(TITLE_ROW);
    }

    let font = t
        .font(LEGEND, FontStyle::Normal)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let entries: Vec<Entry> = p
        .series
        .iter()
        .zip(colors)
        .filter(|(s, _)| !s.label.is_empty())
        .map(|(s, &color)| Entry {
            label: &s.label,
            color,
            style: s.style,
            width: t.px(LEGEND_SAMPLE + 6) + text_width(cell, &s.label, &font),
        })
        .collect();
    let gap = t.px(LEGEND_GAP);
    let rows = wrap(&entries, w - t.px(2 * PAD), gap);
    // The header takes at most 40 % of the cell; the entries that do not fit are counted.
    let room = ((h * 2 / 5 - y) / t.px(LEGEND_ROW)).max(1) as usize;
    let shown = rows.len().min(room);
    let hidden: usize = rows[shown..].iter().map(|r| r.len()).sum();
    for (r, row) in rows[..shown].iter().enumerate() {
        let more = (r + 1 == shown && hidden > 0).then(|| format!("+{hidden} more"));
        let more_w = more
            .as_ref()
            .map_or(0, |m| gap + text_width(cell, m, &font));
        let total: i32 = row.iter().map(|e| e.width + gap).sum::<i32>() - gap + more_w;
        let mid = y + t.px(LEGEND_ROW) / 2;
        let mut x = (w - total).max(0) / 2;
        for e in row.iter() {
            let sample = [(x, mid), (x + t.px(LEGEND_SAMPLE), mid)];
            draw_line(cell, &sample, t.pen(e.color, SERIES_WIDTH + 1), e.style, t)?;
            cell.draw_text(e.label, &font, (x + t.px(LEGEND_SAMPLE + 6), mid))?;
            x += e.width + gap;
        }
        if let Some(more) = more {
            cell.draw_text(&more, &font, (x, mid))?;
        }
        y += t.px(LEGEND_ROW);
    }
    Ok(y)
}

/// One legend entry: a line sample and its label, `width` pixels in all.
struct Entry<'s> {
    label: &'s str,
    color: RGBColor,
    style: LineStyle,
    width: i32,
}

/// Band labels along the top of the plot (where they fit), vertical-line labels below them,
/// horizontal-line labels at the right end, above the line where there is room.
fn draw_labels<DB>(
    root: &Canvas<DB>,
    (px_x, px_y): (Range<i32>, Range<i32>),
    bands: &[(Range<i32>, &str)],
    hlines: &[RefLine],
    vlines: &[RefLine],
    t: Target,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let note = t.font(NOTE, FontStyle::Normal);
    let note_h = t.px(NOTE as i32);
    let top = px_y.start + t.px(4);
    for (span, label) in bands {
        if text_width(root, label, &note) + t.px(8) <= span.end - span.start {
            let at = ((span.start + span.end) / 2, top);
            draw_note(root, label, &note, Pos::new(HPos::Center, VPos::Top), at, t)?;
        }
    }
    let top = if bands.is_empty() {
        top
    } else {
        top + note_h + t.px(6)
    };
    // Each label goes right of its line (left at the right edge), in the first row where it
    // does not overlap an earlier one.
    let mut rows: Vec<i32> = Vec::new(); // right end of the last label in each row
    let mut sorted = vlines.to_vec();
    sorted.sort_by_key(|&(x, _)| x);
    for (x, label) in sorted {
        let (gap, width) = (t.px(5), text_width(root, label, &note));
        let (h, x0, x) = if x + gap + width <= px_x.end - t.px(2) {
            (HPos::Left, x + gap, x + gap)
        } else {
            (HPos::Right, x - gap - width, x - gap)
        };
        let row = rows.iter().position(|&end| end < x0).unwrap_or(rows.len());
        if row == rows.len() {
            rows.push(0);
        }
        rows[row] = x0 + width + t.px(6);
        let y = top + row as i32 * (note_h + t.px(6));
        draw_note(root, label, &note, Pos::new(h, VPos::Top), (x, y), t)?;
    }
    for &(y, label) in hlines {
        let gap = t.px(3);
        let (v, y) = if y - note_h - gap >= px_y.start {
            (VPos::Bottom, y - gap)
        } else {
            (VPos::Top, y + gap)
        };
        let at = (px_x.end - t.px(6), y);
        draw_note(root, label, &note, Pos::new(HPos::Right, v), at, t)?;
    }
    Ok(())
}

/// Our axes drive plotters' coordinates: the same linear mapping as its `f64` ranges, with
/// our ticks as bold (labelled) and light grid lines.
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

/// The part of band `[start, end]` within `[lo, hi]`, if any.
fn visible_band(start: f64, end: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    let (a, c) = (start.min(end).max(lo), end.max(start).min(hi));
    (a < c).then_some((a, c))
}

/// Palette colours: explicit indices as asked, the others in palette order skipping those
/// (cycling through all colours once every one is taken).
pub(super) fn assign_colors(series: &[Series]) -> Vec<RGBColor> {
    let n = PALETTE.len();
    let taken: Vec<usize> = series
        .iter()
        .filter_map(|s| s.color)
        .map(|c| c % n)
        .collect();
    let free: Vec<usize> = (0..n).filter(|c| !taken.contains(c)).collect();
    let mut next = 0;
    series
        .iter()
        .map(|s| {
            let index = s.color.unwrap_or_else(|| {
                next += 1;
                free.get((next - 1) % free.len().max(1))
                    .copied()
                    .unwrap_or(next - 1)
            });
            let (r, g, b) = PALETTE[index % n];
            RGBColor(r, g, b)
        })
        .collect()
}

/// Splits legend entries into rows no wider than `width`, `gap` apart (at least one entry
/// per row).
fn wrap<'e, 's>(entries: &'e [Entry<'s>], width: i32, gap: i32) -> Vec<&'e [Entry<'s>]> {
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0);
    for (i, e) in entries.iter().enumerate() {
        let need = if i == start {
            e.width
        } else {
            used + gap + e.width
        };
        if i > start && need > width {
            rows.push(&entries[start..i]);
            (start, used) = (i, e.width);
        } else {
            used = need;
        }
    }
    if start < entries.len() {
        rows.push(&entries[start..]);
    }
    rows
}

/// Strokes a pixel polyline in the given dash pattern.
fn draw_line<DB>(
    area: &Canvas<DB>,
    px: &[Px],
    pen: ShapeStyle,
    dash: LineStyle,
    t: Target,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let pattern = match dash {
        LineStyle::Solid => None,
        LineStyle::Dashed => Some((9, 5)),
        LineStyle::Dotted => Some((2, 4)),
    };
    match (pattern, t.stroke) {
        (Some((on, off)), _) => {
            let dashes = DashedPathElement::new(px.iter().copied(), t.px(on), t.px(off), pen);
            area.draw(&dashes)?
        }
        (None, Stroke::Paths) => area.draw(&PathElement::new(px.to_vec(), pen))?,
        (None, Stroke::Segments) => {
            for w in px.windows(2) {
                area.draw(&PathElement::new(w.to_vec(), pen))?;
            }
        }
    }
    Ok(())
}

/// Text on a translucent white box, anchored at `at` by `pos`.
fn draw_note<DB>(
    area: &Canvas<DB>,
    text: &str,
    style: &TextStyle,
    pos: Pos,
    at: Px,
    t: Target,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    if text.is_empty() {
        return Ok(());
    }
    let (w, h) = area.estimate_text_size(text, style)?;
    let (w, h) = (w as i32, h as i32);
    let x0 = match pos.h_pos {
        HPos::Left => at.0,
        HPos::Center => at.0 - w / 2,
        HPos::Right => at.0 - w,
    };
    let y0 = match pos.v_pos {
        VPos::Top => at.1,
        VPos::Center => at.1 - h / 2,
        VPos::Bottom => at.1 - h,
    };
    let (mx, my) = (t.px(3), t.px(2));
    let backdrop = [(x0 - mx, y0 - my), (x0 + w + mx, y0 + h + my)];
    area.draw(&Rectangle::new(backdrop, WHITE.mix(0.8).filled()))?;
    area.draw_text(text, &style.pos(pos), at)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use plotters::coord::types::RangedCoordf64;

    use super::*;

    #[test]
    fn legend_rows_wrap_at_the_width_and_keep_at_least_one_entry() {
        let entry = |width| Entry {
            label: "",
            color: BLACK,
            style: LineStyle::Solid,
            width,
        };
        let entries: Vec<Entry> = [100, 100, 100, 500, 50].into_iter().map(entry).collect();
        let rows: Vec<usize> = wrap(&entries, 330, 10).iter().map(|r| r.len()).collect();
        assert_eq!(rows, [3, 1, 1]); // 100+10+100+10+100 = 320 fits; 500 alone overflows
        assert!(wrap(&[], 330, 10).is_empty());
    }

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
