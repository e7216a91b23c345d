//! The three optimal-interval formulas of the double-pantograph method (method.md §3).
//!
//! Notation: `L` span length, `u = v` train speed, `C = √(T/ρ)` the transverse wave speed of
//! the contact wire, `k = 1, 2, 3, …`, all in SI units (m, m/s, Hz).
//!
//! | formula | optimal `L_p` | bad `L_p` |
//! | --- | --- | --- |
//! | [`Formula::Zhang`] | `(2k+1)·L·u/(α·C)` | `2k·L·u/(α·C)` |
//! | [`Formula::Liu`] | `(3/2 + k)·(C − u)·L/C` | — (gives optima only) |
//! | [`Formula::XuSongLiu`] | `(2k−1)/2 · v/f_c + L_c` | `k·v/f_c + L_c` |
//!
//! `α` is Zhang's correction factor for the catenary type (1 unless calibrated); `f_c` and `L_c`
//! come from the response of the contact wire to a single moving force (see
//! [`crate::method::passage`]).
//!
//! [`IntervalTable::compute`] lists the intervals for `k = 1..=k_max`;
//! [`IntervalTable::covering`] picks `k_max` so that every interval up to a given length is listed
//! and [`IntervalTable::in_range`] keeps the ones inside `[min_m, max_m]` (sweep-plot overlays).
//!
//! ```
//! use catenary::method::intervals::{IntervalInputs, IntervalTable};
//! // Beijing–Tianjin at 350 km/h, with f_c and L_c from a passage analysis.
//! let inputs = IntervalInputs::new(50.0, 350.0 / 3.6, (27000.0_f64 / 1.082).sqrt())
//!     .with_passage(2.5, 40.0);
//! let table = IntervalTable::covering(&inputs, 95.0, 320.0).unwrap();
//! for mark in table.in_range(95.0, 320.0) {
//!     println!("{:?} k = {} {:?} {:.1} m", mark.formula, mark.k, mark.kind, mark.interval_m);
//! }
//! ```

use crate::display::Sig;
use crate::model::Line;

/// Largest `k` a table may hold (a guard against absurd ranges in [`IntervalTable::covering`]).
pub const MAX_K: u32 = 10_000;

/// Errors of the interval calculator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntervalError {
    /// An input that must be finite and strictly positive is not.
    #[error("{name} must be finite and positive (got {})", Sig(*value))]
    NotPositive {
        /// Name of the input, with its unit suffix.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// Liu et al.'s formula needs a subsonic train (`u < C`), otherwise its intervals are ≤ 0.
    #[error(
        "Liu et al. 2016 needs a train speed below the wave speed \
         (speed {} m/s, wave speed {} m/s)",
        Sig(*speed_mps),
        Sig(*wave_speed_mps)
    )]
    SpeedNotBelowWaveSpeed {
        /// Train speed [m/s].
        speed_mps: f64,
        /// Contact-wire wave speed [m/s].
        wave_speed_mps: f64,
    },
    /// The Xu–Song–Liu formula needs both `f_c` and `L_c`.
    #[error(
        "the Xu-Song-Liu formula needs both f_c and L_c \
         (f_c given: {has_f_c}, L_c given: {has_l_c})"
    )]
    MissingPassageValues {
        /// Whether `f_c_hz` was given.
        has_f_c: bool,
        /// Whether `l_c_m` was given.
        has_l_c: bool,
    },
    /// `k` (or `k_max`) must be in `1..=MAX_K`.
    #[error("k must be in 1..={max} (got {k})")]
    InvalidK {
        /// The rejected value.
        k: u32,
        /// The largest accepted value ([`MAX_K`]).
        max: u32,
    },
    /// The line has no span, so no span length.
    #[error("the line has no span")]
    NoSpan,
    /// A range is not `0 ≤ min_m ≤ max_m`, finite.
    #[error("interval range must satisfy 0 <= min <= max, finite (got [{min_m} m, {max_m} m])")]
    InvalidRange {
        /// Lower bound \[m\].
        min_m: f64,
        /// Upper bound \[m\].
        max_m: f64,
    },
    /// Covering the range would need more than [`MAX_K`] values of `k`.
    #[error("listing every interval up to {max_m} m needs k = {k_needed} > {limit}")]
    TooManyK {
        /// Upper bound of the range \[m\].
        max_m: f64,
        /// The `k` that would be needed.
        k_needed: f64,
        /// The limit ([`MAX_K`]).
        limit: u32,
    },
}

