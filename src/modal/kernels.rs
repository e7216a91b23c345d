//! The dot products of the modal step: the step is bound by the memory traffic of the mode
//! rows it reads, so these are its kernels.
//!
//! [`dot`] and [`dot_f32`] run eight independent accumulator lanes in a fixed order, with an
//! AVX path chosen at run time that performs the same operations in the same order (no FMA
//! contraction): the result is bit-identical on every machine, so a recording replays bit for
//! bit anywhere. One implementation serves rows in double and in single precision
//! ([`RowElement`]); a single-precision element is widened exactly to `f64` before it is
//! multiplied.
//!
//! [`dot_single`] is a screen, not a value: it computes in single precision (twice the
//! elements per instruction, no widening) and comes with a rigorous bound on its distance
//! from [`dot_f32`] ([`single_dot_error_bound`]). A decision taken on it where it is farther
//! from the threshold than the bound is the decision [`dot_f32`] would give; elsewhere the
//! caller computes [`dot_f32`]. Its rounding may differ between machines; the decisions do not.

/// Dot product with eight independent accumulators (vectorises without fast-math).
///
/// On x86-64 with AVX (detected at run time) the same eight lanes run in 256-bit registers:
/// the same operations in the same order, so the result is bit-identical on every machine
/// (no FMA contraction), and a recording replays bit for bit anywhere.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    dot_any(a, b)
}

/// `a · b` for a row stored in single precision (`a`) and a state in double precision: each
/// `a[k]` is widened exactly to `f64` and the products are summed in [`dot`]'s lanes and order.
/// Reads half the bytes of [`dot`] per element, which is what the dropper checks of the step
/// are bound by.
#[inline]
pub fn dot_f32(a: &[f32], b: &[f64]) -> f64 {
    dot_any(a, b)
}

/// An element type of a mode row: `f64`, or `f32` widened exactly.
pub trait RowElement: Copy + Into<f64> {
    /// Loads four consecutive elements as four `f64` lanes.
    ///
    /// # Safety
    /// `p..p+4` must be readable, and the CPU must support AVX.
    #[cfg(target_arch = "x86_64")]
    unsafe fn load4(p: *const Self) -> std::arch::x86_64::__m256d;
}

impl RowElement for f64 {
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx")]
    unsafe fn load4(p: *const f64) -> std::arch::x86_64::__m256d {
        // SAFETY: the caller guarantees four readable f64 and AVX; unaligned load.
        unsafe { std::arch::x86_64::_mm256_loadu_pd(p) }
    }
}

impl RowElement for f32 {
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx")]
    unsafe fn load4(p: *const f32) -> std::arch::x86_64::__m256d {
        // SAFETY: the caller guarantees four readable f32 and AVX; unaligned load, exact widening.
        unsafe { std::arch::x86_64::_mm256_cvtps_pd(std::arch::x86_64::_mm_loadu_ps(p)) }
    }
}

#[inline]
fn dot_any<T: RowElement>(a: &[T], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available on this CPU (checked just above).
            return unsafe { dot_avx(a, b) };
        }
    }
    dot_lanes(a, b)
}

