//! The double-pantograph interval method (method.md, after Xu, Song and Liu).
//!
//! The leading pantograph excites waves in the contact wire; the backward wave, strengthened by
//! the Doppler effect, reaches the trailing pantograph in or out of phase depending on the
//! distance `L_p` between the two, so the standard deviation of the trailing contact force
//! varies periodically with `L_p`. Good intervals minimise it, bad ones maximise it.
//!
//! Xu, Song and Liu read the period and phase of this variation from the response of the
//! contact wire to a single constant force moving at the train speed `v`: at an observation
//! point, the uplift velocity rises to a maximum as the force approaches, drops to a minimum as
//! it passes, then fluctuates with the backward wave. The passing stage, expressed as the
//! distance the force travels during it, is `L_c`; the dominant frequency of the fluctuation is
//! `f_c`. The trailing pantograph does worst where it meets a velocity peak and best where it
//! meets a valley:
//! optimal `L_p = (2k−1)/2 · v/f_c + L_c`, bad `L_p = k · v/f_c + L_c`.
//!
//! Pure functions without I/O (no threads, files or clocks):
//!
//! * [`passage`]: `L_c` and `f_c` from the uplift history of an observation point (smoothed
//!   velocity, the three stages, the post-passage spectrum), and the combination of several
//!   observation points (support and mid-span);
//! * [`intervals`]: the optimal and bad intervals of the three formulas (Zhang et al. 2011,
//!   Liu et al. 2016, Xu–Song–Liu) for `k = 1, 2, …`, and the ones inside a sweep range;
//! * [`wave`]: the single moving force run on a line (uplift field and the histories of a
//!   support and a mid-span point) and its analysis with [`passage`] and [`intervals`];
//! * [`sweep`]: the case list of an interval sweep (speed × spacing), shards of it, one case's
//!   EN 50318 statistics, and the merge of shard results (the command line runs the cases in
//!   parallel).
//!
//! ```
//! use catenary::method::intervals::{IntervalInputs, IntervalTable};
//! # fn passage_values() -> (f64, f64) { (2.5, 40.0) }
//! let (f_c_hz, l_c_m) = passage_values(); // from passage::analyse + passage::combine
//! let inputs = IntervalInputs::new(50.0, 350.0 / 3.6, (27000.0_f64 / 1.082).sqrt())
//!     .with_passage(f_c_hz, l_c_m);
//! let table = IntervalTable::compute(&inputs, 4).unwrap();
//! assert_eq!(table.rows.len(), 12);
//! ```

pub mod damper;
pub mod intervals;
pub mod passage;
pub mod sweep;
pub mod wave;