/// The inputs of the three formulas.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntervalInputs {
    /// Span length `L` \[m\].
    pub span_length_m: f64,
    /// Train speed `u = v` [m/s].
    pub speed_mps: f64,
    /// Contact-wire wave speed `C = √(T/ρ)` [m/s].
    pub wave_speed_mps: f64,
    /// Zhang et al.'s correction factor `α` for the catenary type [-] (1 unless calibrated).
    pub zhang_alpha: f64,
    /// Dominant post-passage frequency `f_c` \[Hz\] (Xu–Song–Liu), from a passage analysis.
    pub f_c_hz: Option<f64>,
    /// Passing-stage length `L_c` \[m\] (Xu–Song–Liu), from a passage analysis.
    pub l_c_m: Option<f64>,
}

impl IntervalInputs {
    /// Inputs with `α = 1` and no passage values (Xu–Song–Liu unavailable until
    /// [`IntervalInputs::with_passage`]). Not validated here: the calculators validate.
    pub fn new(span_length_m: f64, speed_mps: f64, wave_speed_mps: f64) -> Self {
        Self {
            span_length_m,
            speed_mps,
            wave_speed_mps,
            zhang_alpha: 1.0,
            f_c_hz: None,
            l_c_m: None,
        }
    }

    /// Inputs for `line` at `speed_mps`: the first span's length and the contact wire's wave
    /// speed, `α = 1`, no passage values.
    ///
    /// # Errors
    /// [`IntervalError::NoSpan`] for a line without span, and the errors of
    /// [`IntervalInputs::validate`].
    pub fn from_line(line: &Line, speed_mps: f64) -> Result<Self, IntervalError> {
        let span_length_m = *line.span_lengths_m.first().ok_or(IntervalError::NoSpan)?;
        let inputs = Self::new(span_length_m, speed_mps, line.contact.wave_speed_mps());
        inputs.validate()?;
        Ok(inputs)
    }

    /// A copy with the passage values `f_c` \[Hz\] and `L_c` \[m\] of the Xu–Song–Liu formula.
    pub fn with_passage(self, f_c_hz: f64, l_c_m: f64) -> Self {
        Self {
            f_c_hz: Some(f_c_hz),
            l_c_m: Some(l_c_m),
            ..self
        }
    }

    /// A copy with Zhang et al.'s correction factor `α`.
    pub fn with_zhang_alpha(self, zhang_alpha: f64) -> Self {
        Self {
            zhang_alpha,
            ..self
        }
    }

    /// Checks the inputs every formula needs: `L`, `u`, `C`, `α` finite and positive, and the
    /// passage values finite and positive when given. Formula-specific conditions
    /// (`u < C` for Liu, both passage values for Xu–Song–Liu) are checked by
    /// [`IntervalInputs::validate_for`].
    ///
    /// # Errors
    /// [`IntervalError::NotPositive`] naming the first offending input.
    pub fn validate(&self) -> Result<(), IntervalError> {
        positive("span_length_m", self.span_length_m)?;
        positive("speed_mps", self.speed_mps)?;
        positive("wave_speed_mps", self.wave_speed_mps)?;
        positive("zhang_alpha", self.zhang_alpha)?;
        if let Some(f) = self.f_c_hz {
            positive("f_c_hz", f)?;
        }
        if let Some(l) = self.l_c_m {
            positive("l_c_m", l)?;
        }
        Ok(())
    }