/// [`dot_lanes`] with AVX intrinsics: lanes 0–3 of each chunk of eight in one register,
/// lanes 4–7 in another, multiplied and added separately (no FMA), then reduced in
/// [`dot_lanes`]' order.
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn dot_avx<T: RowElement>(a: &[T], b: &[f64]) -> f64 {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let n = a.len().min(b.len());
    let chunks = n / 8;
    let (pa, pb) = (a.as_ptr(), b.as_ptr());
    let mut lo = _mm256_setzero_pd();
    let mut hi = _mm256_setzero_pd();
    for c in 0..chunks {
        // SAFETY: 8·c + 7 < n ≤ a.len(), b.len(); unaligned loads; AVX is enabled here.
        unsafe {
            let (xa, xb) = (pa.add(8 * c), pb.add(8 * c));
            lo = _mm256_add_pd(lo, _mm256_mul_pd(T::load4(xa), _mm256_loadu_pd(xb)));
            hi = _mm256_add_pd(
                hi,
                _mm256_mul_pd(T::load4(xa.add(4)), _mm256_loadu_pd(xb.add(4))),
            );
        }
    }
    let mut acc = [0.0f64; 8];
    // SAFETY: `acc` holds eight f64; unaligned stores.
    unsafe {
        _mm256_storeu_pd(acc.as_mut_ptr(), lo);
        _mm256_storeu_pd(acc.as_mut_ptr().add(4), hi);
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in a[8 * chunks..n].iter().zip(&b[8 * chunks..n]) {
        s += (*x).into() * y;
    }
    s
}

#[inline(always)]
fn dot_lanes<T: RowElement>(a: &[T], b: &[f64]) -> f64 {
    sum_lanes(a, b, |x, y| x.into() * y)
}

/// Σₖ term(aₖ, bₖ) in eight lanes (vectorises), the lanes reduced as
/// ((0 + 4) + (1 + 5)) + ((2 + 6) + (3 + 7)), then the tail in order.
#[inline(always)]
fn sum_lanes<A: Copy, B: Copy>(a: &[A], b: &[B], term: impl Fn(A, B) -> f64) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += term(x[i], y[i]);
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += term(*x, *y);
    }
    s
}

/// `(Σₖ aₖ·(w1ₖ·bₖ), Σₖ aₖ·(w2ₖ·bₖ))`, bit for bit `(dot(a, w1∘b), dot(a, w2∘b))` with the
/// products w∘b rounded first, without storing w1∘b and w2∘b: one pass over the four arrays
/// in [`dot`]'s lanes and order (AVX chosen at run time, as there).
#[inline]
pub fn dot_scaled2(a: &[f64], w1: &[f64], w2: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(w1.len()).min(w2.len()).min(b.len());
    let (a, w1, w2, b) = (&a[..n], &w1[..n], &w2[..n], &b[..n]);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available on this CPU (checked just above).
            return unsafe { dot_scaled2_avx(a, w1, w2, b) };
        }
    }
    dot_scaled2_lanes(a, w1, w2, b)
}

/// [`dot_scaled2`] with AVX intrinsics, lanes 0–3 and 4–7 of each chunk in two registers per
/// sum, as [`dot_avx`].
///
/// # Safety
/// The CPU must support AVX; the four slices have one length.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn dot_scaled2_avx(a: &[f64], w1: &[f64], w2: &[f64], b: &[f64]) -> (f64, f64) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let n = a.len();
    let chunks = n / 8;
    let (pa, p1, p2, pb) = (a.as_ptr(), w1.as_ptr(), w2.as_ptr(), b.as_ptr());
    let (mut lo1, mut hi1) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    let (mut lo2, mut hi2) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    for c in 0..chunks {
        // SAFETY: 8·c + 7 < n, the length of all four slices; unaligned loads; AVX enabled.
        unsafe {
            let o = 8 * c;
            let (xa, ya) = (_mm256_loadu_pd(pa.add(o)), _mm256_loadu_pd(pa.add(o + 4)));
            let (xb, yb) = (_mm256_loadu_pd(pb.add(o)), _mm256_loadu_pd(pb.add(o + 4)));
            let w1b = _mm256_mul_pd(_mm256_loadu_pd(p1.add(o)), xb);
            let w1y = _mm256_mul_pd(_mm256_loadu_pd(p1.add(o + 4)), yb);
            let w2b = _mm256_mul_pd(_mm256_loadu_pd(p2.add(o)), xb);
            let w2y = _mm256_mul_pd(_mm256_loadu_pd(p2.add(o + 4)), yb);
            lo1 = _mm256_add_pd(lo1, _mm256_mul_pd(xa, w1b));
            hi1 = _mm256_add_pd(hi1, _mm256_mul_pd(ya, w1y));
            lo2 = _mm256_add_pd(lo2, _mm256_mul_pd(xa, w2b));
            hi2 = _mm256_add_pd(hi2, _mm256_mul_pd(ya, w2y));
        }
    }
    let (mut acc1, mut acc2) = ([0.0f64; 8], [0.0f64; 8]);
    // SAFETY: `acc1` and `acc2` hold eight f64 each; unaligned stores; AVX enabled.
    unsafe {
        _mm256_storeu_pd(acc1.as_mut_ptr(), lo1);
        _mm256_storeu_pd(acc1.as_mut_ptr().add(4), hi1);
        _mm256_storeu_pd(acc2.as_mut_ptr(), lo2);
        _mm256_storeu_pd(acc2.as_mut_ptr().add(4), hi2);
    }
    (
        scaled_finish(&acc1, a, w1, b, 8 * chunks),
        scaled_finish(&acc2, a, w2, b, 8 * chunks),
    )
}

