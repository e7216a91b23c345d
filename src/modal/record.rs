//! Block recording of an offline modal run: the CW uplift at every support and the dropper
//! forces, computed as matrix products over blocks of state snapshots.
//!
//! Recorded one step at a time, each support costs one dot product of a mode row with q per
//! step and each dropper two every sample: 21 rows per step and 180 × 2 per sample on the
//! EN 50318 line, more memory traffic than the step itself at 2 840 modes, because every row
//! is streamed again for every snapshot. Collecting the snapshots (one copy of q, and of v at
//! a dropper sample) and multiplying the rows by a block of them at once reads each row once
//! per block: the matrix product is compute-bound instead of memory-bound. The residual
//! flexibility's part (a few banded entries near the interface forces) and the slack flags
//! are taken per snapshot, when they are current. The values equal the per-step ones up to
//! the summation order (≈ 1e-16 relative).

use super::reduced::ReducedModel;
use super::step::ModalStepper;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// Snapshots per support block (m × 64 doubles: 1.5 MB at 2 840 modes).
pub const SUPPORT_BLOCK: usize = 64;
/// Snapshots per dropper block (two m × 16 blocks, q and v).
pub const DROPPER_BLOCK: usize = 16;

/// Collects snapshots of a [`ModalStepper`] and turns them into support uplifts and dropper
/// forces a block at a time.
#[derive(Debug, Clone)]
pub struct BlockRecorder {
    modes: usize,
    support_stations: Vec<usize>,
    /// `supports × modes`, row-major: the CW w row of every support station.
    support_rows: Vec<f64>,
    /// `modes × SUPPORT_BLOCK`, column-major: q of each pending snapshot.
    support_q: Vec<f64>,
    /// `supports × SUPPORT_BLOCK`, column-major: the residual part of each pending snapshot.
    support_residual: Vec<f64>,
    support_pending: usize,
    /// `modes × DROPPER_BLOCK` each, column-major: q and v of each pending dropper sample.
    dropper_q: Vec<f64>,
    dropper_v: Vec<f64>,
    /// `droppers × DROPPER_BLOCK`, column-major: residual parts and slack flags.
    dropper_residual: Vec<f64>,
    dropper_slack: Vec<bool>,
    dropper_pending: usize,
    /// Scratch for the products (`max(supports, droppers) × block`, two of them).
    product_q: Vec<f64>,
    product_v: Vec<f64>,
}

/// Where the recorder delivers: one value per support per snapshot, one force vector per
/// dropper sample.
pub trait RecordSink {
    /// Uplift of every support at one snapshot, in support order \[m\].
    fn support_uplift(&mut self, uplift_m: &[f64]);
    /// Force of every dropper at one sample (0 when slack) \[N\].
    fn dropper_forces(&mut self, forces_n: &[f64]);
}

impl BlockRecorder {
    /// A recorder for the supports and droppers of `model`.
    pub fn new(model: &ReducedModel) -> Self {
        let m = model.mode_count();
        let ns = model.support_stations.len();
        let nd = model.droppers.len();
        let mut support_rows = Vec::with_capacity(ns * m);
        for &s in &model.support_stations {
            support_rows.extend_from_slice(model.cw_w_row(s));
        }
        let rows = ns.max(nd);
        Self {
            modes: m,
            support_stations: model.support_stations.clone(),
            support_rows,
            support_q: vec![0.0; m * SUPPORT_BLOCK],
            support_residual: vec![0.0; ns * SUPPORT_BLOCK],
            support_pending: 0,
            dropper_q: vec![0.0; m * DROPPER_BLOCK],
            dropper_v: vec![0.0; m * DROPPER_BLOCK],
            dropper_residual: vec![0.0; nd * DROPPER_BLOCK],
            dropper_slack: vec![false; nd * DROPPER_BLOCK],
            dropper_pending: 0,
            product_q: vec![0.0; rows * SUPPORT_BLOCK.max(DROPPER_BLOCK)],
            product_v: vec![0.0; rows * DROPPER_BLOCK],
        }
    }

