//! Drawing a [`Figure`] on a plotters backend.
//!
//! Plotters supplies the canvas, the axis frame and the text rasteriser; the layout (header
//! with title and legend, label areas), the ticks ([`scale`]) and the lines ([`decimate`]) are
//! ours. Lines are mapped to pixels here and drawn in pixel coordinates, so consecutive
//! duplicates can be dropped before they reach the rasteriser.

use anyhow::Result;
use std::ops::Range;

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

// Layout, in pixels.
const TITLE_ROW: i32 = 26;
const LEGEND_ROW: i32 = 22;
const LEGEND_SAMPLE: i32 = 30;
const LEGEND_GAP: i32 = 20;
const PAD: i32 = 8;

const SERIES_WIDTH: u32 = 2;
const TEXT: RGBColor = RGBColor(0x22, 0x22, 0x22);
const AXIS: RGBColor = RGBColor(0x55, 0x55, 0x55);
const ANNOTATION: RGBColor = RGBColor(0x44, 0x44, 0x44);
const GRID: RGBAColor = RGBAColor(0, 0, 0, 0.13);
const GRID_MINOR: RGBAColor = RGBAColor(0, 0, 0, 0.05);
/// Alternating band fills (pale blue, pale sand).
const BAND_FILLS: [RGBColor; 2] = [RGBColor(0xE3, 0xEC, 0xF7), RGBColor(0xF6, 0xEC, 0xDD)];

/// How lines reach the backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stroke {
    /// One element per segment: plotters fills a wide polyline as one even–odd polygon, which
    /// punches holes where a dense line crosses itself.
    Segments,
    /// One element per polyline (SVG strokes it properly and stays compact).
    Paths,
}

type Canvas<DB> = DrawingArea<DB, Shift>;
type Px = (i32, i32);

/// Draws the whole figure on `root`.
pub(super) fn figure<DB>(root: &Canvas<DB>, fig: &Figure, stroke: Stroke) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        let (top, body) = root.split_vertically(FIGURE_TITLE_HEIGHT);
        let (w, h) = top.dim_in_pixel();
        let style = font(FIGURE_TITLE, FontStyle::Bold).pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(&fig.title, &style, (w as i32 / 2, h as i32 / 2 + 2))?;
        body
    };
    let cols = fig.columns.clamp(1, fig.panels.len().max(1));
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let cells = body.split_evenly((rows, cols));
    for (k, (panel, cell)) in fig.panels.iter().zip(&cells).enumerate() {
        draw_panel(root, cell, panel, stroke)
            .map_err(|e| e.context(format!("panel {} ({:?})", k + 1, panel.title)))?;
    }
    Ok(())
}

fn font(size: f64, style: FontStyle) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::Name(FONT), size, style)).color(&TEXT)
}

fn text_width<DB: DrawingBackend>(area: &Canvas<DB>, text: &str, style: &TextStyle) -> i32
where
    DB::ErrorType: 'static,
{
    area.estimate_text_size(text, style)
        .map_or(0, |(w, _)| w as i32)
}

/// One legend entry, laid out in the header.
struct Entry<'s> {
    label: &'s str,
    color: RGBColor,
    style: LineStyle,
    width: i32,
}

