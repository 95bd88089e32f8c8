//! Text on the bitmap, set with the font's real metrics.
//!
//! plotters' ab_glyph renderer puts each glyph's bounding box at the pen position, dropping the
//! side bearing and snapping to whole pixels: letters sit unevenly (`1 5 0`) and combining marks
//! (`T̄`, `q̇`) land beside their letter instead of on it. [`Typeset`] wraps a backend and sets
//! text itself: kerned advances, sub-pixel glyph positions, bearings. Everything else passes
//! through. The box a text is anchored by is plotters' (advance width × size / 1.24), so label
//! areas sized with plotters' estimates still fit.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle,
};

/// Baseline below the top of the anchor box, as a fraction of the size: centres digits and
/// capitals on a `VPos::Center` anchor.
const BASELINE: f32 = 0.716;

/// The embedded DejaVu Sans, regular and bold.
fn fonts() -> &'static Option<(FontRef<'static>, FontRef<'static>)> {
    static FONTS: OnceLock<Option<(FontRef<'static>, FontRef<'static>)>> = OnceLock::new();
    FONTS.get_or_init(|| {
        let regular = FontRef::try_from_slice(dejavu::sans::regular()).ok()?;
        let bold = FontRef::try_from_slice(dejavu::sans::bold()).ok()?;
        Some((regular, bold))
    })
}

/// A backend whose text is set by [`Typeset::draw_text`]; all else goes to the inner backend.
pub(super) struct Typeset<B>(pub B);

impl<B: DrawingBackend> DrawingBackend for Typeset<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_pixel(p, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vertices: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.fill_polygon(vertices, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let color = style.color();
        let Some((regular, bold)) = fonts() else {
            return Err(DrawingErrorKind::FontError(
                "embedded font unreadable".into(),
            ));
        };
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let font = match style.style() {
            FontStyle::Bold => bold,
            _ => regular,
        };
        let scale = PxScale::from(style.size() as f32);
        let scaled = font.as_scaled(scale);

        // Pen positions along the baseline, kerned.
        let mut pen = 0.0f32;
        let mut prev = None;
        let mut glyphs = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(prev) = prev {
                pen += scaled.kern(prev, id);
            }
            glyphs.push((id, pen));
            pen += scaled.h_advance(id);
            prev = Some(id);
        }

        // Anchor box: advance width × size / 1.24, as plotters lays text out.
        let (w, h) = (pen, style.size() as f32 / 1.24);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -w / 2.0,
            HPos::Right => -w,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.0,
            VPos::Center => -h / 2.0,
            VPos::Bottom => -h,
        };
        let baseline = dy + BASELINE * style.size() as f32;
        let transform = style.transform();
        let (width, height) = self.get_size();
        let mut result = Ok(());
        for (id, x) in glyphs {
            let glyph = id.with_scale_and_position(scale, point(dx + x, baseline));
            let Some(outline) = font.outline_glyph(glyph) else {
                continue; // blank, e.g. a space
            };
            let bounds = outline.px_bounds();
            let (x0, y0) = (bounds.min.x as i32, bounds.min.y as i32);
            outline.draw(|x, y, coverage| {
                let (x, y) = transform.transform(x0 + x as i32, y0 + y as i32);
                let (x, y) = (pos.0 + x, pos.1 + y);
                let inside = x >= 0 && y >= 0 && x < width as i32 && y < height as i32;
                if inside && coverage > 0.0 && result.is_ok() {
                    let ink = BackendColor {
                        alpha: color.alpha * f64::from(coverage.min(1.0)),
                        rgb: color.rgb,
                    };
                    result = self.0.draw_pixel((x, y), ink);
                }
            });
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use plotters::prelude::*;
    use plotters::style::text_anchor::Pos;

    use super::*;

    /// First and last column with ink after drawing `text` (size 40) centred at x = 100.
    fn ink_columns(text: &str) -> (usize, usize) {
        let (w, h) = (200usize, 80usize);
        let mut rgb = vec![0u8; w * h * 3];
        {
            let bitmap = BitMapBackend::with_buffer(&mut rgb, (w as u32, h as u32));
            let root = Typeset(bitmap).into_drawing_area();
            root.fill(&WHITE).unwrap();
            let font = FontDesc::new(
                FontFamily::Name(super::super::FONT),
                40.0,
                FontStyle::Normal,
            );
            let style = TextStyle::from(font).pos(Pos::new(HPos::Center, VPos::Center));
            root.draw_text(text, &style, (100, 40)).unwrap();
            root.present().unwrap();
        }
        let inked: Vec<usize> = (0..w)
            .filter(|x| (0..h).any(|y| rgb[(y * w + x) * 3] < 200))
            .collect();
        (inked[0], inked[inked.len() - 1])
    }

    #[test]
    fn text_is_centred_on_its_anchor() {
        let (a, b) = ink_columns("H");
        assert!((a + b).abs_diff(200) <= 3, "ink from {a} to {b}");
        let (a, b) = ink_columns("HHHH");
        assert!((a + b).abs_diff(200) <= 3, "ink from {a} to {b}");
    }

    #[test]
    fn combining_marks_sit_on_their_letter() {
        let (a, b) = ink_columns("q");
        let (c, d) = ink_columns("q\u{307}"); // q̇
        // Same advance, so the same box; the dot must stay over the letter.
        assert!(c >= a && d <= b, "q: {a}..{b}, q̇: {c}..{d}");
    }
}
