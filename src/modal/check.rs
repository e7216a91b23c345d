//! The dropper checks of the modal step: is dropper d slack under the state just updated?
//!
//! The exact check is the tension T − k·(r·z + u) (or T − k·(r·q + u) − c·(r·q̇) when the
//! droppers do not share one damping ratio c/k), with r the dropper's row in single precision,
//! the dot in double precision ([`dot_f32`]) and u the residual flexibility's part. It costs
//! one pass over the row per check, and a run makes about 10⁶ of them. Two screens decide
//! most checks for less, each only where it can prove that the exact check would decide the
//! same, so the run is the same bit for bit:
//!
//! 1. **Drift** (droppers sharing one c/k, no dot at all): the dropper's last value of r·z
//!    with its error bound, widened by Σ_b ‖r_b‖·‖Δz_b‖ over blocks b of [`BLOCK`] modes for
//!    every update of the state since (Cauchy–Schwarz per block). A dropper far from slack
//!    stays decided for many steps.
//! 2. **Single precision**: r·z in single precision ([`dot_single`], twice the elements per
//!    instruction, no widening), within
//!    [`single_dot_error_bound`](super::kernels::single_dot_error_bound) of the exact dot.
//!
//! The blocks matter: a dropper's elongation is a small difference of the wires'
//! displacements, so |r·z| is about 10⁻⁴ of ‖r‖·‖z‖ on EN 50318, and the bound over one
//! block (plain Cauchy–Schwarz) could not decide a single step ahead. Over blocks of 64
//! modes (sorted by frequency) it is about 65 times tighter, within a factor of two of
//! Σ|rₖzₖ|.
//!
//! Whatever neither decides (a dropper whose tension is within the bounds of zero) the exact
//! dot decides.

use super::kernels::{SingleDotBound, dot, dot_f32, dot_single, gamma};

/// Modes per block of the bounds (a divisor of the step's update block).
pub const BLOCK: usize = 64;
use super::reduced::ReducedDropper;

/// Counters of the dropper checks, by what decided them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CheckCounters {
    /// Decided by the drift bound (no dot).
    pub drift: usize,
    /// Decided by the single-precision dot.
    pub single: usize,
    /// Left to the exact dot.
    pub exact: usize,
}

/// The dropper rows in single precision and what the screens remember between updates.
#[derive(Debug, Clone)]
pub struct DropperChecks {
    /// Modes.
    m: usize,
    /// γ over the exact dot's m + 16 roundings, and its underflow term (m + 16 smallest
    /// subnormals).
    exact_gamma: f64,
    exact_underflow: f64,
    /// The single-precision dot's error bound for rows of m modes.
    single_bound: SingleDotBound,
    /// Dropper rows in single precision, `dropper × mode`: the checks read only these, which
    /// halves the step's largest memory stream (their error, ≈ 10⁻⁷ of the elongation, moves
    /// the slack threshold by micronewtons).
    rows: Vec<f32>,
    /// Blocks of [`BLOCK`] modes.
    nb: usize,
    /// Euclidean norm of each row (rounded up), and of each block of it, `dropper × block`.
    row_norms: Vec<f64>,
    row_blocks: Vec<f64>,
    /// The state the checks read (z, or q), and q̇ (only without one shared c/k), rounded to
    /// single precision by the step's update.
    state: Vec<f32>,
    state_v: Vec<f32>,
    /// Per block, at the last update: the norms of the double-precision state, of q̇ (not
    /// fused) and of the state's change since the update before (rounded up); the step's
    /// update writes their squares.
    state_blocks: Vec<f64>,
    v_blocks: Vec<f64>,
    drift_blocks: Vec<f64>,
    /// Per dropper: the last value of r·z, a bound on its distance from the exact r·z of its
    /// state, a bound on Σ|rₖ zₖ| of that state, the drift bound accumulated since, and the
    /// update it is valid for.
    last: Vec<f64>,
    last_err: Vec<f64>,
    last_abs: Vec<f64>,
    last_drift: Vec<f64>,
    last_update: Vec<u64>,
    /// Updates of the state so far (starts at 2, so that no dropper's entry is valid at
    /// first).
    updates: u64,
    /// Whether the screens run (always, outside the tests that compare them with the exact
    /// checks).
    pub(crate) enabled: bool,
    counters: CheckCounters,
}

