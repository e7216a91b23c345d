//! Modal truncation augmentation: the dropper pseudo-modes are orthogonal to the kept modes,
//! make the basis statically complete for the dropper forces, add nothing to a complete basis,
//! and bring the truncated model's extremes close to the full model's.

use super::{full_outcome, modal_opts, short_line};
use catenary::fem::sparse::matvec_into;
use catenary::modal::augment::{augment, augment_with_droppers};
use catenary::modal::line_modes::{LineModes, line_modes, line_modes_dense};
use catenary::modal::simulate::simulate_modal;
use catenary::modal::{ReducedModel, reduce_with};
use catenary::model::Line;
use catenary::reference::en50318;
use catenary::statics::{Prepared, prepare};

/// A 3-span line at 0.5 m and its modes below 40 Hz.
fn three_spans_below_40_hz() -> (Line, Prepared, LineModes) {
    let line = short_line(3, 0.5, true);
    let p = prepare(&line).unwrap();
    let kept = line_modes(&p.structure, 40.0).unwrap();
    (line, p, kept)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn pseudo_modes_are_orthonormal_to_the_kept_modes_and_lie_above_them() {
    let (_, p, kept) = three_spans_below_40_hz();
    let s = &p.structure;
    for per in [1, 2] {
        let (aug, info) = augment(s, &kept, per).unwrap();
        check_orthonormal(s, &kept, &aug, &info);
        assert_eq!(
            info.added,
            per * s.droppers.len(),
            "{per} pseudo-modes per dropper"
        );
    }
}

fn check_orthonormal(
    s: &catenary::fem::Structure,
    kept: &LineModes,
    aug: &LineModes,
    info: &catenary::modal::augment::Augmentation,
) {
    let (m0, m) = (kept.mode_count(), aug.mode_count());
    assert_eq!(m, m0 + info.added);
    assert_eq!(&aug.shapes[..kept.shapes.len()], &kept.shapes[..]);
    let top_kept = kept.omega2[m0 - 1];
    assert!(aug.omega2[m0..].iter().all(|&w2| w2 >= top_kept));
    assert!(aug.omega2.windows(2).all(|w| w[0] <= w[1]), "ascending");
    let n = aug.dof_count;
    let (mut mx, mut kx) = (vec![0.0; n], vec![0.0; n]);
    let (mut worst_m, mut worst_k) = (0.0f64, 0.0f64);
    for i in m0..m {
        matvec_into(&s.mass, aug.shape(i), &mut mx, 0.0, 1.0);
        matvec_into(&s.stiffness, aug.shape(i), &mut kx, 0.0, 1.0);
        for j in 0..m {
            let want_m = if i == j { 1.0 } else { 0.0 };
            worst_m = worst_m.max((dot(aug.shape(j), &mx) - want_m).abs());
            let want_k = if i == j { aug.omega2[i] } else { 0.0 };
            worst_k = worst_k.max((dot(aug.shape(j), &kx) - want_k).abs() / aug.omega2[i]);
        }
    }
    println!(
        "{m0} kept + {} pseudo-modes ({:.1}–{:.1} Hz): |ΦᵀMΦ − I| ≤ {worst_m:.1e}, |ΦᵀKΦ − Ω²|/ω² ≤ {worst_k:.1e}",
        info.added, info.min_frequency_hz, info.max_frequency_hz
    );
    assert!(worst_m < 1e-8, "M-orthonormality {worst_m:e}");
    assert!(worst_k < 1e-8, "K-orthogonality {worst_k:e}");
}

/// Static response of the basis to the load `b`: Φ Ω⁻² Φᵀ b.
fn modal_static(modes: &LineModes, b: &[f64]) -> Vec<f64> {
    let mut u = vec![0.0; modes.dof_count];
    for k in 0..modes.mode_count() {
        let c = dot(modes.shape(k), b) / modes.omega2[k];
        for (ui, si) in u.iter_mut().zip(modes.shape(k)) {
            *ui += c * si;
        }
    }
    u
}

#[test]
fn the_augmented_basis_is_statically_complete_for_dropper_forces() {
    let (line, p, kept) = three_spans_below_40_hz();
    let s = &p.structure;
    let (aug, _) = augment_with_droppers(s, &kept).unwrap();
    let plain = ReducedModel::new(&line, s, &kept, 40.0).unwrap();
    let augmented = ReducedModel::new(&line, s, &aug, 40.0).unwrap();
    let n = s.dof_count();
    let mut worst_before = 0.0f64;
    let mut worst_after = 0.0f64;
    for (d, dr) in s.droppers.iter().enumerate() {
        let mut b = vec![0.0; n];
        if let Some(i) = dr.cw_dof {
            b[i] += 1.0;
        }
        if let Some(i) = dr.mw_dof {
            b[i] -= 1.0;
        }
        // The exact static response, from a second, independent route: K u = b by the full
        // model's own static solve of the taut structure.
        let mut exact = b.clone();
        catenary::fem::banded::BandedCholesky::new(&s.stiffness)
            .map(|c| {
                use catenary::fem::banded::SpdSolve;
                c.solve_in_place(&mut exact)
            })
            .unwrap();
        let norm = dot(&exact, &exact).sqrt();
        let err = |u: &[f64]| {
            u.iter()
                .zip(&exact)
                .map(|(a, e)| (a - e) * (a - e))
                .sum::<f64>()
                .sqrt()
                / norm
        };
        worst_before = worst_before.max(err(&modal_static(&kept, &b)));
        worst_after = worst_after.max(err(&modal_static(&aug, &b)));
        // What the step adds as residual flexibility for the dropper vanishes with it.
        let v = plain.dropper_vector(d);
        let r_plain = plain.residual.between(&v, &v);
        let r_aug = augmented.residual.between(&augmented.dropper_vector(d), &v);
        assert!(
            r_aug.abs() < 1e-6 * r_plain.abs(),
            "dropper {d}: residual flexibility {r_aug:e} against {r_plain:e} before"
        );
    }
    println!(
        "static response to a dropper force pair, relative error: {worst_before:.2e} (kept modes) -> {worst_after:.2e} (augmented)"
    );
    assert!(
        worst_before > 1e-2,
        "the truncation must miss a visible part"
    );
    assert!(worst_after < 1e-8, "augmented error {worst_after:e}");
}

#[test]
fn a_complete_basis_gets_no_pseudo_modes() {
    let line = short_line(2, 1.0, true);
    let p = prepare(&line).unwrap();
    let all = line_modes_dense(&p.structure).unwrap();
    let (aug, info) = augment_with_droppers(&p.structure, &all).unwrap();
    assert_eq!(info.added, 0);
    assert_eq!(aug, all);
}

#[test]
fn augmentation_brings_the_extremes_close_to_the_full_model() {
    // A short EN 50318 line at 80 Hz. Measured (15 Dec 2026): F_min +8.6 % without the
    // pseudo-modes, −1.8 % with them; σ(5–20 Hz) +2.5 % and +0.1 %.
    let line = short_line(8, 0.25, true);
    let p = prepare(&line).unwrap();
    let mut run = en50318::case("single_320").unwrap();
    run.line = line.clone();
    run.trailing_start_m = 55.0;
    run.section_m = (165.0, 275.0);
    let full = full_outcome(&run, &p.structure);
    let plain = reduce_with(&line, 80.0, false).unwrap();
    let augmented = reduce_with(&line, 80.0, true).unwrap();
    assert_eq!(plain.pseudo_mode_count, 0);
    assert_eq!(augmented.pseudo_mode_count, p.structure.droppers.len());
    assert_eq!(
        augmented.eigenmode_count(),
        plain.mode_count(),
        "the same eigenmodes"
    );
    let a = simulate_modal(&run, &plain, modal_opts(), &mut |_| {}).unwrap();
    let b = simulate_modal(&run, &augmented, modal_opts(), &mut |_| {}).unwrap();
    let f = &full.stats[0].force;
    let (pa, pb) = (&a.outcome.stats[0].force, &b.outcome.stats[0].force);
    let rel = |x: f64| 100.0 * (x - f.min_n) / f.min_n;
    let rel_s = |x: f64| 100.0 * (x - f.std_5_20hz_n) / f.std_5_20hz_n;
    println!(
        "F_min full {:.2} N, eigenmodes {:+.2} %, augmented {:+.2} %; σ(5–20 Hz) {:+.2} % / {:+.2} %",
        f.min_n,
        rel(pa.min_n),
        rel(pb.min_n),
        rel_s(pa.std_5_20hz_n),
        rel_s(pb.std_5_20hz_n)
    );
    assert!(
        rel(pa.min_n).abs() > 4.0,
        "the case must show the truncation"
    );
    assert!(
        rel(pb.min_n).abs() < 3.0,
        "augmented F_min {:+.2} %",
        rel(pb.min_n)
    );
    assert!(rel_s(pb.std_5_20hz_n).abs() < 1.0);
    assert!(((pb.std_n - f.std_n) / f.std_n).abs() < 0.01);
    assert!(((pb.max_n - f.max_n) / f.mean_n).abs() < 0.01);
}
