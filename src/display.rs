//! Numbers in messages: [`Sig`] prints an `f64` with at most six significant digits, so that
//! an error or a text report shows `0.3`, not `0.30000000000000004`, and `555.556 m/s`, not
//! the seventeen digits of a km/h → m/s conversion. Machine-readable output (JSON, CSV) keeps
//! the exact value; this is for people.

use core::fmt;

/// Significant digits [`Sig`] keeps.
pub const SIGNIFICANT_DIGITS: usize = 6;

/// An `f64` shown with at most [`SIGNIFICANT_DIGITS`] significant digits, trailing zeros
/// dropped (`2000`, `0.3`, `-2.77778`, `1.5e-9`, `NaN`, `inf`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&significant(
            self.0,
            SIGNIFICANT_DIGITS,
            -4..SIGNIFICANT_DIGITS as i32,
        ))
    }
}

/// `v` with at most `digits` significant digits, trailing zeros dropped: written plain when
/// the decimal exponent of the rounded value is in `plain_exponents`, else as `1.5e-9`
/// (`NaN`, `inf` and `0` as Rust writes them). [`Sig`] and the config messages' ranges
/// (`crate::spec::plausible::readable`) are this with their own digits and exponents.
pub fn significant(v: f64, digits: usize, plain_exponents: core::ops::Range<i32>) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let digits = digits.max(1);
    // Round to the significant digits first: the exponent is that of the rounded value
    // (999999.7 is 1e6).
    let sci = format!("{:.*e}", digits - 1, v);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((sci.as_str(), "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if plain_exponents.contains(&exp) {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        trim_zeros(&format!("{v:.decimals$}")).to_string()
    } else {
        format!("{}e{exp}", trim_zeros(mantissa))
    }
}

/// `1.500` → `1.5`, `2.000` → `2`; text without a decimal point is returned as it is.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::Sig;

    #[test]
    fn rounding_noise_and_conversions_are_shown_short() {
        let cases = [
            (0.1 + 0.2, "0.3"),
            (2000.0 / 3.6, "555.556"),
            (-10.0 / 3.6, "-2.77778"),
            (1e6 / 3.6, "277778"),
            (157.967_684_287_365_42, "157.968"),
            (2000.0, "2000"),
            (0.0, "0"),
            (1.5e-9, "1.5e-9"),
            (3.0e12, "3e12"),
            (999_999.7, "1e6"),
            (0.000_123_456_78, "0.000123457"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
        ];
        for (v, want) in cases {
            assert_eq!(Sig(v).to_string(), want, "{v:?}");
        }
    }
}