impl DropperChecks {
    /// The checks of `droppers` rows of `m` modes (`rows` in double precision,
    /// `dropper × mode`); `fused` when the droppers share one c/k (the state is z).
    pub fn new(rows: &[f64], m: usize, droppers: usize, fused: bool) -> Self {
        let rows: Vec<f32> = rows.iter().map(|&x| x as f32).collect();
        let nb = m.div_ceil(BLOCK);
        let up = 1.0 + 1e-12;
        let norm = |r: &[f32]| {
            let sq: f64 = r.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
            sq.sqrt() * up
        };
        let mut row_norms = vec![0.0; droppers];
        let mut row_blocks = vec![0.0; droppers * nb];
        for (d, r) in rows.chunks_exact(m.max(1)).take(droppers).enumerate() {
            row_norms[d] = norm(r);
            for (b, rb) in r.chunks(BLOCK).enumerate() {
                row_blocks[d * nb + b] = norm(rb);
            }
        }
        Self {
            m,
            exact_gamma: gamma(m as f64 + 16.0, f64::EPSILON / 2.0),
            exact_underflow: (m as f64 + 16.0) * f64::from_bits(1),
            single_bound: SingleDotBound::new(m),
            rows,
            nb,
            row_norms,
            row_blocks,
            state: vec![0.0; m],
            state_v: if fused { Vec::new() } else { vec![0.0; m] },
            state_blocks: vec![0.0; nb],
            v_blocks: vec![0.0; nb],
            drift_blocks: vec![f64::INFINITY; nb],
            last: vec![0.0; droppers],
            last_err: vec![0.0; droppers],
            last_abs: vec![0.0; droppers],
            last_drift: vec![0.0; droppers],
            last_update: vec![0; droppers],
            updates: 2,
            enabled: true,
            counters: CheckCounters::default(),
        }
    }

