//! Analytic golden tests of the element matrices: natural frequencies of a tensioned string and
//! of a tensioned beam with pinned ends, and the taut-string wave speed of the EN 50318 contact
//! wire.
//!
//! The project's element matrices (`fem::element::{beam_stiffness, beam_mass}`) are assembled
//! into a small dense matrix and the generalised symmetric eigenproblem K φ = ω² M φ is solved
//! densely: M = L Lᵀ (Cholesky), then the ordinary symmetric eigenproblem of L⁻¹ K L⁻ᵀ.
//!
//! Analytic frequencies of a pinned–pinned beam of length L under tension T (Euler–Bernoulli,
//! mode shapes sin(nπx/L)):
//!
//!   f_n = (n / 2L) · √(T/ρ) · √(1 + (nπ/L)² · EI/T),
//!
//! which for EI = 0 is the taut string, f_n = n·c / 2L with c = √(T/ρ).

use catenary::fem::element::{beam_mass, beam_stiffness};
use nalgebra::{DMatrix, SymmetricEigen};
use std::f64::consts::PI;

/// A uniform tensioned beam.
#[derive(Clone, Copy, Debug)]
struct Beam {
    length_m: f64,
    tension_n: f64,
    rho_kg_per_m: f64,
    ei_n_m2: f64,
}

impl Beam {
    /// Analytic natural frequency of mode `n` (1-based), pinned ends \[Hz\].
    fn analytic_hz(&self, n: usize) -> f64 {
        let n = n as f64;
        let c = (self.tension_n / self.rho_kg_per_m).sqrt();
        let k = n * PI / self.length_m;
        n / (2.0 * self.length_m) * c * (1.0 + k * k * self.ei_n_m2 / self.tension_n).sqrt()
    }

    /// Lowest `count` finite-element frequencies with `elements` equal Hermite elements and
    /// pinned ends (w = 0, rotation free) \[Hz\], ascending.
    fn fem_hz(&self, elements: usize, count: usize) -> Vec<f64> {
        let h = self.length_m / elements as f64;
        let ke = beam_stiffness(h, self.tension_n, self.ei_n_m2);
        let me = beam_mass(h, self.rho_kg_per_m);
        // Global DOFs: w₀, θ₀, w₁, θ₁, …; w₀ and w_N are removed (pinned).
        let n_all = 2 * (elements + 1);
        let free: Vec<usize> = (0..n_all).filter(|&i| i != 0 && i != n_all - 2).collect();
        let mut index = vec![None; n_all];
        for (k, &i) in free.iter().enumerate() {
            index[i] = Some(k);
        }
        let n = free.len();
        let mut k = DMatrix::<f64>::zeros(n, n);
        let mut m = DMatrix::<f64>::zeros(n, n);
        for e in 0..elements {
            let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
            for (a, &da) in dofs.iter().enumerate() {
                let Some(i) = index[da] else { continue };
                for (b, &db) in dofs.iter().enumerate() {
                    let Some(j) = index[db] else { continue };
                    k[(i, j)] += ke[a][b];
                    m[(i, j)] += me[a][b];
                }
            }
        }
        generalized_eigenvalues(&k, &m)
            .into_iter()
            .take(count)
            .map(|w2| w2.sqrt() / (2.0 * PI))
            .collect()
    }
}

/// Eigenvalues λ of K φ = λ M φ (K, M symmetric, M positive definite), ascending.
fn generalized_eigenvalues(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    let l = m
        .clone()
        .cholesky()
        .expect("mass matrix is positive definite")
        .l();
    // A = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ since K is symmetric.
    let lk = l.solve_lower_triangular(k).expect("L is invertible");
    let a = l
        .solve_lower_triangular(&lk.transpose())
        .expect("L is invertible");
    let a = 0.5 * (&a + a.transpose()); // remove round-off asymmetry
    let mut ev: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    ev
}

/// Largest relative error of the first `count` FE frequencies against the analytic ones.
fn max_rel_error(beam: &Beam, elements: usize, count: usize) -> f64 {
    beam.fem_hz(elements, count)
        .iter()
        .enumerate()
        .map(|(i, f)| (f - beam.analytic_hz(i + 1)).abs() / beam.analytic_hz(i + 1))
        .fold(0.0, f64::max)
}

/// The EN 50318 contact wire on one 55 m span, bending neglected: a taut string.
const STRING: Beam = Beam {
    length_m: 55.0,
    tension_n: 22_000.0,
    rho_kg_per_m: 1.35,
    ei_n_m2: 0.0,
};

/// The contact wire's EI = 195 N·m² on a short, slack 10 m beam, so that bending is
/// significant: (nπ/L)²·EI/T = 1 % of the tension stiffness for mode 1 and 24 % for mode 5.
const BEAM: Beam = Beam {
    length_m: 10.0,
    tension_n: 2_000.0,
    rho_kg_per_m: 1.35,
    ei_n_m2: 195.0,
};