/// The portable [`dot_scaled2`]: [`dot_lanes`]' lanes and order.
#[inline(always)]
fn dot_scaled2_lanes(a: &[f64], w1: &[f64], w2: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len();
    let chunks = n / 8;
    let (mut acc1, mut acc2) = ([0.0f64; 8], [0.0f64; 8]);
    for c in 0..chunks {
        for i in 0..8 {
            let k = 8 * c + i;
            acc1[i] += a[k] * (w1[k] * b[k]);
            acc2[i] += a[k] * (w2[k] * b[k]);
        }
    }
    (
        scaled_finish(&acc1, a, w1, b, 8 * chunks),
        scaled_finish(&acc2, a, w2, b, 8 * chunks),
    )
}

/// `[(r∘u)·x, (r∘u)·y, (r∘v)·x, (r∘v)·y]`: bit for bit `dot(r∘u, x)` etc. with the scaled rows
/// rounded first, without storing them (one pass over the five arrays in [`dot`]'s lanes and
/// order; AVX chosen at run time, as there). The step's per-station products of a dropper
/// with the contact wire's w and θ rows.
#[inline]
pub fn scaled_products2x2(r: &[f64], u: &[f64], v: &[f64], x: &[f64], y: &[f64]) -> [f64; 4] {
    let n = r.len().min(u.len()).min(v.len()).min(x.len()).min(y.len());
    let (r, u, v, x, y) = (&r[..n], &u[..n], &v[..n], &x[..n], &y[..n]);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available on this CPU (checked just above).
            return unsafe { scaled_products2x2_avx(r, u, v, x, y) };
        }
    }
    scaled_products2x2_lanes(r, u, v, x, y)
}

/// [`scaled_products2x2`] with AVX intrinsics, lanes 0–3 and 4–7 of each chunk in two
/// registers per product, as [`dot_avx`].
///
/// # Safety
/// The CPU must support AVX; the five slices have one length.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn scaled_products2x2_avx(
    r: &[f64],
    u: &[f64],
    v: &[f64],
    x: &[f64],
    y: &[f64],
) -> [f64; 4] {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let n = r.len();
    let chunks = n / 8;
    let (pr, pu, pv, px, py) = (r.as_ptr(), u.as_ptr(), v.as_ptr(), x.as_ptr(), y.as_ptr());
    let mut acc: [[__m256d; 2]; 4] = [[_mm256_setzero_pd(); 2]; 4];
    for c in 0..chunks {
        for h in 0..2 {
            // SAFETY: 8·c + 4·h + 3 < n, the length of all five slices; unaligned loads; AVX.
            unsafe {
                let o = 8 * c + 4 * h;
                let rr = _mm256_loadu_pd(pr.add(o));
                let a = _mm256_mul_pd(rr, _mm256_loadu_pd(pu.add(o)));
                let b = _mm256_mul_pd(rr, _mm256_loadu_pd(pv.add(o)));
                let (xx, yy) = (_mm256_loadu_pd(px.add(o)), _mm256_loadu_pd(py.add(o)));
                acc[0][h] = _mm256_add_pd(acc[0][h], _mm256_mul_pd(a, xx));
                acc[1][h] = _mm256_add_pd(acc[1][h], _mm256_mul_pd(a, yy));
                acc[2][h] = _mm256_add_pd(acc[2][h], _mm256_mul_pd(b, xx));
                acc[3][h] = _mm256_add_pd(acc[3][h], _mm256_mul_pd(b, yy));
            }
        }
    }
    let mut lanes = [[0.0f64; 8]; 4];
    for (l, a) in lanes.iter_mut().zip(&acc) {
        // SAFETY: each `l` holds eight f64; unaligned stores; AVX enabled.
        unsafe {
            _mm256_storeu_pd(l.as_mut_ptr(), a[0]);
            _mm256_storeu_pd(l.as_mut_ptr().add(4), a[1]);
        }
    }
    products2x2_finish(&lanes, r, u, v, x, y, 8 * chunks)
}

