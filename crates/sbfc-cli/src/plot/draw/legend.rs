//! A panel's header: its title and a centred legend that wraps into rows, at most 40 % of the
//! cell (the entries that do not fit are counted as "+n more").

use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::super::{LineStyle, Panel};
use super::lines::draw_line;
use super::{
    Backend, Canvas, LEGEND, LEGEND_GAP, LEGEND_ROW, LEGEND_SAMPLE, PAD, PANEL_TITLE, SERIES_WIDTH,
    TITLE_ROW, Target, text_width,
};

/// One legend entry: a line sample and its label, `width` pixels in all.
struct Entry<'s> {
    label: &'s str,
    color: RGBColor,
    style: LineStyle,
    width: i32,
}

/// Panel title and legend at the top of `cell`; returns their height.
pub(super) fn draw_header<DB: Backend>(
    cell: &Canvas<DB>,
    p: &Panel,
    colors: &[RGBColor],
    t: Target,
) -> Result<i32> {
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
        draw_row(cell, row, more, y, &font, t)?;
        y += t.px(LEGEND_ROW);
    }
    Ok(y)
}

/// One row of the legend, centred in `cell` at height `y`, with the "+n more" note last.
fn draw_row<DB: Backend>(
    cell: &Canvas<DB>,
    row: &[Entry],
    more: Option<String>,
    y: i32,
    font: &TextStyle,
    t: Target,
) -> Result<()> {
    let w = cell.dim_in_pixel().0 as i32;
    let gap = t.px(LEGEND_GAP);
    let more_w = more.as_ref().map_or(0, |m| gap + text_width(cell, m, font));
    let total: i32 = row.iter().map(|e| e.width + gap).sum::<i32>() - gap + more_w;
    let mid = y + t.px(LEGEND_ROW) / 2;
    let mut x = (w - total).max(0) / 2;
    for e in row.iter() {
        let sample = [(x, mid), (x + t.px(LEGEND_SAMPLE), mid)];
        draw_line(cell, &sample, t.pen(e.color, SERIES_WIDTH + 1), e.style, t)?;
        cell.draw_text(e.label, font, (x + t.px(LEGEND_SAMPLE + 6), mid))?;
        x += e.width + gap;
    }
    if let Some(more) = more {
        cell.draw_text(&more, font, (x, mid))?;
    }
    Ok(())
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

#[cfg(test)]
mod tests {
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
}
