//! Statics benchmarks on the EN 50318 reference line.
//!
//! - `statics_prepare`: mesh, shape finding and assembly of the linearised structure, for 10, 20
//!   and 29 spans (29 is the line length of the double-pantograph study).
//! - `statics_analyse_29_spans`: `prepare` plus the elasticity at the 11 points of the middle
//!   span (one linear and one tension-only solve per point), i.e. `catenary static`.
//!
//! Run with `cargo bench --bench statics`; method and figures in `docs/performance.md`.

use catenary::model::Line;
use catenary::reference::en50318;
use catenary::statics::{DEFAULT_ELASTICITY_FORCE_N, analyse, prepare};
use divan::Bencher;

fn main() {
    divan::main();
}

fn reference_line(spans: usize) -> Line {
    en50318::line()
        .expect("built-in EN 50318 line")
        .with_span_count(spans)
}

#[divan::bench(args = [10, 20, 29], sample_count = 20)]
fn statics_prepare(bencher: Bencher, spans: usize) {
    let line = reference_line(spans);
    bencher.bench(|| prepare(divan::black_box(&line)).expect("prepare"));
}

#[divan::bench(sample_count = 10)]
fn statics_analyse_29_spans(bencher: Bencher) {
    let line = reference_line(29);
    bencher
        .bench(|| analyse(divan::black_box(&line), DEFAULT_ELASTICITY_FORCE_N).expect("analyse"));
}