    /// What the step's update writes: the single-precision state z (or q) and q̇ (empty when
    /// the droppers share one c/k), and per block of [`BLOCK`] modes the sums of squares of
    /// the double-precision state, of its change since the last update (fused) and of q̇
    /// (not fused), each summed in any order.
    pub fn update_mut(&mut self) -> UpdateBuffers<'_> {
        UpdateBuffers {
            state: &mut self.state,
            state_v: &mut self.state_v,
            state_sq: &mut self.state_blocks,
            drift_sq: &mut self.drift_blocks,
            v_sq: &mut self.v_blocks,
        }
    }

    /// Ends an update of the state ([`DropperChecks::update_mut`] filled).
    pub fn updated(&mut self) {
        // A sum of at most BLOCK squares is within γ of its value; rounded up well beyond.
        let up = 1.0 + 4.0 * (BLOCK as f64 + 16.0) * f64::EPSILON;
        for x in self
            .state_blocks
            .iter_mut()
            .chain(self.drift_blocks.iter_mut())
            .chain(self.v_blocks.iter_mut())
        {
            *x = x.sqrt() * up;
        }
        self.updates += 1;
    }

    /// Σ_b ‖r_b‖·‖x_b‖ ≥ Σₖ |rₖ xₖ| for dropper d and the block norms of x.
    fn block_bound(&self, d: usize, x_blocks: &[f64]) -> f64 {
        let r = &self.row_blocks[d * self.nb..(d + 1) * self.nb];
        dot(r, x_blocks) * (1.0 + 4.0 * (self.nb as f64 + 16.0) * f64::EPSILON)
    }

    /// Whether the state of the last update is finite (its sums of squares are); `false` may
    /// also be an overflow of a sum.
    pub fn state_is_finite(&self) -> bool {
        self.state_blocks.iter().all(|x| x.is_finite())
    }

    /// By what the checks were decided so far.
    pub fn counters(&self) -> CheckCounters {
        self.counters
    }

    /// The dropper's row in single precision.
    pub fn row(&self, d: usize) -> &[f32] {
        &self.rows[d * self.m..(d + 1) * self.m]
    }

    /// Whether dropper `d` (`e`) is slack, with `ures` the residual flexibility's part of
    /// its elongation, `state` the double-precision z (fused) or q, and `v` q̇ (not fused).
    /// The answer is that of the exact check.
    pub fn is_slack(
        &mut self,
        d: usize,
        e: &ReducedDropper,
        ures: f64,
        state: &[f64],
        v: &[f64],
    ) -> bool {
        let (k, c) = (e.stiffness_n_per_m, e.damping_n_s_per_m);
        let fused = self.state_v.is_empty();
        let norm_r = self.row_norms[d];
        // The exact dot's distance from r·z, given abs ≥ Σ|rₖ zₖ| (eight lanes of ⌈m/8⌉
        // terms, the reduction and the tail: well within γ over m + 16 terms; underflow, at
        // most the smallest subnormal per rounding).
        let (exact_gamma, exact_underflow) = (self.exact_gamma, self.exact_underflow);
        let exact_err = |abs: f64| exact_gamma * abs + exact_underflow;
        let single_bound = self.single_bound;
        // t = T − k·(s + u) is decreasing in s: the interval [s_lo, s_hi] of s gives the
        // interval of t, widened by the rounding of the few operations of t itself.
        let decide = |s_lo: f64, s_hi: f64| -> Option<bool> {
            let size = e.tension_n.abs() + k.abs() * (s_lo.abs().max(s_hi.abs()) + ures.abs());
            let margin = 8.0 * f64::EPSILON * size;
            let t_lo = e.tension_n - k * (s_hi + ures);
            let t_hi = e.tension_n - k * (s_lo + ures);
            if t_lo > margin {
                Some(false)
            } else if t_hi < -margin {
                Some(true)
            } else {
                None
            }
        };
        let screens = self.enabled && k > 0.0;
        if fused && screens {
            // 1. Drift: valid only when the entry was carried through the previous update.
            if self.last_update[d] + 1 == self.updates {
                self.last_drift[d] += self.block_bound(d, &self.drift_blocks);
                // Σ|rₖ zₖ| now is at most its bound then plus the drift since.
                let abs = self.last_abs[d] + self.last_drift[d];
                let width =
                    (self.last_err[d] + self.last_drift[d] + exact_err(abs)) * (1.0 + 1e-12);
                if let Some(slack) = decide(self.last[d] - width, self.last[d] + width) {
                    self.last_update[d] = self.updates;
                    self.counters.drift += 1;
                    return slack;
                }
            }
            // 2. Single precision.
            let abs = self.block_bound(d, &self.state_blocks);
            let s = f64::from(dot_single(self.row(d), &self.state));
            let b = single_bound.bound(norm_r, abs);
            self.remember(d, s, b, abs);
            if let Some(slack) = decide(s - b, s + b) {
                self.counters.single += 1;
                return slack;
            }
        } else if screens {
            let abs = self.block_bound(d, &self.state_blocks);
            let r = self.row(d);
            let sq = f64::from(dot_single(r, &self.state));
            let sv = f64::from(dot_single(r, &self.state_v));
            let bq = single_bound.bound(norm_r, abs);
            let bv = single_bound.bound(norm_r, self.block_bound(d, &self.v_blocks));
            let t = e.tension_n - k * (sq + ures) - c * sv;
            let size = e.tension_n.abs()
                + k.abs() * (sq.abs() + bq + ures.abs())
                + c.abs() * (sv.abs() + bv);
            let margin = k.abs() * bq + c.abs() * bv + 8.0 * f64::EPSILON * size;
            if t > margin || t < -margin {
                self.counters.single += 1;
                return t < 0.0;
            }
        }
        // 3. The exact check.
        self.counters.exact += 1;
        let r = self.row(d);
        let t = if fused {
            let s = dot_f32(r, state);
            if self.enabled {
                let abs = self.block_bound(d, &self.state_blocks);
                self.remember(d, s, exact_err(abs), abs);
            }
            e.tension_n - k * (s + ures)
        } else {
            e.tension_n - k * (dot_f32(r, state) + ures) - c * dot_f32(r, v)
        };
        t < 0.0
    }

    /// Remembers `s` as dropper d's r·z at this update, within `err` of the exact value, with
    /// `abs` ≥ Σ|rₖ zₖ|.
    fn remember(&mut self, d: usize, s: f64, err: f64, abs: f64) {
        self.last[d] = s;
        self.last_err[d] = err;
        self.last_abs[d] = abs;
        self.last_drift[d] = 0.0;
        self.last_update[d] = self.updates;
    }
}