/// The portable [`scaled_products2x2`]: [`dot_lanes`]' lanes and order.
#[inline(always)]
fn scaled_products2x2_lanes(r: &[f64], u: &[f64], v: &[f64], x: &[f64], y: &[f64]) -> [f64; 4] {
    let n = r.len();
    let chunks = n / 8;
    let mut lanes = [[0.0f64; 8]; 4];
    for c in 0..chunks {
        for i in 0..8 {
            let k = 8 * c + i;
            let (a, b) = (r[k] * u[k], r[k] * v[k]);
            lanes[0][i] += a * x[k];
            lanes[1][i] += a * y[k];
            lanes[2][i] += b * x[k];
            lanes[3][i] += b * y[k];
        }
    }
    products2x2_finish(&lanes, r, u, v, x, y, 8 * chunks)
}

/// The lanes of [`scaled_products2x2`] reduced in [`dot`]'s order, then the tail from `from`.
#[inline(always)]
fn products2x2_finish(
    lanes: &[[f64; 8]; 4],
    r: &[f64],
    u: &[f64],
    v: &[f64],
    x: &[f64],
    y: &[f64],
    from: usize,
) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (o, l) in out.iter_mut().zip(lanes) {
        *o = ((l[0] + l[4]) + (l[1] + l[5])) + ((l[2] + l[6]) + (l[3] + l[7]));
    }
    for k in from..r.len() {
        let (a, b) = (r[k] * u[k], r[k] * v[k]);
        out[0] += a * x[k];
        out[1] += a * y[k];
        out[2] += b * x[k];
        out[3] += b * y[k];
    }
    out
}

/// The lanes of a scaled dot reduced in [`dot_lanes`]' order, then the tail from `from` on.
#[inline(always)]
fn scaled_finish(acc: &[f64; 8], a: &[f64], w: &[f64], b: &[f64], from: usize) -> f64 {
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for k in from..a.len() {
        s += a[k] * (w[k] * b[k]);
    }
    s
}

/// Σₖ (aₖ − bₖ)² in eight lanes (vectorises), for bounds: any summation order will do.
#[inline]
pub fn sum_sq_diff(a: &[f64], b: &[f64]) -> f64 {
    sum_lanes(a, b, |x, y| (x - y) * (x - y))
}

/// 2⁻¹⁵⁰, half the smallest single-precision subnormal: the most a rounding to single
/// precision loses to underflow.
const HALF_SUBNORMAL_F32: f64 = f64::from_bits((1023 - 150) << 52);

/// Accumulator lanes of [`dot_single`] (four 8-wide registers on AVX2).
const SINGLE_LANES: usize = 32;

/// `a · b` entirely in single precision, for a decision that only needs the sign of a
/// quantity well away from zero: thirty-two accumulator lanes, with an AVX2 + FMA path chosen
/// at run time. The two paths round differently (fused or separate multiply–add); neither is
/// meant to be reproduced bit for bit, only to stay within [`single_dot_error_bound`] of the
/// double-precision [`dot_f32`] of the same row, whichever path ran.
#[inline]
pub fn dot_single(a: &[f32], b: &[f32]) -> f32 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: AVX2 and FMA are available on this CPU (checked just above).
            return unsafe { dot_single_fma(a, b) };
        }
    }
    dot_single_lanes(a, b)
}