    /// Takes the supports' snapshot of the present state; delivers a block when it is full.
    pub fn support_snapshot(&mut self, sim: &ModalStepper<'_>, sink: &mut dyn RecordSink) {
        let (m, ns, j) = (
            self.modes,
            self.support_stations.len(),
            self.support_pending,
        );
        self.support_q[j * m..(j + 1) * m].copy_from_slice(sim.modal_displacement());
        for (k, &s) in self.support_stations.iter().enumerate() {
            self.support_residual[j * ns + k] = sim.cw_station_residual_m(s);
        }
        self.support_pending += 1;
        if self.support_pending == SUPPORT_BLOCK {
            self.flush_supports(sink);
        }
    }

    /// Takes a dropper sample of the present state; delivers a block when it is full.
    pub fn dropper_snapshot(&mut self, sim: &ModalStepper<'_>, sink: &mut dyn RecordSink) {
        let m = self.modes;
        let nd = sim.model().droppers.len();
        let j = self.dropper_pending;
        self.dropper_q[j * m..(j + 1) * m].copy_from_slice(sim.modal_displacement());
        self.dropper_v[j * m..(j + 1) * m].copy_from_slice(sim.modal_velocity());
        for d in 0..nd {
            let slack = sim.dropper_slack(d);
            self.dropper_slack[j * nd + d] = slack;
            // The residual part only matters for a taut dropper.
            self.dropper_residual[j * nd + d] = if slack {
                0.0
            } else {
                sim.dropper_residual_m(d)
            };
        }
        self.dropper_pending += 1;
        if self.dropper_pending == DROPPER_BLOCK {
            self.flush_droppers(sim.model(), sink);
        }
    }

    /// Delivers every pending snapshot (call once at the end of the run).
    pub fn finish(&mut self, model: &ReducedModel, sink: &mut dyn RecordSink) {
        self.flush_supports(sink);
        self.flush_droppers(model, sink);
    }

    fn flush_supports(&mut self, sink: &mut dyn RecordSink) {
        let (m, ns, n) = (
            self.modes,
            self.support_stations.len(),
            self.support_pending,
        );
        if n == 0 {
            return;
        }
        let out = &mut self.product_q[..ns * n];
        multiply(&self.support_rows, ns, m, &self.support_q[..m * n], n, out);
        for j in 0..n {
            let col = &mut out[j * ns..(j + 1) * ns];
            for (u, r) in col
                .iter_mut()
                .zip(&self.support_residual[j * ns..(j + 1) * ns])
            {
                *u += r;
            }
            sink.support_uplift(col);
        }
        self.support_pending = 0;
    }

    fn flush_droppers(&mut self, model: &ReducedModel, sink: &mut dyn RecordSink) {
        let (m, nd, n) = (self.modes, model.droppers.len(), self.dropper_pending);
        if n == 0 {
            return;
        }
        let rq = &mut self.product_q[..nd * n];
        multiply(&model.dropper_rows, nd, m, &self.dropper_q[..m * n], n, rq);
        let rv = &mut self.product_v[..nd * n];
        multiply(&model.dropper_rows, nd, m, &self.dropper_v[..m * n], n, rv);
        for j in 0..n {
            let col = j * nd..(j + 1) * nd;
            let forces = &mut rq[col.clone()];
            for (d, f) in forces.iter_mut().enumerate() {
                let i = j * nd + d;
                let e = model.droppers[d];
                *f = if self.dropper_slack[i] {
                    0.0
                } else {
                    let t = e.tension_n
                        - e.stiffness_n_per_m * (*f + self.dropper_residual[i])
                        - e.damping_n_s_per_m * rv[i];
                    t.max(0.0)
                };
            }
            sink.dropper_forces(forces);
        }
        self.dropper_pending = 0;
    }
}

