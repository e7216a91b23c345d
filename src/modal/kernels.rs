//! The dot products of the modal step: the step is bound by the memory traffic of the mode
//! rows it reads, so these are its kernels.
//!
//! Both run eight independent accumulator lanes in a fixed order, with an AVX path chosen at
//! run time that performs the same operations in the same order (no FMA contraction): the
//! result is bit-identical on every machine, so a recording replays bit for bit anywhere.
//! One implementation serves rows in double and in single precision ([`RowElement`]); a
//! single-precision element is widened exactly to `f64` before it is multiplied.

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
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i].into() * y[i];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += (*x).into() * y;
    }
    s
}

#[cfg(test)]
mod dot_tests {
    use super::{dot, dot_f32, dot_lanes};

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
