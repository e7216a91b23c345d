//! The step's first pass over the modes: the free response, the contact rows and the products
//! of the interface system that are constant over the step's active-set iterations, a block
//! of modes at a time.
//!
//! Separately these are a pass each: the free response (q̃, ṽ, z̃), one per contact row, one
//! per dot of a contact row with q̃ and with b₁q∘r (every pair of pantographs), and one per
//! slack dropper (its force under the free response). Here every array is read once: a block
//! of [`PREPARE_BLOCK`] modes is computed and then used by every product while it is still
//! in the L1 cache. (The slack droppers' entries with the contact rows come from products per
//! station instead, `step_entries.rs`.)
//!
//! The products are accumulated in the eight lanes and the order of [`super::kernels::dot`]
//! and [`super::kernels::dot_scaled2`] (lane i sums the elements 8c + i in order of c; the
//! lanes reduced as ((0 + 4) + (1 + 5)) + ((2 + 6) + (3 + 7)); the tail of m mod 8 elements
//! added last, in order), carried from block to block: the values are those of the separate
//! passes bit for bit.

use super::ModalStepper;

/// Modes per block of the pass (a multiple of the dots' eight lanes; about twenty arrays of
/// a block fit the L1 cache).
pub(super) const PREPARE_BLOCK: usize = 128;
const _: () = assert!(PREPARE_BLOCK % 8 == 0);

/// Accumulator lanes of one product.
pub(super) type Lanes = [f64; 8];

/// Products per slack dropper: r·z̃ (fused), or r·q̃ and r·ṽ.
const DROPPER_FREE: usize = 2;

/// The lanes a stepper with `pantographs` and at most `slack` droppers slack needs.
pub(super) fn lane_count(pantographs: usize, slack: usize) -> usize {
    pantographs + pantographs * pantographs + slack * DROPPER_FREE
}

/// Σ a·b over whole chunks of eight, into the lanes.
#[inline(always)]
fn add_dot(acc: &mut Lanes, a: &[f64], b: &[f64]) {
    for (x, y) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
}

/// Σ a·(w·b) over whole chunks of eight, into the lanes.
#[inline(always)]
fn add_scaled(acc: &mut Lanes, a: &[f64], w: &[f64], b: &[f64]) {
    for ((x, u), y) in a
        .chunks_exact(8)
        .zip(w.chunks_exact(8))
        .zip(b.chunks_exact(8))
    {
        for i in 0..8 {
            acc[i] += x[i] * (u[i] * y[i]);
        }
    }
}