/// The buffers the step's update fills ([`DropperChecks::update_mut`]).
pub struct UpdateBuffers<'a> {
    /// z (or q) in single precision, per mode.
    pub state: &'a mut [f32],
    /// q̇ in single precision, per mode (empty when fused).
    pub state_v: &'a mut [f32],
    /// Per block: Σ of the squares of the double-precision state.
    pub state_sq: &'a mut [f64],
    /// Per block: Σ of the squares of the state's change (fused).
    pub drift_sq: &'a mut [f64],
    /// Per block: Σ of the squares of q̇ (not fused).
    pub v_sq: &'a mut [f64],
}

#[cfg(test)]
mod tests {
    use super::{BLOCK, DropperChecks};
    use crate::modal::kernels::{dot, dot_f32, sum_sq_diff};
    use crate::modal::reduced::ReducedDropper;

    /// A small LCG in [−0.5, 0.5).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// Fills the update buffers from `z` (and its previous value) as the step does.
    fn update(checks: &mut DropperChecks, z: &[f64], z_old: &[f64]) {
        let buf = checks.update_mut();
        for (s, x) in buf.state.iter_mut().zip(z) {
            *s = *x as f32;
        }
        for (b, c0) in (0..z.len()).step_by(BLOCK).enumerate() {
            let c1 = (c0 + BLOCK).min(z.len());
            buf.state_sq[b] = dot(&z[c0..c1], &z[c0..c1]);
            buf.drift_sq[b] = sum_sq_diff(&z[c0..c1], &z_old[c0..c1]);
        }
        checks.updated();
    }

    /// Along a random walk of the state that takes every dropper's tension back and forth
    /// through zero, every decision equals the exact check's, and each of the three ways
    /// decides some.
    #[test]
    fn every_decision_is_the_exact_one_along_a_walk_through_the_threshold() {
        let (m, nd) = (300, 6);
        let mut next = uniform(0x1234_5678_9abc_def1);
        // Rows with large low-mode parts that cancel in r·z, as a dropper's do.
        let rows: Vec<f64> = (0..nd * m)
            .map(|i| next() * if i % m < 40 { 1.0 } else { 0.05 })
            .collect();
        let mut checks = DropperChecks::new(&rows, m, nd, true);
        let r32: Vec<Vec<f32>> = (0..nd).map(|d| checks.row(d).to_vec()).collect();
        let mut z: Vec<f64> = (0..m).map(|_| next()).collect();
        let mut z_old = z.clone();
        let droppers: Vec<ReducedDropper> = (0..nd)
            .map(|d| ReducedDropper {
                station: d,
                stiffness_n_per_m: 1e5,
                damping_n_s_per_m: 0.0,
                // The tension at the start: zero for the first dropper, near it for others.
                tension_n: 1e5 * dot_f32(&r32[d], &z) * (1.0 + 1e-3 * d as f64),
            })
            .collect();
        let z0 = z.clone();
        let (mut decided, mut flips) = ([0usize; 2], 0);
        let mut slack = vec![false; nd];
        for step in 0..4000 {
            // Slow low modes pulled back toward the start (so that the tensions cross zero
            // again and again), fast small high modes, and now and then a jump.
            for (k, x) in z.iter_mut().enumerate() {
                let scale = if k < 40 { 1e-3 } else { 1e-5 };
                *x += scale * next() - 0.01 * (*x - z0[k])
                    + if step % 997 == 0 { 0.1 * next() } else { 0.0 };
            }
            update(&mut checks, &z, &z_old);
            z_old.copy_from_slice(&z);
            for (d, e) in droppers.iter().enumerate() {
                let ures = 1e-9 * next();
                let exact = e.tension_n - e.stiffness_n_per_m * (dot_f32(&r32[d], &z) + ures) < 0.0;
                let before = checks.counters();
                assert_eq!(
                    checks.is_slack(d, e, ures, &z, &[]),
                    exact,
                    "step {step}, dropper {d}"
                );
                let after = checks.counters();
                flips += usize::from(exact != slack[d]);
                slack[d] = exact;
                decided[0] += after.drift - before.drift;
                decided[1] += after.single - before.single;
            }
        }
        let c = checks.counters();
        assert!(c.drift > 0 && c.single > 0 && c.exact > 0, "{c:?}");
        assert!(flips > 100, "{flips} changes of state");
        assert_eq!(decided, [c.drift, c.single]);
    }
}
