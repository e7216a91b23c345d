//! Colours: the series palette, the band shades and the heat-map colour maps.

use plotters::style::RGBColor;

/// Series palette (matplotlib's "tab10"); a colour index wraps around modulo its length.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Shades for the x bands, drawn translucent; the n-th band takes the n-th shade.
const BAND_SHADES: [RGBColor; 5] = [
    RGBColor(255, 190, 80),
    RGBColor(110, 200, 120),
    RGBColor(110, 150, 230),
    RGBColor(200, 130, 220),
    RGBColor(150, 150, 150),
];

/// Viridis, nine evenly spaced stops from low to high.
const VIRIDIS: [RGBColor; 9] = [
    RGBColor(0x44, 0x01, 0x54),
    RGBColor(0x47, 0x2c, 0x7a),
    RGBColor(0x3b, 0x51, 0x8b),
    RGBColor(0x2c, 0x71, 0x8e),
    RGBColor(0x21, 0x90, 0x8d),
    RGBColor(0x27, 0xad, 0x81),
    RGBColor(0x5c, 0xc8, 0x63),
    RGBColor(0xaa, 0xdc, 0x32),
    RGBColor(0xfd, 0xe7, 0x25),
];

/// ColorBrewer RdBu reversed: blue (negative) through near-white (zero) to red (positive).
const BLUE_WHITE_RED: [RGBColor; 9] = [
    RGBColor(0x21, 0x66, 0xac),
    RGBColor(0x43, 0x93, 0xc3),
    RGBColor(0x92, 0xc5, 0xde),
    RGBColor(0xd1, 0xe5, 0xf0),
    RGBColor(0xf7, 0xf7, 0xf7),
    RGBColor(0xfd, 0xdb, 0xc7),
    RGBColor(0xf4, 0xa5, 0x82),
    RGBColor(0xd6, 0x60, 0x4d),
    RGBColor(0xb2, 0x18, 0x2b),
];

/// Colour of a cell whose value is not finite.
pub(crate) const MISSING: RGBColor = RGBColor(200, 200, 200);

/// The series colour for a colour index (wraps around after ten colours).
pub(crate) fn series_colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// The shade of the `index`-th x band.
pub(crate) fn band_shade(index: usize) -> RGBColor {
    BAND_SHADES[index % BAND_SHADES.len()]
}

/// How values are mapped to colours in a heat map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ColourScale {
    /// Blue–white–red over `[-limit, limit]`, white at zero.
    Diverging { limit: f64 },
    /// Viridis over `[lo, hi]`.
    Sequential { lo: f64, hi: f64 },
}

impl ColourScale {
    /// Picks the scale for the finite values of `z`: diverging and symmetric about zero when they
    /// have both signs, sequential otherwise. A constant or empty field gets a unit-wide range.
    pub(crate) fn for_values(z: &[f64]) -> Self {
        let (lo, hi) = z
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if lo > hi {
            return ColourScale::Sequential { lo: 0.0, hi: 1.0 };
        }
        if lo < 0.0 && hi > 0.0 {
            return ColourScale::Diverging {
                limit: lo.abs().max(hi),
            };
        }
        let (lo, hi) = super::plot::widen_degenerate(lo, hi);
        ColourScale::Sequential { lo, hi }
    }

    /// The value range covered by the colour bar.
    pub(crate) fn range(&self) -> (f64, f64) {
        match *self {
            ColourScale::Diverging { limit } => (-limit, limit),
            ColourScale::Sequential { lo, hi } => (lo, hi),
        }
    }

    /// The colour of a value; values beyond the range are clamped, non-finite ones are grey.
    pub(crate) fn colour(&self, v: f64) -> RGBColor {
        if !v.is_finite() {
            return MISSING;
        }
        let (lo, hi) = self.range();
        let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
        match self {
            ColourScale::Diverging { .. } => interpolate(&BLUE_WHITE_RED, t),
            ColourScale::Sequential { .. } => interpolate(&VIRIDIS, t),
        }
    }
}

/// Piecewise-linear interpolation between evenly spaced stops, `t` in [0, 1].
fn interpolate(stops: &[RGBColor], t: f64) -> RGBColor {
    let last = stops.len() - 1;
    let pos = t.clamp(0.0, 1.0) * last as f64;
    let i = (pos.floor() as usize).min(last.saturating_sub(1));
    let f = pos - i as f64;
    let (a, b) = (stops[i], stops[(i + 1).min(last)]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_signs_give_a_diverging_scale_white_at_zero() {
        let scale = ColourScale::for_values(&[-1.0, 3.0, f64::NAN]);
        assert_eq!(scale, ColourScale::Diverging { limit: 3.0 });
        assert_eq!(scale.colour(0.0), BLUE_WHITE_RED[4]);
        assert_eq!(scale.colour(-3.0), BLUE_WHITE_RED[0]);
        assert_eq!(scale.colour(99.0), BLUE_WHITE_RED[8]);
    }

    #[test]
    fn one_sign_gives_viridis_over_the_data_range() {
        let scale = ColourScale::for_values(&[2.0, 5.0]);
        assert_eq!(scale, ColourScale::Sequential { lo: 2.0, hi: 5.0 });
        assert_eq!(scale.colour(2.0), VIRIDIS[0]);
        assert_eq!(scale.colour(5.0), VIRIDIS[8]);
        assert_eq!(scale.colour(f64::NAN), MISSING);
    }

    #[test]
    fn constant_and_empty_fields_get_a_usable_range() {
        let (lo, hi) = ColourScale::for_values(&[4.0, 4.0]).range();
        assert!(lo < 4.0 && hi > 4.0);
        assert_eq!(ColourScale::for_values(&[]).range(), (0.0, 1.0));
    }
}