/// The lanes reduced in [`super::kernels::dot`]'s order.
#[inline(always)]
fn reduce(acc: &Lanes) -> f64 {
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// The reduced lanes and the tail `from..` of Σ a·b.
#[inline(always)]
fn finish_dot(acc: &Lanes, a: &[f64], b: &[f64], from: usize) -> f64 {
    let mut s = reduce(acc);
    for k in from..a.len() {
        s += a[k] * b[k];
    }
    s
}

/// The reduced lanes and the tail `from..` of Σ a·(w·b).
#[inline(always)]
fn finish_scaled(acc: &Lanes, a: &[f64], w: &[f64], b: &[f64], from: usize) -> f64 {
    let mut s = reduce(acc);
    for k in from..a.len() {
        s += a[k] * (w[k] * b[k]);
    }
    s
}

impl ModalStepper<'_> {
    /// The free response q̃, ṽ (and z̃) at n+1, the contact row of every slot at its weights
    /// (`Slot::weights`, set for n+1), r_p·q̃ and r_p·(b₁q∘r_p') + R(p, p') of every pair, and
    /// for the droppers slack at the start of the step their free-response force (stamped
    /// with the step's stamp, so that `fill_dropper_entries` computes only those of droppers
    /// that go slack during the step). `moving_forces`: whether p_ext holds the moving forces
    /// at n+1.
    #[inline(always)]
    pub(super) fn prepare_pass(&mut self, moving_forces: bool) {
        let m = self.model.mode_count();
        let np = self.slots.len();
        let model = self.model;
        let mut lanes = std::mem::take(&mut self.lanes);
        let ns = self
            .slack_list
            .len()
            .min((lanes.len() - np - np * np) / DROPPER_FREE);
        let used = np + np * np + ns * DROPPER_FREE;
        lanes[..used].iter_mut().for_each(|l| *l = [0.0; 8]);
        let (l_free, rest) = lanes[..used].split_at_mut(np);
        let (l_cc, l_drop) = rest.split_at_mut(np * np);
        let whole = m / 8 * 8;
        let ratio = self.dropper_ratio_s;
        let mut lo = 0;
        while lo < m {
            let hi = (lo + PREPARE_BLOCK).min(m);
            // Free response of the block (the same expressions as a pass over all modes).
            {
                let (q, v, p0, p1) = (
                    &self.q[lo..hi],
                    &self.v[lo..hi],
                    &self.p_prev[lo..hi],
                    &self.p_ext[lo..hi],
                );
                let (a11, a12, a21, a22) = (
                    &self.a11[lo..hi],
                    &self.a12[lo..hi],
                    &self.a21[lo..hi],
                    &self.a22[lo..hi],
                );
                let (b0q, b1q, b0v, b1v) = (
                    &self.b0q[lo..hi],
                    &self.b1q[lo..hi],
                    &self.b0v[lo..hi],
                    &self.b1v[lo..hi],
                );
                let n = hi - lo;
                let (q_pred, v_pred) = (&mut self.q_pred[lo..hi], &mut self.v_pred[lo..hi]);
                // z̃ = q̃ + (c/k)·ṽ in the same pass when the droppers share one c/k.
                // Without moving forces p₁ = 0, and its terms (±0 added last) are left out:
                // the same values, three arrays fewer to read.
                match (ratio, moving_forces) {
                    (Some(ratio), true) => {
                        let z_pred = &mut self.z_pred[lo..hi];
                        for k in 0..n {
                            let (q, v, p0, p1) = (q[k], v[k], p0[k], p1[k]);
                            let qn = a11[k] * q + a12[k] * v + b0q[k] * p0 + b1q[k] * p1;
                            let vn = a21[k] * q + a22[k] * v + b0v[k] * p0 + b1v[k] * p1;
                            q_pred[k] = qn;
                            v_pred[k] = vn;
                            z_pred[k] = qn + ratio * vn;
                        }
                    }
                    (Some(ratio), false) => {
                        let z_pred = &mut self.z_pred[lo..hi];
                        for k in 0..n {
                            let (q, v, p0) = (q[k], v[k], p0[k]);
                            let qn = a11[k] * q + a12[k] * v + b0q[k] * p0;
                            let vn = a21[k] * q + a22[k] * v + b0v[k] * p0;
                            q_pred[k] = qn;
                            v_pred[k] = vn;
                            z_pred[k] = qn + ratio * vn;
                        }
                    }
                    (None, true) => {
                        for k in 0..n {
                            let (q, v, p0, p1) = (q[k], v[k], p0[k], p1[k]);
                            q_pred[k] = a11[k] * q + a12[k] * v + b0q[k] * p0 + b1q[k] * p1;
                            v_pred[k] = a21[k] * q + a22[k] * v + b0v[k] * p0 + b1v[k] * p1;
                        }
                    }
                    (None, false) => {
                        for k in 0..n {
                            let (q, v, p0) = (q[k], v[k], p0[k]);
                            q_pred[k] = a11[k] * q + a12[k] * v + b0q[k] * p0;
                            v_pred[k] = a21[k] * q + a22[k] * v + b0v[k] * p0;
                        }
                    }
                }
            }
            // The contact rows of the block (the sums of `ReducedModel::contact_row_into`).
            for s in self.slots.iter_mut() {
                let (e, w) = s.weights;
                let (r0, r1) = (&model.cw_w_row(e)[lo..hi], &model.cw_rot_row(e)[lo..hi]);
                let (r2, r3) = (
                    &model.cw_w_row(e + 1)[lo..hi],
                    &model.cw_rot_row(e + 1)[lo..hi],
                );
                let row = &mut s.row[lo..hi];
                for k in 0..hi - lo {
                    row[k] = w[0] * r0[k] + w[1] * r1[k] + w[2] * r2[k] + w[3] * r3[k];
                }
            }
            // The products over the block's whole chunks of eight.
            let c_hi = hi.min(whole);
            if lo < c_hi {
                let b1q = &self.b1q[lo..c_hi];
                let q_pred = &self.q_pred[lo..c_hi];
                for (p, s) in self.slots.iter().enumerate() {
                    let row = &s.row[lo..c_hi];
                    add_dot(&mut l_free[p], row, q_pred);
                    for (p2, s2) in self.slots.iter().enumerate() {
                        add_scaled(&mut l_cc[p * np + p2], row, b1q, &s2.row[lo..c_hi]);
                    }
                }
                for (j, &d) in self.slack_list[..ns].iter().enumerate() {
                    let r = &model.dropper_row(d)[lo..c_hi];
                    let l_f = &mut l_drop[j * DROPPER_FREE..][..DROPPER_FREE];
                    match ratio {
                        Some(_) => add_dot(&mut l_f[0], r, &self.z_pred[lo..c_hi]),
                        None => {
                            add_dot(&mut l_f[0], r, q_pred);
                            add_dot(&mut l_f[1], r, &self.v_pred[lo..c_hi]);
                        }
                    }
                }
            }
            lo = hi;
        }
        // The lanes reduced, the tails added and the scalar parts of the entries.
        let res = &model.residual;
        let b1q = &self.b1q[..m];
        for (p, s) in self.slots.iter().enumerate() {
            self.c_free[p] = finish_dot(&l_free[p], &s.row[..m], &self.q_pred[..m], whole);
            for (p2, s2) in self.slots.iter().enumerate() {
                let rr = finish_scaled(&l_cc[p * np + p2], &s.row[..m], b1q, &s2.row[..m], whole);
                self.cc[p * np + p2] = rr + res.between(&s.vec, &s2.vec);
            }
        }
        for (j, &d) in self.slack_list[..ns].iter().enumerate() {
            let e = model.droppers[d];
            let r = &model.dropper_row(d)[..m];
            let l = &l_drop[j * DROPPER_FREE..][..DROPPER_FREE];
            self.d_free_stamp[d] = self.stamp;
            self.d_free[d] = match ratio {
                Some(_) => e.stiffness_n_per_m * finish_dot(&l[0], r, &self.z_pred[..m], whole),
                None => {
                    e.stiffness_n_per_m * finish_dot(&l[0], r, &self.q_pred[..m], whole)
                        + e.damping_n_s_per_m * finish_dot(&l[1], r, &self.v_pred[..m], whole)
                }
            };
        }
        self.lanes = lanes;
    }
}
