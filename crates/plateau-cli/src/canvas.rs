//! An RGBA8 raster image with the few drawing primitives the renderer and the plots share:
//! alpha blending, filled rectangles, anti-aliased thick line segments and PNG encoding.

/// An sRGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// A row-major RGBA8 image (4 bytes per pixel, top row first).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes: R, G, B, A for each pixel.
    pub pixels: Vec<u8>,
}

impl Image {
    /// An opaque image filled with `background`.
    pub fn new(width: u32, height: u32, background: Rgb) -> Image {
        let n = width as usize * height as usize;
        let mut pixels = Vec::with_capacity(n * 4);
        for _ in 0..n {
            pixels.extend_from_slice(&[background[0], background[1], background[2], 255]);
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// The RGBA value at `(x, y)`, or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        Some([
            self.pixels[i],
            self.pixels[i + 1],
            self.pixels[i + 2],
            self.pixels[i + 3],
        ])
    }

    /// Blends `rgb` over the pixel at `(x, y)` with opacity `alpha` ∈ [0, 1]; outside pixels are
    /// ignored.
    pub fn blend(&mut self, x: i64, y: i64, rgb: Rgb, alpha: f64) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        if a <= 0.0 {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        for (px, &c) in self.pixels[i..i + 3].iter_mut().zip(&rgb) {
            let old = *px as f64;
            *px = (old + (c as f64 - old) * a).round() as u8;
        }
        self.pixels[i + 3] = 255;
    }

    /// Fills the pixels with `x0 <= x < x1`, `y0 <= y < y1` (clipped to the image).
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, rgb: Rgb) {
        for y in y0.max(0)..y1.min(self.height as i64) {
            for x in x0.max(0)..x1.min(self.width as i64) {
                self.blend(x, y, rgb, 1.0);
            }
        }
    }

    /// Draws the segment from `(x0, y0)` to `(x1, y1)` (pixel centres are at half-integers)
    /// `width` pixels wide, with coverage-based anti-aliasing and round caps.
    pub fn line(&mut self, p0: [f64; 2], p1: [f64; 2], width: f64, rgb: Rgb, alpha: f64) {
        if !(p0.iter().chain(&p1).all(|v| v.is_finite())) {
            return;
        }
        let half = 0.5 * width.max(0.0);
        let pad = half + 1.0;
        let xmin = (p0[0].min(p1[0]) - pad).floor().max(0.0) as i64;
        let xmax = (p0[0].max(p1[0]) + pad).ceil().min(self.width as f64) as i64;
        let ymin = (p0[1].min(p1[1]) - pad).floor().max(0.0) as i64;
        let ymax = (p0[1].max(p1[1]) + pad).ceil().min(self.height as f64) as i64;
        for y in ymin..ymax {
            for x in xmin..xmax {
                let c = [x as f64 + 0.5, y as f64 + 0.5];
                let d = segment_distance(c, p0, p1);
                let cov = (half + 0.5 - d).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.blend(x, y, rgb, cov * alpha);
                }
            }
        }
    }

    /// Draws a filled disc of radius `r` centred at `c`, anti-aliased.
    pub fn disc(&mut self, c: [f64; 2], r: f64, rgb: Rgb) {
        self.line(c, c, 2.0 * r, rgb, 1.0);
    }

    /// Encodes the image as an 8-bit RGBA PNG.
    ///
    /// Fast deflate with a filter chosen per row: an 800×600 rendering encodes in about 1.5 ms
    /// instead of about 30 ms with the default deflate level, into a file about 1.5 times larger.
    ///
    /// # Errors
    /// Only if the `png` encoder rejects the image (it does not for a consistent `Image`).
    pub fn to_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
            let mut w = enc.write_header()?;
            w.write_image_data(&self.pixels)?;
        }
        Ok(out)
    }
}

/// Distance from `p` to the segment `a`–`b`.
pub fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
    (qx * qx + qy * qy).sqrt()
}

/// Parses `WxH` (e.g. `800x600`) into a size with both sides in `1..=max`.
///
/// # Errors
/// A message naming the bad part.
pub fn parse_size(s: &str, max: u32) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("size {s:?} is not of the form WIDTHxHEIGHT, e.g. 800x600"))?;
    let side = |v: &str, name: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("the {name} {v:?} in size {s:?} is not a whole number"))?;
        if n == 0 || n > max {
            return Err(format!(
                "the {name} in size {s:?} must be between 1 and {max} pixels"
            ));
        }
        Ok(n)
    };
    Ok((side(w, "width")?, side(h, "height")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_reject_zero() {
        assert_eq!(parse_size("320x240", 100_000), Ok((320, 240)));
        assert!(parse_size("0x10", 100).unwrap_err().contains("between 1"));
        assert!(parse_size("10", 100).is_err());
        assert!(parse_size("ax3", 100).is_err());
        assert!(parse_size("200x200", 100).is_err());
    }

    #[test]
    fn a_line_covers_the_pixels_it_crosses() {
        let mut img = Image::new(10, 10, [255, 255, 255]);
        img.line([0.0, 5.0], [10.0, 5.0], 2.0, [0, 0, 0], 1.0);
        assert_eq!(img.pixel(3, 4), Some([0, 0, 0, 255]));
        assert_eq!(img.pixel(3, 5), Some([0, 0, 0, 255]));
        assert_eq!(img.pixel(3, 8), Some([255, 255, 255, 255]));
    }

    #[test]
    fn png_round_trips() {
        let img = Image::new(7, 3, [10, 20, 30]);
        let bytes = img.to_png().unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (7, 3));
        assert_eq!(&buf[..4], &[10, 20, 30, 255]);
    }
}