/// A rigorous bound on |[`dot_single`]`(a, fl₃₂(z))` − [`dot_f32`]`(a, z)|` for a row `a` of
/// `n` single-precision values with Euclidean norm at most `norm_a`, and a double-precision
/// vector `z` rounded to single precision element by element, given `abs_az` ≥ Σ|aₖ zₖ|
/// (‖a‖·‖z‖ by Cauchy–Schwarz, or tighter).
///
/// With u = 2⁻²⁴ and γₖ = k·u/(1 − k·u), each lane sums ⌈n/32⌉ products (one or two
/// roundings each, γ over the lane's terms either way), the 32 lanes and the tail are then
/// summed in order (at most 64 further roundings), so with K = ⌈n/32⌉ + 64 the single-precision
/// sum is within γ_K·Σ|aₖ fl(zₖ)| of the exact Σ aₖ fl(zₖ); rounding z costs u·Σ|aₖ zₖ|; the
/// double-precision reference is within γ⁽⁶⁴⁾ₙ·Σ|aₖ zₖ|. Underflow adds at most 2⁻¹⁵⁰ per
/// rounding of a tiny value: the absolute term. Returns +∞ when an input is not finite.
pub fn single_dot_error_bound(n: usize, norm_a: f64, abs_az: f64) -> f64 {
    SingleDotBound::new(n).bound(norm_a, abs_az)
}

/// [`single_dot_error_bound`] for one length `n`, with the parts that depend on `n` alone
/// (two divisions and a square root) computed once: [`SingleDotBound::bound`] gives the same
/// value bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleDotBound {
    relative: f64,
    sqrt_n: f64,
    two_n: f64,
}

impl SingleDotBound {
    /// The bound's constants for rows of `n` values.
    pub fn new(n: usize) -> Self {
        let u32_ = f64::from(f32::EPSILON) / 2.0;
        let u64_ = f64::EPSILON / 2.0;
        let nf = n as f64;
        let k = n.div_ceil(SINGLE_LANES) as f64 + 64.0;
        Self {
            relative: gamma(k, u32_) * (1.0 + u32_) + u32_ + gamma(nf, u64_),
            sqrt_n: nf.sqrt(),
            two_n: 2.0 * nf,
        }
    }

    /// The bound for a row of norm at most `norm_a`, given `abs_az` ≥ Σ|aₖ zₖ|.
    #[inline]
    pub fn bound(&self, norm_a: f64, abs_az: f64) -> f64 {
        // Evaluated in the order of the formula as written in one expression.
        let bound = self.relative * abs_az
            + (self.sqrt_n * norm_a + self.two_n + 64.0) * HALF_SUBNORMAL_F32;
        // The bound's own arithmetic, rounded up generously.
        let bound = bound * (1.0 + 1e-9);
        if bound.is_finite() {
            bound
        } else {
            f64::INFINITY
        }
    }
}

/// γₖ = k·u/(1 − k·u), or +∞ once k·u reaches one half.
pub fn gamma(k: f64, u: f64) -> f64 {
    let ku = k * u;
    if ku < 0.5 {
        ku / (1.0 - ku)
    } else {
        f64::INFINITY
    }
}

/// [`dot_single`] with AVX2 and FMA intrinsics: four 8-wide accumulators of fused
/// multiply–adds, summed lane by lane, then the tail.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn dot_single_fma(a: &[f32], b: &[f32]) -> f32 {
    use std::arch::x86_64::{
        _mm256_fmadd_ps, _mm256_loadu_ps, _mm256_setzero_ps, _mm256_storeu_ps,
    };
    let n = a.len().min(b.len());
    let chunks = n / SINGLE_LANES;
    let (pa, pb) = (a.as_ptr(), b.as_ptr());
    let mut acc = [_mm256_setzero_ps(); SINGLE_LANES / 8];
    for c in 0..chunks {
        for (l, s) in acc.iter_mut().enumerate() {
            // SAFETY: 32·c + 8·l + 7 < n ≤ a.len(), b.len(); unaligned loads; AVX2 + FMA on.
            unsafe {
                let o = SINGLE_LANES * c + 8 * l;
                *s = _mm256_fmadd_ps(_mm256_loadu_ps(pa.add(o)), _mm256_loadu_ps(pb.add(o)), *s);
            }
        }
    }
    let mut lanes = [0.0f32; SINGLE_LANES];
    for (l, s) in acc.iter().enumerate() {
        // SAFETY: `lanes` holds 32 f32, 8·l + 7 < 32; unaligned store.
        unsafe { _mm256_storeu_ps(lanes.as_mut_ptr().add(8 * l), *s) };
    }
    let mut s = 0.0f32;
    for x in lanes {
        s += x;
    }
    for (x, y) in a[SINGLE_LANES * chunks..n]
        .iter()
        .zip(&b[SINGLE_LANES * chunks..n])
    {
        s += x * y;
    }
    s
}

