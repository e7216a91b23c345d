//! End-to-end tests of the sliced eigensolver against analytical and dense
//! reference solutions.

use std::f64::consts::PI;

use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Par};

use super::testing::{Problem, beam, dense_eigenvalues, string, string_exact, two_wire};
use super::{EigenError, EigenOptions, Eigenpairs, count_below, solve_generalized};

fn solve(p: &Problem, opts: &EigenOptions) -> Eigenpairs {
    match solve_generalized(p.k.as_ref(), p.m.as_ref(), opts) {
        Ok(r) => r,
        Err(e) => panic!("solver failed: {e}"),
    }
}

fn opts_hz(f: f64) -> EigenOptions {
    EigenOptions {
        max_frequency_hz: Some(f),
        full_orthogonality_check: true,
        ..EigenOptions::default()
    }
}

fn omega2(f: f64) -> f64 {
    (2.0 * PI * f).powi(2)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Compares with reference eigenvalues one to one (so counts must agree).
fn assert_matches(got: &[f64], reference: &[f64], tol: f64) {
    assert_eq!(got.len(), reference.len(), "mode count");
    let mut worst = 0.0f64;
    for (i, (g, r)) in got.iter().zip(reference).enumerate() {
        let e = rel(*g, *r);
        worst = worst.max(e);
        assert!(e <= tol, "mode {i}: {g} vs {r} (rel {e:e})");
    }
    eprintln!(
        "max relative eigenvalue difference {worst:e} over {} modes",
        got.len()
    );
}

/// ΦᵀMΦ = I and ΦᵀKΦ = diag(ω²), computed here independently.
fn assert_orthonormal(p: &Problem, r: &Eigenpairs) {
    let phi = &r.modes;
    let m = p.m.to_dense();
    let k = p.k.to_dense();
    let g: Mat<f64> = phi.transpose() * (&m * phi);
    let kk: Mat<f64> = phi.transpose() * (&k * phi);
    let lam_max = r.omega2.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for j in 0..phi.ncols() {
        for i in 0..phi.ncols() {
            let e = if i == j { 1.0 } else { 0.0 };
            assert!(
                (g[(i, j)] - e).abs() < 1e-10,
                "PhiT M Phi ({i},{j}) = {}",
                g[(i, j)]
            );
            let d = if i == j { r.omega2[i] } else { 0.0 };
            assert!(
                (kk[(i, j)] - d).abs() <= 1e-8 * lam_max,
                "PhiT K Phi ({i},{j}) = {} vs {d}",
                kk[(i, j)]
            );
        }
    }
    assert!(r.report.max_orthogonality_error < 1e-10, "{:?}", r.report);
    assert_residuals(p, r);
}

/// Backward errors near machine precision; relative residuals within the
/// Lanczos tolerance times the conditioning `‖K‖/ω²` (their rounding floor).
fn assert_residuals(p: &Problem, r: &Eigenpairs) {
    let k1 = p.k.to_dense().norm_max() * 16.0;
    assert!(
        r.report.max_backward_error < 1e-10,
        "{}",
        r.report.max_backward_error
    );
    for (i, (&res, &l)) in r.residuals.iter().zip(&r.omega2).enumerate() {
        let bound = 1e-9 + 1e-10 * k1 / l.abs().max(1e-300);
        assert!(res <= bound, "mode {i}: residual {res:e} > {bound:e}");
    }
}

fn assert_sorted_and_reported(r: &Eigenpairs) {
    assert!(r.omega2.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(r.omega2.len(), r.modes.ncols());
    assert_eq!(r.residuals.len(), r.omega2.len());
    assert_eq!(r.report.found_modes, r.omega2.len());
    let total: usize = r.report.slices.iter().map(|s| s.found).sum();
    assert!(total >= r.omega2.len());
    for s in &r.report.slices {
        assert_eq!(s.expected, s.found, "{s:?}");
    }
    for (f, l) in r.frequency_hz.iter().zip(&r.omega2) {
        assert!((2.0 * PI * f).powi(2) - l.max(0.0) <= 1e-12 * l.abs().max(1.0));
    }
}

#[test]
fn taut_string_matches_theory_and_dense() {
    let (t, rho, len, n_el) = (20e3, 1.2, 100.0, 400);
    let p = string(n_el, t, rho, len);
    let c = (t / rho).sqrt();
    let f_max = 40.5 * c / (2.0 * len);
    let r = solve(&p, &opts_hz(f_max));
    assert_sorted_and_reported(&r);
    assert_eq!(r.omega2.len(), 40);
    // exact discrete eigenvalues
    let exact: Vec<f64> = string_exact(n_el, t, rho, len)
        .into_iter()
        .take(40)
        .collect();
    assert_matches(&r.omega2, &exact, 1e-10);
    // dense reference on the same matrices
    let dense: Vec<f64> = dense_eigenvalues(&p)
        .into_iter()
        .filter(|&l| l < omega2(f_max))
        .collect();
    assert_matches(&r.omega2, &dense, 1e-8);
    // continuum frequencies to discretisation accuracy
    let h = len / n_el as f64;
    for (i, f) in r.frequency_hz.iter().enumerate() {
        let nn = (i + 1) as f64;
        let fe = nn * c / (2.0 * len);
        let disc = (nn * PI * h / len).powi(2) / 24.0;
        assert!(rel(*f, fe) <= 1.2 * disc + 1e-10, "mode {nn}: {f} vs {fe}");
    }
    assert_orthonormal(&p, &r);
}

#[test]
fn simply_supported_beam_matches_theory_and_dense() {
    let (ei, rho_a, len, n_el) = (195.0, 1.35, 20.0, 200);
    let p = beam(n_el, ei, rho_a, 0.0, len);
    let fa = |nn: f64| (nn * PI / len).powi(2) * (ei / rho_a).sqrt() / (2.0 * PI);
    let f_max = 0.5 * (fa(30.0) + fa(31.0));
    let r = solve(&p, &opts_hz(f_max));
    assert_sorted_and_reported(&r);
    assert_eq!(r.omega2.len(), 30);
    for (i, f) in r.frequency_hz.iter().enumerate() {
        let fe = fa((i + 1) as f64);
        let kh = (i + 1) as f64 * PI / n_el as f64;
        assert!(
            rel(*f, fe) < kh.powi(4) / 1000.0 + 1e-9,
            "mode {}: {f} vs {fe}",
            i + 1
        );
    }
    let dense: Vec<f64> = dense_eigenvalues(&p)
        .into_iter()
        .filter(|&l| l < omega2(f_max))
        .collect();
    assert_matches(&r.omega2, &dense, 1e-8);
    assert_orthonormal(&p, &r);
}

#[test]
fn tensioned_beam_matches_dense_and_inertia() {
    let p = beam(300, 195.0, 1.35, 22e3, 60.0);
    let dense = dense_eigenvalues(&p);
    let f_max = 150.0;
    let r = solve(
        &p,
        &EigenOptions {
            slice_modes: 30,
            ..opts_hz(f_max)
        },
    );
    assert_sorted_and_reported(&r);
    assert!(
        r.report.slices.len() >= 3,
        "{} slices",
        r.report.slices.len()
    );
    let below: Vec<f64> = dense
        .iter()
        .copied()
        .filter(|&l| l < omega2(f_max))
        .collect();
    assert_matches(&r.omega2, &below, 1e-8);
    assert_eq!(
        count_below(p.k.as_ref(), p.m.as_ref(), omega2(f_max)).unwrap(),
        below.len()
    );
    assert_orthonormal(&p, &r);
}

#[test]
fn cut_off_inside_a_cluster() {
    // two almost identical tensioned beams, weakly coupled: eigenvalues come
    // in tight pairs; put the cut-off between the members of a pair
    let p = two_wire(
        30.0,
        0.25,
        5.0,
        1.0,
        (22e3, 1.35, 195.0),
        (22e3 * (1.0 + 1e-7), 1.35, 195.0),
    );
    let dense = dense_eigenvalues(&p);
    let i = 41; // dense[40], dense[41] are a pair
    let (lo, hi) = (dense[i - 1], dense[i]);
    assert!(rel(hi, lo) < 1e-4, "pair {lo} {hi}");
    let cut = 0.5 * (lo + hi);
    let f_max = cut.sqrt() / (2.0 * PI);
    assert_eq!(count_below(p.k.as_ref(), p.m.as_ref(), cut).unwrap(), i);
    let r = solve(
        &p,
        &EigenOptions {
            slice_modes: 16,
            ..opts_hz(f_max)
        },
    );
    assert_sorted_and_reported(&r);
    assert_matches(&r.omega2, &dense[..i], 1e-8);
    assert_orthonormal(&p, &r);
}

#[test]
fn exact_double_eigenvalues_are_all_found() {
    // two identical uncoupled strings: every eigenvalue is exactly double,
    // which a single-vector Krylov space cannot see twice
    let s = string(200, 1e4, 1.0, 50.0);
    let n = s.k.nrows();
    let mut tk = Vec::new();
    let mut tm = Vec::new();
    for (src, dst) in [(&s.k, &mut tk), (&s.m, &mut tm)] {
        let d = src.to_dense();
        for j in 0..n {
            for i in 0..n {
                if d[(i, j)] != 0.0 {
                    dst.push(Triplet::new(i, j, d[(i, j)]));
                    dst.push(Triplet::new(i + n, j + n, d[(i, j)]));
                }
            }
        }
    }
    let p = Problem {
        k: SparseColMat::try_new_from_triplets(2 * n, 2 * n, &tk).unwrap(),
        m: SparseColMat::try_new_from_triplets(2 * n, 2 * n, &tm).unwrap(),
    };
    let exact = string_exact(200, 1e4, 1.0, 50.0);
    let cut = 0.5 * (exact[29] + exact[30]);
    let r = solve(
        &p,
        &EigenOptions {
            slice_modes: 20,
            ..opts_hz(cut.sqrt() / (2.0 * PI))
        },
    );
    assert_sorted_and_reported(&r);
    let doubled: Vec<f64> = exact[..30].iter().flat_map(|&l| [l, l]).collect();
    assert_matches(&r.omega2, &doubled, 1e-9);
    assert_orthonormal(&p, &r);
}

#[test]
fn inertia_counts_match_dense() {
    let p = beam(150, 195.0, 1.35, 22e3, 40.0);
    let dense = dense_eigenvalues(&p);
    for &f in &[0.3, 2.0, 17.0, 55.5, 140.0, 800.0] {
        let s = omega2(f);
        let expected = dense.iter().filter(|&&l| l < s).count();
        assert_eq!(
            count_below(p.k.as_ref(), p.m.as_ref(), s).unwrap(),
            expected,
            "f = {f}"
        );
    }
    assert_eq!(count_below(p.k.as_ref(), p.m.as_ref(), -1.0).unwrap(), 0);
    assert_eq!(
        count_below(p.k.as_ref(), p.m.as_ref(), 1e30).unwrap(),
        dense.len()
    );
}

#[test]
fn large_string_many_slices_no_mode_missed_or_duplicated() {
    // 5000 DOFs, several hundred modes, exact discrete eigenvalues known
    let (t, rho, len, n_el) = (22e3, 1.35, 1250.0, 5001);
    let p = string(n_el, t, rho, len);
    let exact = string_exact(n_el, t, rho, len);
    let cut = 0.5 * (exact[449] + exact[450]);
    let r = solve(
        &p,
        &EigenOptions {
            max_frequency_hz: Some(cut.sqrt() / (2.0 * PI)),
            ..EigenOptions::default()
        },
    );
    assert_sorted_and_reported(&r);
    assert!(
        r.report.slices.len() >= 5,
        "{} slices",
        r.report.slices.len()
    );
    assert_matches(&r.omega2, &exact[..450], 1e-9);
    assert!(r.report.max_orthogonality_error < 1e-10);
    assert_residuals(&p, &r);
    eprintln!("{:?}", r.report.slices);
}

#[test]
fn two_wire_line_many_slices_against_dense() {
    let p = two_wire(
        100.0,
        0.25,
        5.0,
        1e5,
        (22e3, 1.35, 195.0),
        (16e3, 1.08, 131.7),
    );
    let dense = dense_eigenvalues(&p);
    let f_max = 120.0;
    let below: Vec<f64> = dense
        .iter()
        .copied()
        .filter(|&l| l < omega2(f_max))
        .collect();
    assert!(below.len() > 150, "{}", below.len());
    let r = solve(
        &p,
        &EigenOptions {
            slice_modes: 25,
            ..opts_hz(f_max)
        },
    );
    assert_sorted_and_reported(&r);
    assert!(r.report.slices.len() >= 6);
    assert_matches(&r.omega2, &below, 1e-8);
    // gaps agree with the dense spectrum
    for i in 1..below.len() {
        let g = r.omega2[i] - r.omega2[i - 1];
        let gd = below[i] - below[i - 1];
        assert!((g - gd).abs() <= 1e-8 * below[i], "gap {i}: {g} vs {gd}");
    }
    assert_orthonormal(&p, &r);
}

#[test]
fn lowest_n_modes_without_cut_off() {
    let p = beam(200, 195.0, 1.35, 16e3, 50.0);
    let dense = dense_eigenvalues(&p);
    for &nmodes in &[1usize, 7, 130] {
        let r = solve(
            &p,
            &EigenOptions {
                max_modes: Some(nmodes),
                slice_modes: 40,
                full_orthogonality_check: true,
                ..EigenOptions::default()
            },
        );
        assert_sorted_and_reported(&r);
        assert_matches(&r.omega2, &dense[..nmodes], 1e-8);
    }
    // both limits: the lower one wins
    let r = solve(
        &p,
        &EigenOptions {
            max_modes: Some(5),
            max_frequency_hz: Some(1e4),
            ..EigenOptions::default()
        },
    );
    assert_matches(&r.omega2, &dense[..5], 1e-8);
}

#[test]
fn free_string_rigid_mode_and_parallel_kernels() {
    // free-free string: K is singular (rigid translation, ω = 0)
    let n_el = 120;
    let (t, rho, len) = (1e3, 2.0, 12.0);
    let h = len / n_el as f64;
    let mut tk = Vec::new();
    let mut tm = Vec::new();
    for e in 0..n_el {
        for (a, b, kv, mv) in [
            (0, 0, 1.0, 2.0),
            (0, 1, -1.0, 1.0),
            (1, 0, -1.0, 1.0),
            (1, 1, 1.0, 2.0),
        ] {
            tk.push(Triplet::new(e + a, e + b, kv * t / h));
            tm.push(Triplet::new(e + a, e + b, mv * rho * h / 6.0));
        }
    }
    let p = Problem {
        k: SparseColMat::try_new_from_triplets(n_el + 1, n_el + 1, &tk).unwrap(),
        m: SparseColMat::try_new_from_triplets(n_el + 1, n_el + 1, &tm).unwrap(),
    };
    let dense = dense_eigenvalues(&p);
    let r = solve(
        &p,
        &EigenOptions {
            max_frequency_hz: Some(400.0),
            parallelism: Par::rayon(2),
            full_orthogonality_check: true,
            ..EigenOptions::default()
        },
    );
    assert_sorted_and_reported(&r);
    assert!(r.omega2[0].abs() < 1e-6, "rigid mode {}", r.omega2[0]);
    let below: Vec<f64> = dense
        .iter()
        .copied()
        .filter(|&l| l < omega2(400.0))
        .collect();
    assert_eq!(r.omega2.len(), below.len());
    for (g, d) in r.omega2.iter().zip(&below).skip(1) {
        assert!(rel(*g, *d) < 1e-8);
    }
    assert_orthonormal(&p, &r);
}

#[test]
fn cut_off_exactly_on_an_eigenvalue_is_perturbed() {
    // K = tridiag(-1, 2, -1), M = I with n odd: 2 is an eigenvalue and
    // K - 2I has a zero first pivot
    let n = 101;
    let mut tk = Vec::new();
    let mut tm = Vec::new();
    for i in 0..n {
        tk.push(Triplet::new(i, i, 2.0));
        tm.push(Triplet::new(i, i, 1.0));
        if i + 1 < n {
            tk.push(Triplet::new(i, i + 1, -1.0));
            tk.push(Triplet::new(i + 1, i, -1.0));
        }
    }
    let p = Problem {
        k: SparseColMat::try_new_from_triplets(n, n, &tk).unwrap(),
        m: SparseColMat::try_new_from_triplets(n, n, &tm).unwrap(),
    };
    let r = solve(&p, &opts_hz(2f64.sqrt() / (2.0 * PI)));
    assert!(!r.report.warnings.is_empty());
    let exact: Vec<f64> = (1..=n)
        .map(|k| 2.0 - 2.0 * (k as f64 * PI / (n as f64 + 1.0)).cos())
        .collect();
    let m = r.omega2.len();
    assert!(m == 50 || m == 51, "{m}");
    assert_matches(&r.omega2, &exact[..m], 1e-10);
    assert_orthonormal(&p, &r);
}

#[test]
fn errors_are_reported() {
    let p = string(10, 1.0, 1.0, 1.0);
    assert!(matches!(
        solve_generalized(p.k.as_ref(), p.m.as_ref(), &EigenOptions::default()),
        Err(EigenError::InvalidOptions { .. })
    ));
    // indefinite K
    let mut t = vec![Triplet::new(0, 0, -1.0), Triplet::new(1, 1, 1.0)];
    let k = SparseColMat::try_new_from_triplets(2, 2, &t).unwrap();
    t[0].val = 1.0;
    let m = SparseColMat::try_new_from_triplets(2, 2, &t).unwrap();
    let e = solve_generalized(k.as_ref(), m.as_ref(), &opts_hz(1.0));
    assert!(
        matches!(e, Err(EigenError::NegativeEigenvalues { count: 1, .. })),
        "{e:?}"
    );
    // size mismatch
    let e = solve_generalized(p.k.as_ref(), m.as_ref(), &opts_hz(1.0));
    assert!(matches!(e, Err(EigenError::DimensionMismatch { .. })));
    // zero mass diagonal
    let z = SparseColMat::try_new_from_triplets(
        2,
        2,
        &[Triplet::new(0, 0, 1.0), Triplet::new(1, 1, 0.0)],
    )
    .unwrap();
    let e = solve_generalized(m.as_ref(), z.as_ref(), &opts_hz(1.0));
    assert!(matches!(e, Err(EigenError::MassNotPositiveDefinite)));
    // no modes below a tiny cut-off
    let r = solve_generalized(p.k.as_ref(), p.m.as_ref(), &opts_hz(1e-6)).unwrap();
    assert!(r.omega2.is_empty() && r.modes.ncols() == 0);
}