    /// What `formula` needs: [`IntervalInputs::validate`] for Zhang and Liu (plus `u < C` for
    /// Liu); for Xu–Song–Liu, which uses neither `L`, `C` nor `α`, only `v`, `f_c` and `L_c`
    /// (so it can be computed from a passage analysis alone).
    ///
    /// # Errors
    /// [`IntervalError::NotPositive`], [`IntervalError::SpeedNotBelowWaveSpeed`] (Liu),
    /// [`IntervalError::MissingPassageValues`] (Xu–Song–Liu).
    pub fn validate_for(&self, formula: Formula) -> Result<(), IntervalError> {
        if formula == Formula::XuSongLiu {
            positive("speed_mps", self.speed_mps)?;
            let (f_c_hz, l_c_m) = self.passage()?;
            positive("f_c_hz", f_c_hz)?;
            return positive("l_c_m", l_c_m);
        }
        self.validate()?;
        match formula {
            Formula::Zhang => Ok(()),
            Formula::Liu => {
                if self.speed_mps < self.wave_speed_mps {
                    Ok(())
                } else {
                    Err(IntervalError::SpeedNotBelowWaveSpeed {
                        speed_mps: self.speed_mps,
                        wave_speed_mps: self.wave_speed_mps,
                    })
                }
            }
            Formula::XuSongLiu => self.passage().map(|_| ()),
        }
    }

    /// `(f_c, L_c)` when both are given.
    fn passage(&self) -> Result<(f64, f64), IntervalError> {
        match (self.f_c_hz, self.l_c_m) {
            (Some(f), Some(l)) => Ok((f, l)),
            (f, l) => Err(IntervalError::MissingPassageValues {
                has_f_c: f.is_some(),
                has_l_c: l.is_some(),
            }),
        }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), IntervalError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(IntervalError::NotPositive { name, value })
    }
}

/// One of the three interval formulas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Formula {
    /// Zhang et al. 2011: phase opposition of the two pantographs' waves.
    Zhang,
    /// Liu et al. 2016: wave interference, for short intervals; gives optima only.
    Liu,
    /// Xu, Song, Liu: from the contact wire's response to a single moving force.
    XuSongLiu,
}

impl Formula {
    /// The three formulas, in publication order.
    pub const ALL: [Formula; 3] = [Formula::Zhang, Formula::Liu, Formula::XuSongLiu];

    /// Short name for tables and plot legends.
    pub fn name(self) -> &'static str {
        match self {
            Formula::Zhang => "Zhang et al. 2011",
            Formula::Liu => "Liu et al. 2016",
            Formula::XuSongLiu => "Xu-Song-Liu",
        }
    }

    /// Where the formula was published (as far as method.md gives it).
    pub fn citation(self) -> &'static str {
        match self {
            Formula::Zhang => "Zhang et al., Journal of Modern Transportation, 2011",
            Formula::Liu => "Liu et al., Vehicle System Dynamics, 2016",
            Formula::XuSongLiu => {
                "Xu, Song, Liu, \"Effective measures to improve current collection quality for \
                 double pantographs and catenary based on wave propagation analysis\", \
                 IEEE Transactions on Vehicular Technology (about 2020)"
            }
        }
    }

    /// The formula as text, in the notation of the module documentation.
    pub fn expression(self) -> &'static str {
        match self {
            Formula::Zhang => "optimal (2k+1)·L·u/(α·C), bad 2k·L·u/(α·C)",
            Formula::Liu => "optimal (3/2+k)·(C−u)·L/C (no bad interval)",
            Formula::XuSongLiu => "optimal (2k−1)/2·v/f_c + L_c, bad k·v/f_c + L_c",
        }
    }

    /// Whether the formula gives bad intervals too (Liu et al. give optima only).
    pub fn gives_bad_intervals(self) -> bool {
        !matches!(self, Formula::Liu)
    }

    /// `(offset_m, step_m)` of the optimal intervals, `optimal(k) = offset + k·step`.
    fn optimal_line_m(self, inputs: &IntervalInputs) -> Result<(f64, f64), IntervalError> {
        inputs.validate_for(self)?;
        Ok(match self {
            Formula::Zhang => {
                let d = zhang_unit_m(inputs);
                (d, 2.0 * d)
            }
            Formula::Liu => {
                let e = liu_unit_m(inputs);
                (1.5 * e, e)
            }
            Formula::XuSongLiu => {
                let (f_c, l_c) = inputs.passage()?;
                let wavelength_m = inputs.speed_mps / f_c;
                (l_c - 0.5 * wavelength_m, wavelength_m)
            }
        })
    }

    /// `(offset_m, step_m)` of the bad intervals, `bad(k) = offset + k·step`, if any.
    fn bad_line_m(self, inputs: &IntervalInputs) -> Result<Option<(f64, f64)>, IntervalError> {
        inputs.validate_for(self)?;
        Ok(match self {
            Formula::Zhang => Some((0.0, 2.0 * zhang_unit_m(inputs))),
            Formula::Liu => None,
            Formula::XuSongLiu => {
                let (f_c, l_c) = inputs.passage()?;
                Some((l_c, inputs.speed_mps / f_c))
            }
        })
    }

    /// The `k`-th optimal interval \[m\].
    ///
    /// # Errors
    /// [`IntervalError::InvalidK`] for `k = 0` or `k > MAX_K`, and the errors of
    /// [`IntervalInputs::validate_for`].
    pub fn optimal_m(self, inputs: &IntervalInputs, k: u32) -> Result<f64, IntervalError> {
        check_k(k)?;
        let (offset_m, step_m) = self.optimal_line_m(inputs)?;
        Ok(offset_m + f64::from(k) * step_m)
    }

    /// The `k`-th bad interval \[m\], `None` for a formula without bad intervals (Liu).
    ///
    /// # Errors
    /// As [`Formula::optimal_m`].
    pub fn bad_m(self, inputs: &IntervalInputs, k: u32) -> Result<Option<f64>, IntervalError> {
        check_k(k)?;
        Ok(self
            .bad_line_m(inputs)?
            .map(|(offset_m, step_m)| offset_m + f64::from(k) * step_m))
    }
}