/// Number of modes compared.
const MODES: usize = 5;

/// 40 elements resolve mode 5 with 16 elements per wavelength: cubic Hermite elements then
/// reproduce the frequency to well below 0.1 % (the relative error is of order (k·h)⁴ (times a small constant) for the
/// bending part and smaller for the tension part, k·h = 5π/40 = 0.39 at mode 5; measured
/// 3.2e-6 for the beam and 5.7e-8 for the string, see the convergence test).
#[test]
fn taut_string_frequencies_match_analytic() {
    let fem = STRING.fem_hz(40, MODES);
    for (i, f) in fem.iter().enumerate() {
        let n = i + 1;
        let exact = STRING.analytic_hz(n);
        // The string formula: n·c/2L.
        let c = (STRING.tension_n / STRING.rho_kg_per_m).sqrt();
        assert!((exact - n as f64 * c / (2.0 * STRING.length_m)).abs() < 1e-12);
        let rel = (f - exact) / exact;
        assert!(
            rel.abs() < 1e-3,
            "mode {n}: FE {f:.6} Hz, analytic {exact:.6} Hz, {:.4} %",
            100.0 * rel
        );
        // Consistent mass and conforming elements: Rayleigh–Ritz bounds from above.
        assert!(
            rel > -1e-12,
            "mode {n}: FE frequency below the exact one ({rel:e})"
        );
    }
}

#[test]
fn pinned_tensioned_beam_frequencies_match_analytic() {
    let fem = BEAM.fem_hz(40, MODES);
    for (i, f) in fem.iter().enumerate() {
        let n = i + 1;
        let exact = BEAM.analytic_hz(n);
        let string = Beam {
            ei_n_m2: 0.0,
            ..BEAM
        }
        .analytic_hz(n);
        // Bending raises the frequencies noticeably: the test sees EI, not only T.
        assert!(
            exact / string - 1.0 > 0.004,
            "mode {n}: bending too weak to test"
        );
        let rel = (f - exact) / exact;
        assert!(
            rel.abs() < 1e-3,
            "mode {n}: FE {f:.6} Hz, analytic {exact:.6} Hz, {:.4} %",
            100.0 * rel
        );
        assert!(
            rel > -1e-12,
            "mode {n}: FE frequency below the exact one ({rel:e})"
        );
    }
}

/// Observed convergence order log₂(e(N)/e(2N)) of the worst of the first five modes.
fn observed_orders(beam: &Beam, meshes: &[usize]) -> Vec<(usize, f64, f64)> {
    let errors: Vec<f64> = meshes
        .iter()
        .map(|&n| max_rel_error(beam, n, MODES))
        .collect();
    meshes
        .windows(2)
        .zip(errors.windows(2))
        .map(|(n, e)| {
            (
                n[1],
                e[1],
                (e[0] / e[1]).log2() / (n[1] as f64 / n[0] as f64).log2(),
            )
        })
        .collect()
}

/// Hermite cubics converge as h⁴ in the frequencies of the beam (the bending term, second
/// derivatives) and as h⁶ for the string (first derivatives only), so halving h divides the
/// error by ≥ 16. Measured (10 → 20 → 40 elements): string orders 5.4 and 5.8, beam 4.1 and
/// 4.0; worst errors at 40 elements 5.7e-8 (string) and 3.2e-6 (beam).
#[test]
fn frequency_error_decreases_as_h4_with_refinement() {
    for (name, beam, min_order) in [("string", STRING, 5.0), ("beam", BEAM, 3.8)] {
        let orders = observed_orders(&beam, &[10, 20, 40]);
        for (n, err, order) in &orders {
            eprintln!("{name}: {n} elements, worst error {err:.3e}, order {order:.2}");
            assert!(
                *order > min_order,
                "{name}: order {order:.2} at {n} elements (error {err:e})"
            );
        }
        let (_, last, _) = orders[orders.len() - 1];
        assert!(last < 1e-3, "{name}: error {last:e} at 40 elements");
    }
}

/// Wave speed of the EN 50318 contact wire: √(22 000 N / 1.35 kg/m) = 127.66 m/s = 459.6 km/h.
/// Source: shared/reference/en50318-2018.md (CW tension 22 kN, 1.35 kg/m).
#[test]
fn en50318_contact_wire_wave_speed() {
    let line = catenary::reference::en50318::line().expect("built-in line");
    let c = line.contact.wave_speed_mps();
    assert!((c - 127.66).abs() < 0.005, "{c} m/s");
    assert!((c * 3.6 - 459.6).abs() < 0.05, "{} km/h", c * 3.6);
    // The first string mode of a 55 m span follows from it: c / 2L = 1.1605 Hz.
    let f1 = STRING.fem_hz(40, 1)[0];
    assert!((f1 - c / (2.0 * 55.0)).abs() < 1e-6, "{f1} Hz");
}