/// `out (rows × n, column-major) = a (rows × m, row-major) · b (m × n, column-major)`.
fn multiply(a: &[f64], rows: usize, m: usize, b: &[f64], n: usize, out: &mut [f64]) {
    if rows == 0 || n == 0 {
        return;
    }
    let a = MatRef::from_row_major_slice(a, rows, m);
    let b = MatRef::from_column_major_slice(b, m, n);
    let c = MatMut::from_column_major_slice_mut(out, rows, n);
    matmul(c, Accum::Replace, a, b, 1.0, Par::Seq);
}

#[cfg(test)]
mod tests {
    use super::{BlockRecorder, DROPPER_BLOCK, RecordSink, SUPPORT_BLOCK};
    use crate::modal::short_case::short_double_case;
    use crate::modal::step::ModalStepper;

    #[derive(Default)]
    struct Collected {
        uplift: Vec<Vec<f64>>,
        forces: Vec<Vec<f64>>,
    }

    impl RecordSink for Collected {
        fn support_uplift(&mut self, uplift_m: &[f64]) {
            self.uplift.push(uplift_m.to_vec());
        }
        fn dropper_forces(&mut self, forces_n: &[f64]) {
            self.forces.push(forces_n.to_vec());
        }
    }

    fn close(a: f64, b: f64, scale: f64) -> bool {
        (a - b).abs() <= 1e-12 * scale
    }

    /// The blocks deliver what the stepper's own per-row accessors give at every snapshot, in
    /// order, partial last blocks included, with droppers slack and taut.
    #[test]
    fn blocks_equal_the_per_step_values() {
        let case = short_double_case();
        let model = &case.model;
        let mut sim = ModalStepper::new(model, &case.starts, &[], case.settings).unwrap();
        let mut recorder = BlockRecorder::new(model);
        let mut got = Collected::default();
        let (mut want_uplift, mut want_forces) = (Vec::new(), Vec::new());
        let mut f = vec![0.0; model.droppers.len()];
        let (mut slack_seen, mut taut_seen) = (false, false);
        let steps = 3 * SUPPORT_BLOCK + 5;
        for step in 0..steps {
            if step > 0 {
                sim.step().unwrap();
            }
            recorder.support_snapshot(&sim, &mut got);
            want_uplift.push(
                model
                    .support_stations
                    .iter()
                    .map(|&s| sim.cw_station_displacement_m(s))
                    .collect::<Vec<_>>(),
            );
            if step % 3 == 0 {
                recorder.dropper_snapshot(&sim, &mut got);
                sim.dropper_forces_into(&mut f);
                slack_seen |= (0..f.len()).any(|d| sim.dropper_slack(d));
                taut_seen |= f.iter().any(|&x| x > 0.0);
                want_forces.push(f.clone());
            }
        }
        recorder.finish(model, &mut got);
        assert!(want_forces.len() % DROPPER_BLOCK != 0 && steps % SUPPORT_BLOCK != 0);
        assert!(
            slack_seen && taut_seen,
            "slack {slack_seen}, taut {taut_seen}"
        );
        assert_eq!(got.uplift.len(), want_uplift.len());
        assert_eq!(got.forces.len(), want_forces.len());
        let umax = want_uplift
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        for (j, (g, w)) in got.uplift.iter().zip(&want_uplift).enumerate() {
            for (k, (a, b)) in g.iter().zip(w).enumerate() {
                assert!(
                    close(*a, *b, umax),
                    "uplift snapshot {j} support {k}: {a} vs {b}"
                );
            }
        }
        for (j, (g, w)) in got.forces.iter().zip(&want_forces).enumerate() {
            for (d, (a, b)) in g.iter().zip(w).enumerate() {
                assert!(
                    close(*a, *b, 1e3),
                    "force sample {j} dropper {d}: {a} vs {b}"
                );
            }
        }
    }
}