/// The portable [`dot_single`]: thirty-two lanes of separate multiply and add.
#[inline(always)]
fn dot_single_lanes(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut lanes = [0.0f32; SINGLE_LANES];
    let ca = a.chunks_exact(SINGLE_LANES);
    let cb = b.chunks_exact(SINGLE_LANES);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..SINGLE_LANES {
            lanes[i] += x[i] * y[i];
        }
    }
    let mut s = 0.0f32;
    for x in lanes {
        s += x;
    }
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod dot_tests {
    #[cfg(target_arch = "x86_64")]
    use super::dot_single_fma;
    use super::{
        dot, dot_f32, dot_lanes, dot_scaled2, dot_scaled2_lanes, dot_single, dot_single_lanes,
        scaled_products2x2, scaled_products2x2_lanes, single_dot_error_bound,
    };

    /// Lengths around the lane width, and the model sizes the step runs.
    const LENGTHS: [usize; 11] = [0, 1, 7, 8, 9, 15, 16, 17, 100, 1630, 2001];

    /// A small LCG: values of mixed signs and magnitudes.
    fn values(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((state % 7) as i32 - 3)
        }
    }

    /// The single-precision screen stays within its bound of the double-precision dot on both
    /// paths, for rows with heavy cancellation and magnitudes over many decades.
    #[test]
    fn the_single_precision_screen_stays_within_its_bound_on_both_paths() {
        let mut next = values(0x51_7cc1_b727_220a);
        let mut worst = 0.0f64;
        for n in LENGTHS.into_iter().chain([31, 32, 33, 64, 3000]) {
            for trial in 0..50 {
                let a: Vec<f32> = (0..n).map(|_| next() as f32).collect();
                let mut z: Vec<f64> = (0..n).map(|_| next()).collect();
                if trial % 2 == 1 && n > 1 {
                    // Cancellation: the last element brings the dot close to zero.
                    let partial = dot_f32(&a[..n - 1], &z[..n - 1]);
                    if a[n - 1] != 0.0 {
                        z[n - 1] = -partial / f64::from(a[n - 1]);
                    }
                }
                let z32: Vec<f32> = z.iter().map(|&x| x as f32).collect();
                let exact = dot_f32(&a, &z);
                let norm_a = a.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>().sqrt();
                // The tightest bound the caller may pass: Σ|aₖ zₖ| itself.
                let abs_az: f64 = a
                    .iter()
                    .zip(&z)
                    .map(|(x, y)| (f64::from(*x) * y).abs())
                    .sum();
                let bound =
                    single_dot_error_bound(n, norm_a * (1.0 + 1e-12), abs_az * (1.0 + 1e-12));
                let mut paths = vec![dot_single_lanes(&a, &z32)];
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    // SAFETY: AVX2 and FMA are available (checked just above).
                    paths.push(unsafe { dot_single_fma(&a, &z32) });
                }
                paths.push(dot_single(&a, &z32));
                for s in paths {
                    let err = (f64::from(s) - exact).abs();
                    assert!(
                        err <= bound,
                        "n = {n}, trial {trial}: error {err:e} > bound {bound:e}"
                    );
                    if bound > 0.0 {
                        worst = worst.max(err / bound);
                    }
                }
            }
        }
        // The bound is rigorous, not tight; it must not be vacuous either.
        assert!(worst > 0.0 && worst < 1.0, "worst error / bound {worst}");
    }

    #[test]
    fn the_single_precision_screen_bound_is_infinite_for_non_finite_norms() {
        assert_eq!(
            single_dot_error_bound(100, f64::INFINITY, 1.0),
            f64::INFINITY
        );
        assert_eq!(single_dot_error_bound(100, f64::NAN, 1.0), f64::INFINITY);
        assert!(single_dot_error_bound(2000, 1.0, 1.0) < 2e-5);
    }

    #[test]
    fn the_scaled_dots_are_bit_identical_to_dots_with_the_stored_products() {
        let mut next = values(0x6a09_e667_f3bc_c909);
        for n in LENGTHS {
            let v: Vec<Vec<f64>> = (0..4).map(|_| (0..n).map(|_| next()).collect()).collect();
            let (a, w1, w2, b) = (&v[0], &v[1], &v[2], &v[3]);
            let y1: Vec<f64> = w1.iter().zip(b).map(|(w, x)| w * x).collect();
            let y2: Vec<f64> = w2.iter().zip(b).map(|(w, x)| w * x).collect();
            let (s1, s2) = dot_scaled2(a, w1, w2, b);
            let (l1, l2) = dot_scaled2_lanes(a, w1, w2, b);
            assert_eq!(s1.to_bits(), dot(a, &y1).to_bits(), "n = {n}");
            assert_eq!(s2.to_bits(), dot(a, &y2).to_bits(), "n = {n}");
            assert_eq!(
                (l1.to_bits(), l2.to_bits()),
                (s1.to_bits(), s2.to_bits()),
                "n = {n}"
            );
        }
    }

    #[test]
    fn the_scaled_products_are_bit_identical_to_dots_with_the_stored_rows() {
        let mut next = values(0x3c6e_f372_fe94_f82b);
        for n in LENGTHS {
            let v: Vec<Vec<f64>> = (0..5).map(|_| (0..n).map(|_| next()).collect()).collect();
            let (r, u, w, x, y) = (&v[0], &v[1], &v[2], &v[3], &v[4]);
            let ru: Vec<f64> = r.iter().zip(u).map(|(a, b)| a * b).collect();
            let rw: Vec<f64> = r.iter().zip(w).map(|(a, b)| a * b).collect();
            let expect = [dot(&ru, x), dot(&ru, y), dot(&rw, x), dot(&rw, y)].map(f64::to_bits);
            let got = scaled_products2x2(r, u, w, x, y).map(f64::to_bits);
            let portable = scaled_products2x2_lanes(r, u, w, x, y).map(f64::to_bits);
            assert_eq!(got, expect, "n = {n}");
            assert_eq!(portable, expect, "n = {n}");
        }
    }

    #[test]
    fn the_dispatched_dot_is_bit_identical_to_the_portable_one() {
        let mut next = values(0x2545_f491_4f6c_dd1d);
        for n in LENGTHS {
            let a: Vec<f64> = (0..n).map(|_| next()).collect();
            let b: Vec<f64> = (0..n).map(|_| next()).collect();
            let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let d = dot(&a, &b);
            assert_eq!(d.to_bits(), dot_lanes(&a, &b).to_bits(), "n = {n}");
            assert!((d - naive).abs() <= 1e-12 * (1.0 + naive.abs()), "n = {n}");
        }
    }

    #[test]
    fn the_single_precision_row_dot_is_bit_identical_to_the_portable_one_and_to_the_widened_dot() {
        let mut next = values(0x9e37_79b9_7f4a_7c15);
        for n in LENGTHS {
            let a: Vec<f32> = (0..n).map(|_| next() as f32).collect();
            let b: Vec<f64> = (0..n).map(|_| next()).collect();
            let wide: Vec<f64> = a.iter().map(|x| f64::from(*x)).collect();
            let d = dot_f32(&a, &b);
            assert_eq!(d.to_bits(), dot_lanes(&a, &b).to_bits(), "n = {n}");
            // Widening is exact, so it is the f64 dot of the widened row, bit for bit.
            assert_eq!(d.to_bits(), dot(&wide, &b).to_bits(), "n = {n}");
        }
    }
}