/// Zhang's unit `L·u/(α·C)` \[m\].
fn zhang_unit_m(inputs: &IntervalInputs) -> f64 {
    inputs.span_length_m * inputs.speed_mps / (inputs.zhang_alpha * inputs.wave_speed_mps)
}

/// Liu's unit `(C − u)·L/C` \[m\].
fn liu_unit_m(inputs: &IntervalInputs) -> f64 {
    (inputs.wave_speed_mps - inputs.speed_mps) * inputs.span_length_m / inputs.wave_speed_mps
}

fn check_k(k: u32) -> Result<(), IntervalError> {
    if (1..=MAX_K).contains(&k) {
        Ok(())
    } else {
        Err(IntervalError::InvalidK { k, max: MAX_K })
    }
}

/// Whether an interval is a good (optimal) or a bad one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum IntervalKind {
    /// Minimises the trailing pantograph's contact-force standard deviation.
    Optimal,
    /// Maximises it.
    Bad,
}

/// The intervals of one formula for one `k`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IntervalRow {
    /// The formula.
    pub formula: Formula,
    /// The order `k` (from 1).
    pub k: u32,
    /// Optimal interval \[m\].
    pub optimal_m: Option<f64>,
    /// Bad interval \[m\], `None` for Liu et al. (optima only).
    pub bad_m: Option<f64>,
}

/// One interval placed on a sweep axis (see [`IntervalTable::in_range`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IntervalMark {
    /// The formula.
    pub formula: Formula,
    /// The order `k`.
    pub k: u32,
    /// Optimal or bad.
    pub kind: IntervalKind,
    /// The interval \[m\].
    pub interval_m: f64,
}

/// The intervals of several formulas for `k = 1..=k_max`, rows grouped by formula, then by `k`.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct IntervalTable {
    /// One row per formula and `k`.
    pub rows: Vec<IntervalRow>,
}

impl IntervalTable {
    /// Zhang and Liu, plus Xu–Song–Liu when `inputs` has both `f_c` and `L_c`, for
    /// `k = 1..=k_max`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidK`], the errors of [`IntervalInputs::validate_for`] (also
    /// [`IntervalError::MissingPassageValues`] when only one of `f_c`, `L_c` is given).
    pub fn compute(inputs: &IntervalInputs, k_max: u32) -> Result<Self, IntervalError> {
        Self::for_formulas(inputs, &default_formulas(inputs)?, k_max)
    }

