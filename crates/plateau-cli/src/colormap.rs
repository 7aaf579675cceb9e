//! The viridis colormap (perceptually uniform, readable in grey scale and by the common forms of
//! colour blindness), sampled at 17 points of the published 256-entry table and interpolated
//! linearly between them.

use crate::canvas::Rgb;

/// `(t, [r, g, b])` anchors of viridis on [0, 1] (entries 0, 16, …, 240, 255 of the table).
const VIRIDIS: [(f64, [f64; 3]); 17] = [
    (0.0 / 255.0, [0.267004, 0.004874, 0.329415]),
    (16.0 / 255.0, [0.282327, 0.094955, 0.417331]),
    (32.0 / 255.0, [0.278826, 0.175490, 0.483397]),
    (48.0 / 255.0, [0.258965, 0.251537, 0.524736]),
    (64.0 / 255.0, [0.229739, 0.322361, 0.545706]),
    (80.0 / 255.0, [0.199430, 0.387607, 0.554642]),
    (96.0 / 255.0, [0.172719, 0.448791, 0.557885]),
    (112.0 / 255.0, [0.149039, 0.508051, 0.557250]),
    (128.0 / 255.0, [0.127568, 0.566949, 0.550556]),
    (144.0 / 255.0, [0.120638, 0.625828, 0.533488]),
    (160.0 / 255.0, [0.157851, 0.683765, 0.501686]),
    (176.0 / 255.0, [0.246070, 0.738910, 0.452024]),
    (192.0 / 255.0, [0.369214, 0.788888, 0.382914]),
    (208.0 / 255.0, [0.515992, 0.831158, 0.294279]),
    (224.0 / 255.0, [0.678489, 0.863742, 0.189503]),
    (240.0 / 255.0, [0.845561, 0.887322, 0.099702]),
    (1.0, [0.993248, 0.906157, 0.143936]),
];

/// The colour shown for a missing (NaN) value.
pub const MISSING: [f64; 3] = [0.62, 0.62, 0.62];

/// Viridis at `t` ∈ [0, 1] (clamped) as linear-ish RGB in [0, 1]; NaN gives [`MISSING`].
pub fn viridis(t: f64) -> [f64; 3] {
    if t.is_nan() {
        return MISSING;
    }
    let t = t.clamp(0.0, 1.0);
    let k = VIRIDIS
        .iter()
        .position(|&(tk, _)| tk >= t)
        .unwrap_or(VIRIDIS.len() - 1)
        .max(1);
    let (t0, c0) = VIRIDIS[k - 1];
    let (t1, c1) = VIRIDIS[k];
    let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    [0, 1, 2].map(|i| c0[i] + s * (c1[i] - c0[i]))
}

/// Converts a colour with channels in [0, 1] to 8 bits.
pub fn to_rgb8(c: [f64; 3]) -> Rgb {
    c.map(|v| {
        // Rounds half up, like `f64::round` on [0, 255] (NaN gives 0), without the library call
        // `round` is on baseline x86-64; `x - t` is exact there.
        let x = v.clamp(0.0, 1.0) * 255.0;
        let t = x as u8;
        if x - t as f64 >= 0.5 {
            t + 1
        } else {
            t
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_points_and_monotone_lightness() {
        assert_eq!(to_rgb8(viridis(0.0)), [68, 1, 84]);
        assert_eq!(to_rgb8(viridis(1.0)), [253, 231, 37]);
        assert_eq!(viridis(f64::NAN), MISSING);
        // Viridis's lightness rises monotonically; a luma proxy does too.
        let luma = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let mut last = -1.0;
        for i in 0..=100 {
            let l = luma(viridis(i as f64 / 100.0));
            assert!(l > last, "luma falls at {i}");
            last = l;
        }
    }
}
