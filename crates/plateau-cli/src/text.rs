//! Text for plots and colour bars, drawn with an embedded subset of DejaVu Sans
//! (`assets/DejaVuSans-subset.ttf`, licence in `assets/DejaVuSans-LICENSE.txt`), so output never
//! depends on fonts installed on the machine.

use std::sync::LazyLock;

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

use crate::canvas::{Image, Rgb};

static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");

/// The embedded font, or `None` if it could not be parsed (text is then left out, never a panic).
static FONT: LazyLock<Option<FontRef<'static>>> =
    LazyLock::new(|| FontRef::try_from_slice(FONT_BYTES).ok());

/// Horizontal anchor of a text run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HAlign {
    /// `x` is the left end.
    Left,
    /// `x` is the centre.
    Center,
    /// `x` is the right end.
    Right,
}

/// Vertical anchor of a text run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VAlign {
    /// `y` is the top of the ascender.
    Top,
    /// `y` is the middle of the digits' height.
    Middle,
    /// `y` is the baseline.
    Baseline,
    /// `y` is the bottom of the descender.
    Bottom,
}

/// Width in pixels of `s` at font size `size` (pixels per em).
pub fn text_width(s: &str, size: f64) -> f64 {
    let Some(font) = FONT.as_ref() else {
        return 0.0;
    };
    let sf = font.as_scaled(PxScale::from(size as f32));
    let mut w = 0.0f32;
    let mut prev = None;
    for c in s.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            w += sf.kern(p, id);
        }
        w += sf.h_advance(id);
        prev = Some(id);
    }
    w as f64
}

/// Draws `s` anchored at `(x, y)` in colour `rgb`.
#[allow(clippy::too_many_arguments)]
pub fn draw_text(
    img: &mut Image,
    s: &str,
    x: f64,
    y: f64,
    size: f64,
    rgb: Rgb,
    h: HAlign,
    v: VAlign,
) {
    draw(img, s, x, y, size, rgb, h, v, false);
}

/// Draws `s` rotated a quarter turn counter-clockwise (reading bottom to top), centred on
/// `(x, y)`; for vertical axis titles.
pub fn draw_text_vertical(img: &mut Image, s: &str, x: f64, y: f64, size: f64, rgb: Rgb) {
    draw(
        img,
        s,
        x,
        y,
        size,
        rgb,
        HAlign::Center,
        VAlign::Middle,
        true,
    );
}

#[allow(clippy::too_many_arguments)]
fn draw(
    img: &mut Image,
    s: &str,
    x: f64,
    y: f64,
    size: f64,
    rgb: Rgb,
    h: HAlign,
    v: VAlign,
    vertical: bool,
) {
    let Some(font) = FONT.as_ref() else {
        return;
    };
    let scale = PxScale::from(size as f32);
    let sf = font.as_scaled(scale);
    let width = text_width(s, size);
    let (ascent, descent) = (sf.ascent() as f64, sf.descent() as f64);
    // Offsets along the text direction (u) and across it (w, downwards), from the anchor.
    let u0 = match h {
        HAlign::Left => 0.0,
        HAlign::Center => -0.5 * width,
        HAlign::Right => -width,
    };
    let baseline = match v {
        VAlign::Top => ascent,
        VAlign::Middle => 0.36 * size,
        VAlign::Baseline => 0.0,
        VAlign::Bottom => descent,
    };
    let mut caret = 0.0f32;
    let mut prev = None;
    for c in s.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            caret += sf.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(caret, 0.0));
        caret += sf.h_advance(id);
        prev = Some(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, cov| {
            let u = u0 + b.min.x as f64 + gx as f64;
            let w = baseline + b.min.y as f64 + gy as f64;
            let (px, py) = if vertical {
                (x + w, y - u)
            } else {
                (x + u, y + w)
            };
            img.blend(px.floor() as i64, py.floor() as i64, rgb, cov as f64);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_font_loads_and_text_has_ink() {
        assert!(FONT.is_some());
        assert!(text_width("0.5", 12.0) > 10.0);
        let mut img = Image::new(60, 20, [255, 255, 255]);
        draw_text(
            &mut img,
            "1e-3 α",
            2.0,
            10.0,
            12.0,
            [0, 0, 0],
            HAlign::Left,
            VAlign::Middle,
        );
        let dark = img.pixels.chunks(4).filter(|p| p[0] < 128).count();
        assert!(dark > 20, "{dark} dark pixels");
    }
}