    /// The given formulas for `k = 1..=k_max`.
    ///
    /// # Errors
    /// As [`IntervalTable::compute`].
    pub fn for_formulas(
        inputs: &IntervalInputs,
        formulas: &[Formula],
        k_max: u32,
    ) -> Result<Self, IntervalError> {
        check_k(k_max)?;
        let mut rows = Vec::with_capacity(formulas.len() * k_max as usize);
        for &formula in formulas {
            for k in 1..=k_max {
                rows.push(IntervalRow {
                    formula,
                    k,
                    optimal_m: Some(formula.optimal_m(inputs, k)?),
                    bad_m: formula.bad_m(inputs, k)?,
                });
            }
        }
        Ok(Self { rows })
    }

    /// As [`IntervalTable::compute`], with the smallest `k_max` that lists every interval (of
    /// every formula, optimal and bad) not longer than `max_m`. Use with
    /// [`IntervalTable::in_range`] for sweep overlays.
    ///
    /// # Errors
    /// [`IntervalError::InvalidRange`], [`IntervalError::TooManyK`] and the errors of
    /// [`IntervalTable::compute`].
    pub fn covering(
        inputs: &IntervalInputs,
        min_m: f64,
        max_m: f64,
    ) -> Result<Self, IntervalError> {
        check_range(min_m, max_m)?;
        let formulas = default_formulas(inputs)?;
        let mut k_needed = 1.0_f64;
        for &formula in &formulas {
            let bad = formula.bad_line_m(inputs)?;
            for (offset_m, step_m) in std::iter::once(formula.optimal_line_m(inputs)?).chain(bad) {
                // Every step is > 0 (validated inputs, u < C): the last k with
                // offset + k·step <= max is floor((max − offset)/step).
                k_needed = k_needed.max(((max_m - offset_m) / step_m).floor());
            }
        }
        if k_needed > f64::from(MAX_K) {
            return Err(IntervalError::TooManyK {
                max_m,
                k_needed,
                limit: MAX_K,
            });
        }
        // 1 <= k_needed <= MAX_K here, so the conversion is exact.
        Self::for_formulas(inputs, &formulas, k_needed as u32)
    }

    /// The rows of one formula.
    pub fn rows_for(&self, formula: Formula) -> impl Iterator<Item = &IntervalRow> {
        self.rows.iter().filter(move |r| r.formula == formula)
    }

    /// Every interval of the table (optimal and bad, every formula and `k`) inside
    /// `[min_m, max_m]` (bounds included), sorted by length. An inverted range gives nothing.
    pub fn in_range(&self, min_m: f64, max_m: f64) -> Vec<IntervalMark> {
        let mut marks: Vec<IntervalMark> = self
            .rows
            .iter()
            .flat_map(|r| {
                let optimal = r.optimal_m.map(|m| (IntervalKind::Optimal, m));
                let bad = r.bad_m.map(|m| (IntervalKind::Bad, m));
                optimal
                    .into_iter()
                    .chain(bad)
                    .map(|(kind, interval_m)| IntervalMark {
                        formula: r.formula,
                        k: r.k,
                        kind,
                        interval_m,
                    })
            })
            .filter(|m| m.interval_m >= min_m && m.interval_m <= max_m)
            .collect();
        marks.sort_by(|a, b| a.interval_m.total_cmp(&b.interval_m));
        marks
    }
}

/// Zhang, Liu, and Xu–Song–Liu if its passage values are given.
fn default_formulas(inputs: &IntervalInputs) -> Result<Vec<Formula>, IntervalError> {
    match (inputs.f_c_hz, inputs.l_c_m) {
        (None, None) => Ok(vec![Formula::Zhang, Formula::Liu]),
        (Some(_), Some(_)) => Ok(Formula::ALL.to_vec()),
        (f, l) => Err(IntervalError::MissingPassageValues {
            has_f_c: f.is_some(),
            has_l_c: l.is_some(),
        }),
    }
}