fn draw_panel<DB>(root: &Canvas<DB>, cell: &Canvas<DB>, p: &Panel, stroke: Stroke) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let colors = assign_colors(&p.series);
    let (cell_w, cell_h) = cell.dim_in_pixel();
    let (cell_w, cell_h) = (cell_w as i32, cell_h as i32);

    // Header: title, then the legend in centred rows.
    let legend_font = font(LEGEND, FontStyle::Normal);
    let entries: Vec<Entry> = p
        .series
        .iter()
        .zip(&colors)
        .filter(|(s, _)| !s.label.is_empty())
        .map(|(s, &color)| Entry {
            label: &s.label,
            color,
            style: s.style,
            width: LEGEND_SAMPLE + 6 + text_width(cell, &s.label, &legend_font),
        })
        .collect();
    let legend_rows = wrap(&entries, cell_w - 2 * PAD);
    let title_h = if p.title.is_empty() { 0 } else { TITLE_ROW };
    let header = PAD + title_h + LEGEND_ROW * legend_rows.len() as i32;
    if !p.title.is_empty() {
        let style = font(PANEL_TITLE, FontStyle::Bold).pos(Pos::new(HPos::Center, VPos::Top));
        cell.draw_text(&p.title, &style, (cell_w / 2, PAD))?;
    }
    for (r, row) in legend_rows.iter().enumerate() {
        let total: i32 =
            row.iter().map(|e| e.width).sum::<i32>() + LEGEND_GAP * (row.len() as i32 - 1);
        let y = PAD + title_h + LEGEND_ROW * r as i32 + LEGEND_ROW / 2;
        let mut x = (cell_w - total) / 2;
        for e in row.iter() {
            let sample = [(x, y), (x + LEGEND_SAMPLE, y)];
            draw_line(
                cell,
                &sample,
                e.color.stroke_width(SERIES_WIDTH + 1),
                e.style,
                stroke,
            )?;
            let style = legend_font.pos(Pos::new(HPos::Left, VPos::Center));
            cell.draw_text(e.label, &style, (x + LEGEND_SAMPLE + 6, y))?;
            x += e.width + LEGEND_GAP;
        }
    }

    // Ranges and ticks. Tick density needs the plot size, which needs the label widths:
    // estimate the plot size first, then size the label areas from the real labels.
    let x_range = x_range(p);
    let (y_lo, y_hi) = y_range(p);
    let tick_font = font(TICK, FontStyle::Normal);
    let desc_font = font(AXIS_DESC, FontStyle::Normal);
    let est_w = (cell_w - 100).max(50);
    let est_h = (cell_h - header - 60).max(40);
    let xa = Axis::linear(x_range.0, x_range.1, (est_w / 100).max(2) as usize);
    let ya = if p.log_y {
        Axis::log(y_lo, y_hi, (est_h / 40).max(2) as usize)
    } else {
        Axis::linear(y_lo, y_hi, (est_h / 50).max(2) as usize)
    };
    let tick_h = TICK as i32;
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
    let x_area = tick_h + 12 + desc(&p.x_label);
    let y_area = y_tick_w + 14 + desc(&p.y_label);

    let (_, chart_area) = cell.split_vertically(header);
    let mut chart = ChartBuilder::on(&chart_area)
        .margin_top(6)
        .margin_right(24)
        .margin_left(PAD)
        .margin_bottom(4)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(xa.clone(), ya.clone())?;
    let (px_x, px_y) = chart.plotting_area().get_pixel_range();
    let bounds = Bounds {
        x0: xa.lo,
        x1: xa.hi,
        y0: ya.lo,
        y1: ya.hi,
    };

    // Bands under everything else.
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
    mesh.bold_line_style(GRID)
        .light_line_style(GRID_MINOR)
        .axis_style(AXIS)
        .set_all_tick_mark_size(5)
        .label_style(tick_font.clone())
        .axis_desc_style(desc_font)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt);
    if !p.x_label.is_empty() {
        mesh.x_desc(p.x_label.as_str());
    }
    if !p.y_label.is_empty() {
        mesh.y_desc(p.y_label.as_str());
    }
    mesh.draw()?;
    let to_px = |x: f64, y: f64| chart.backend_coord(&(x, y));
    root.draw(&Rectangle::new(
        [(px_x.start, px_y.start), (px_x.end, px_y.end)],
        AXIS.stroke_width(1),
    ))?;

    // Reference lines, then the data on top.
    let ref_style = ANNOTATION.stroke_width(1);
    let hlines: Vec<(i32, &str)> = p
        .hlines
        .iter()
        .map(|h| (Axis::to_plot(p.log_y, h.y), h.label.as_str()))
        .filter(|(y, _)| *y >= ya.lo && *y <= ya.hi)
        .map(|(y, label)| (to_px(xa.lo, y).1, label))
        .collect();
    for &(y, _) in &hlines {
        draw_line(
            root,
            &[(px_x.start, y), (px_x.end, y)],
            ref_style,
            LineStyle::Dashed,
            stroke,
        )?;
    }
    let vlines: Vec<(i32, &str)> = p
        .vlines
        .iter()
        .filter(|v| v.x >= xa.lo && v.x <= xa.hi)
        .map(|v| (to_px(v.x, ya.lo).0, v.label.as_str()))
        .collect();
    for &(x, _) in &vlines {
        draw_line(
            root,
            &[(x, px_y.start), (x, px_y.end)],
            ref_style,
            LineStyle::Dotted,
            stroke,
        )?;
    }

    let columns = (px_x.end - px_x.start).max(1) as usize;
    for (s, color) in p.series.iter().zip(&colors) {
        let style = color.stroke_width(SERIES_WIDTH);
        let fy = |v| Axis::to_plot(p.log_y, v);
        for line in decimate::polylines(s.x, s.y, fy, x_range, columns) {
            for part in decimate::clip(&line, bounds) {
                let mut px: Vec<Px> = part.iter().map(|&(x, y)| to_px(x, y)).collect();
                px.dedup();
                if px.len() == 1 {
                    // An isolated sample: a dot, so it does not vanish.
                    root.draw(&Circle::new(px[0], SERIES_WIDTH, style.filled()))?;
                } else {
                    draw_line(root, &px, style, s.style, stroke)?;
                }
            }
        }
    }

    // Annotation labels last, on a light box so lines do not run through them.
    let note = font(NOTE, FontStyle::Normal);
    let note_h = NOTE as i32;
    let top = px_y.start + 4;
    for b in &p.bands {
        if let Some((a, c)) = visible_band(b.start, b.end, xa.lo, xa.hi) {
            let (a, c) = (to_px(a, ya.lo).0, to_px(c, ya.lo).0);
            if text_width(root, &b.label, &note) + 8 <= c - a {
                let pos = Pos::new(HPos::Center, VPos::Top);
                draw_note(root, &b.label, &note, pos, ((a + c) / 2, top))?;
            }
        }
    }
    let vline_top = if p.bands.is_empty() {
        top
    } else {
        top + note_h + 6
    };
    for &(x, label) in &vlines {
        let right = x + 5 + text_width(root, label, &note) <= px_x.end - 2;
        let (h, x) = if right {
            (HPos::Left, x + 5)
        } else {
            (HPos::Right, x - 5)
        };
        draw_note(root, label, &note, Pos::new(h, VPos::Top), (x, vline_top))?;
    }
    for &(y, label) in &hlines {
        let above = y - note_h - 4 >= px_y.start;
        let (v, y) = if above {
            (VPos::Bottom, y - 3)
        } else {
            (VPos::Top, y + 3)
        };
        draw_note(
            root,
            label,
            &note,
            Pos::new(HPos::Right, v),
            (px_x.end - 6, y),
        )?;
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
        if len >= 0.0 {
            limit.0 + (len * t + 1e-3).floor() as i32
        } else {
            limit.0 + (len * t - 1e-3).ceil() as i32
        }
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

/// Palette colours: explicit indices as asked, the others in palette order skipping those.
pub(super) fn assign_colors(series: &[Series]) -> Vec<RGBColor> {
    let taken: Vec<usize> = series
        .iter()
        .filter_map(|s| s.color.map(|c| c % PALETTE.len()))
        .collect();
    let mut free = (0..PALETTE.len())
        .filter(|c| !taken.contains(c))
        .collect::<Vec<_>>()
        .into_iter()
        .cycle();
    let mut fallback = (0..PALETTE.len()).cycle();
    series
        .iter()
        .map(|s| {
            let c = s.color.map(|c| c % PALETTE.len());
            PALETTE[c
                .or_else(|| free.next())
                .or_else(|| fallback.next())
                .unwrap_or(0)]
        })
        .collect()
}

/// Splits legend entries into rows no wider than `width` (at least one entry per row).
fn wrap<'e, 's>(entries: &'e [Entry<'s>], width: i32) -> Vec<&'e [Entry<'s>]> {
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0);
    for (i, e) in entries.iter().enumerate() {
        let need = if i == start {
            e.width
        } else {
            used + LEGEND_GAP + e.width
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
    style: ShapeStyle,
    dash: LineStyle,
    stroke: Stroke,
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
    match (pattern, stroke) {
        (Some((on, off)), _) => {
            area.draw(&DashedPathElement::new(px.iter().copied(), on, off, style))?
        }
        (None, Stroke::Paths) => area.draw(&PathElement::new(px.to_vec(), style))?,
        (None, Stroke::Segments) => {
            for w in px.windows(2) {
                area.draw(&PathElement::new(w.to_vec(), style))?;
            }
        }
    }
    Ok(())
}

/// Text on a translucent white box, anchored at `at` by `pos`.
fn draw_note<DB>(area: &Canvas<DB>, text: &str, style: &TextStyle, pos: Pos, at: Px) -> Result<()>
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
    let backdrop = WHITE.mix(0.8).filled();
    area.draw(&Rectangle::new(
        [(x0 - 3, y0 - 2), (x0 + w + 3, y0 + h + 2)],
        backdrop,
    ))?;
    area.draw_text(text, &style.pos(pos), at)?;
    Ok(())
}