fn check_range(min_m: f64, max_m: f64) -> Result<(), IntervalError> {
    if min_m.is_finite() && max_m.is_finite() && min_m >= 0.0 && min_m <= max_m {
        Ok(())
    } else {
        Err(IntervalError::InvalidRange { min_m, max_m })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Hand computation, Beijing–Tianjin at 350 km/h (beijing-tianjin.md):
    //   C  = √(27000 / 1.082) = √24953.789 = 157.9677 m/s
    //   u  = 350 / 3.6 = 97.2222 m/s,  L = 50 m
    //   Zhang unit  L·u/C      = 4861.111 / 157.9677 = 30.7728 m
    //     optimal (2k+1)·30.7728 = 92.318, 153.864, 215.410, 276.955 m (k = 1..4)
    //     bad        2k·30.7728 = 61.546, 123.091, 184.637, 246.183 m
    //   Liu unit    (C−u)·L/C = L − L·u/C = 50 − 30.7728 = 19.2272 m
    //     optimal (1.5+k)·19.2272 = 48.068, 67.295, 86.522, 105.749 m
    //   Xu–Song–Liu with made-up f_c = 2.5 Hz, L_c = 40 m: v/f_c = 97.2222/2.5 = 38.8889 m
    //     optimal (k−½)·38.8889 + 40 = 59.444, 98.333, 137.222, 176.111 m
    //     bad          k·38.8889 + 40 = 78.889, 117.778, 156.667, 195.556 m
    const ZHANG_OPTIMAL_M: [f64; 4] = [92.318, 153.864, 215.410, 276.955];
    const ZHANG_BAD_M: [f64; 4] = [61.546, 123.091, 184.637, 246.183];
    const LIU_OPTIMAL_M: [f64; 4] = [48.068, 67.295, 86.522, 105.749];
    const XU_OPTIMAL_M: [f64; 4] = [59.444, 98.333, 137.222, 176.111];
    const XU_BAD_M: [f64; 4] = [78.889, 117.778, 156.667, 195.556];
    /// The hand values are rounded to 1 mm.
    const HAND_TOL_M: f64 = 1e-3;

    fn beijing_tianjin() -> IntervalInputs {
        IntervalInputs::new(50.0, 350.0 / 3.6, (27000.0_f64 / 1.082).sqrt())
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < HAND_TOL_M
    }

    #[test]
    fn beijing_tianjin_matches_hand_computed_intervals() {
        let inputs = beijing_tianjin().with_passage(2.5, 40.0);
        let table = IntervalTable::compute(&inputs, 4).expect("table");
        assert_eq!(table.rows.len(), 12);
        for (i, r) in table.rows_for(Formula::Zhang).enumerate() {
            assert_eq!(r.k as usize, i + 1);
            assert!(
                close(r.optimal_m.expect("opt"), ZHANG_OPTIMAL_M[i]),
                "{r:?}"
            );
            assert!(close(r.bad_m.expect("bad"), ZHANG_BAD_M[i]), "{r:?}");
        }
        for (i, r) in table.rows_for(Formula::Liu).enumerate() {
            assert!(close(r.optimal_m.expect("opt"), LIU_OPTIMAL_M[i]), "{r:?}");
            assert_eq!(r.bad_m, None, "Liu gives optima only");
        }
        for (i, r) in table.rows_for(Formula::XuSongLiu).enumerate() {
            assert!(close(r.optimal_m.expect("opt"), XU_OPTIMAL_M[i]), "{r:?}");
            assert!(close(r.bad_m.expect("bad"), XU_BAD_M[i]), "{r:?}");
        }
    }

    #[test]
    fn zhang_alpha_divides_the_intervals() {
        // α = 2 halves Zhang's unit: optimal k = 1 is 3·30.7728/2 = 46.159 m.
        let inputs = beijing_tianjin().with_zhang_alpha(2.0);
        let opt = Formula::Zhang.optimal_m(&inputs, 1).expect("opt");
        assert!(close(opt, 46.159), "{opt}");
        let bad = Formula::Zhang.bad_m(&inputs, 1).expect("bad");
        assert!(close(bad.expect("some"), 30.773), "{bad:?}");
    }

    #[test]
    fn table_without_passage_values_has_zhang_and_liu_only() {
        let table = IntervalTable::compute(&beijing_tianjin(), 3).expect("table");
        assert_eq!(table.rows.len(), 6);
        assert_eq!(table.rows_for(Formula::XuSongLiu).count(), 0);
        let half = IntervalInputs {
            f_c_hz: Some(2.5),
            ..beijing_tianjin()
        };
        assert_eq!(
            IntervalTable::compute(&half, 3),
            Err(IntervalError::MissingPassageValues {
                has_f_c: true,
                has_l_c: false
            })
        );
        assert!(matches!(
            Formula::XuSongLiu.optimal_m(&beijing_tianjin(), 1),
            Err(IntervalError::MissingPassageValues { .. })
        ));
    }

    #[test]
    fn sweep_range_lists_every_interval_inside() {
        // The interval sweep range of method.md §5, 95…320 m.
        let inputs = beijing_tianjin().with_passage(2.5, 40.0);
        let table = IntervalTable::covering(&inputs, 95.0, 320.0).expect("table");
        let marks = table.in_range(95.0, 320.0);
        let of = |f: Formula, kind: IntervalKind| -> Vec<u32> {
            marks
                .iter()
                .filter(|m| m.formula == f && m.kind == kind)
                .map(|m| m.k)
                .collect()
        };
        // Zhang optimal 153.9, 215.4, 277.0 (k = 2..4; k = 5: 11·30.77 = 338.5 > 320),
        // bad 123.1, 184.6, 246.2, 307.7 (k = 2..5).
        assert_eq!(of(Formula::Zhang, IntervalKind::Optimal), vec![2, 3, 4]);
        assert_eq!(of(Formula::Zhang, IntervalKind::Bad), vec![2, 3, 4, 5]);
        // Liu optimal (1.5+k)·19.2272 in [95, 320]: k = 4 (105.7) … k = 15 (317.3).
        assert_eq!(
            of(Formula::Liu, IntervalKind::Optimal),
            (4..=15).collect::<Vec<_>>()
        );
        assert!(of(Formula::Liu, IntervalKind::Bad).is_empty());
        // Xu optimal (k−½)·38.8889 + 40: k = 2 (98.3) … k = 7 (292.8); k = 8 is 331.7.
        assert_eq!(
            of(Formula::XuSongLiu, IntervalKind::Optimal),
            (2..=7).collect::<Vec<_>>()
        );
        // Xu bad k·38.8889 + 40: k = 2 (117.8) … k = 7 (312.2).
        assert_eq!(
            of(Formula::XuSongLiu, IntervalKind::Bad),
            (2..=7).collect::<Vec<_>>()
        );
        assert!(marks.windows(2).all(|w| w[0].interval_m <= w[1].interval_m));
        assert!(table.in_range(300.0, 200.0).is_empty());
    }

    #[test]
    fn from_line_uses_first_span_and_contact_wave_speed() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs/lines/beijing-tianjin.toml");
        let line = crate::spec::LineSpec::load(&path).expect("line");
        let inputs = IntervalInputs::from_line(&line, 350.0 / 3.6).expect("inputs");
        assert_eq!(inputs.span_length_m, 50.0);
        assert!((inputs.wave_speed_mps - 157.9677).abs() < 1e-4);
        assert_eq!(inputs.zhang_alpha, 1.0);
        assert_eq!((inputs.f_c_hz, inputs.l_c_m), (None, None));
        let mut empty = line.clone();
        empty.span_lengths_m.clear();
        assert_eq!(
            IntervalInputs::from_line(&empty, 97.0),
            Err(IntervalError::NoSpan)
        );
        assert!(matches!(
            IntervalInputs::from_line(&line, -1.0),
            Err(IntervalError::NotPositive {
                name: "speed_mps",
                ..
            })
        ));
    }

    #[test]
    fn xu_song_liu_needs_neither_span_nor_wave_speed() {
        // From a passage analysis alone: v = 97.2222 m/s, f_c = 2.5 Hz, L_c = 40 m.
        let inputs = IntervalInputs::new(f64::NAN, 350.0 / 3.6, f64::NAN).with_passage(2.5, 40.0);
        let table = IntervalTable::for_formulas(&inputs, &[Formula::XuSongLiu], 4).expect("table");
        for (r, (opt, bad)) in table.rows.iter().zip(XU_OPTIMAL_M.iter().zip(XU_BAD_M)) {
            assert!(close(r.optimal_m.expect("opt"), *opt), "{r:?}");
            assert!(close(r.bad_m.expect("bad"), bad), "{r:?}");
        }
        assert!(matches!(
            Formula::Zhang.optimal_m(&inputs, 1),
            Err(IntervalError::NotPositive {
                name: "span_length_m",
                ..
            })
        ));
        assert!(matches!(
            Formula::XuSongLiu.optimal_m(&inputs.with_passage(2.5, -1.0), 1),
            Err(IntervalError::NotPositive { name: "l_c_m", .. })
        ));
    }

    #[test]
    fn invalid_inputs_are_rejected() {
        let bt = beijing_tianjin();
        for (inputs, name) in [
            (
                IntervalInputs {
                    span_length_m: 0.0,
                    ..bt
                },
                "span_length_m",
            ),
            (
                IntervalInputs {
                    speed_mps: f64::NAN,
                    ..bt
                },
                "speed_mps",
            ),
            (
                IntervalInputs {
                    wave_speed_mps: -1.0,
                    ..bt
                },
                "wave_speed_mps",
            ),
            (bt.with_zhang_alpha(0.0), "zhang_alpha"),
            (bt.with_passage(0.0, 40.0), "f_c_hz"),
            (bt.with_passage(2.5, f64::INFINITY), "l_c_m"),
        ] {
            match IntervalTable::compute(&inputs, 2) {
                Err(IntervalError::NotPositive { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        // Supersonic train: Zhang still works, Liu does not.
        let fast = IntervalInputs {
            speed_mps: 160.0,
            ..bt
        };
        assert!(Formula::Zhang.optimal_m(&fast, 1).is_ok());
        assert!(matches!(
            Formula::Liu.optimal_m(&fast, 1),
            Err(IntervalError::SpeedNotBelowWaveSpeed { .. })
        ));
        assert!(IntervalTable::compute(&fast, 2).is_err());
        assert_eq!(
            IntervalTable::compute(&bt, 0),
            Err(IntervalError::InvalidK { k: 0, max: MAX_K })
        );
        assert!(matches!(
            Formula::Zhang.optimal_m(&bt, MAX_K + 1),
            Err(IntervalError::InvalidK { .. })
        ));
        assert!(matches!(
            IntervalTable::covering(&bt, 10.0, 5.0),
            Err(IntervalError::InvalidRange { .. })
        ));
        assert!(matches!(
            IntervalTable::covering(&bt, 0.0, 1e9),
            Err(IntervalError::TooManyK { .. })
        ));
        let msg = Formula::Liu
            .optimal_m(&fast, 1)
            .expect_err("err")
            .to_string();
        assert!(msg.contains("160 m/s"), "{msg}");
    }

    #[test]
    fn formulas_have_names_and_citations() {
        for f in Formula::ALL {
            assert!(!f.name().is_empty() && !f.citation().is_empty() && !f.expression().is_empty());
        }
        assert!(!Formula::Liu.gives_bad_intervals());
        assert!(Formula::Zhang.gives_bad_intervals() && Formula::XuSongLiu.gives_bad_intervals());
    }

    #[test]
    fn table_serialises_with_unit_suffixed_fields() {
        let table = IntervalTable::compute(&beijing_tianjin(), 1).expect("table");
        let json = serde_json::to_string(&table).expect("json");
        assert!(json.contains("\"formula\":\"Liu\""), "{json}");
        assert!(json.contains("\"bad_m\":null"), "{json}");
        assert!(json.contains("\"optimal_m\":92.318"), "{json}");
    }
}
