//! Element matrices of the tensioned Euler–Bernoulli beam (Hermite cubic) and its shape
//! functions. DOF order within an element: w₁, θ₁, w₂, θ₂.

/// A 4×4 element matrix.
pub type Mat4 = [[f64; 4]; 4];

/// Stiffness of a tensioned beam element: bending EI/h³·[…] plus the geometric stiffness
/// T/(30h)·[…] of the tension.
pub fn beam_stiffness(h: f64, tension_n: f64, ei_n_m2: f64) -> Mat4 {
    let b = ei_n_m2 / (h * h * h);
    let g = tension_n / (30.0 * h);
    let h2 = h * h;
    let kb = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, 4.0 * h2, -6.0 * h, 2.0 * h2],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, 2.0 * h2, -6.0 * h, 4.0 * h2],
    ];
    let kg = [
        [36.0, 3.0 * h, -36.0, 3.0 * h],
        [3.0 * h, 4.0 * h2, -3.0 * h, -h2],
        [-36.0, -3.0 * h, 36.0, -3.0 * h],
        [3.0 * h, -h2, -3.0 * h, 4.0 * h2],
    ];
    let mut k = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            k[i][j] = b * kb[i][j] + g * kg[i][j];
        }
    }
    k
}

/// Consistent mass of a beam element of line density ρ: ρh/420·[…].
pub fn beam_mass(h: f64, rho_kg_per_m: f64) -> Mat4 {
    let c = rho_kg_per_m * h / 420.0;
    let h2 = h * h;
    let m = [
        [156.0, 22.0 * h, 54.0, -13.0 * h],
        [22.0 * h, 4.0 * h2, 13.0 * h, -3.0 * h2],
        [54.0, 13.0 * h, 156.0, -22.0 * h],
        [-13.0 * h, -3.0 * h2, -22.0 * h, 4.0 * h2],
    ];
    let mut out = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            out[i][j] = c * m[i][j];
        }
    }
    out
}

/// Consistent nodal load of a uniform downward load q [N/m] (returned as upward-positive
/// forces, so the entries are negative for q > 0).
pub fn uniform_load(h: f64, q_n_per_m: f64) -> [f64; 4] {
    [
        -q_n_per_m * h / 2.0,
        -q_n_per_m * h * h / 12.0,
        -q_n_per_m * h / 2.0,
        q_n_per_m * h * h / 12.0,
    ]
}

/// Hermite shape functions at local coordinate ξ ∈ [0, 1] of an element of length h: the
/// displacement is Σ Nᵢ·qᵢ; the same vector distributes a point force onto the nodes.
pub fn hermite(h: f64, xi: f64) -> [f64; 4] {
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ]
}

/// Derivative d/dx of the Hermite shape functions (slope of the deflection).
pub fn hermite_slope(h: f64, xi: f64) -> [f64; 4] {
    let x2 = xi * xi;
    [
        (-6.0 * xi + 6.0 * x2) / h,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / h,
        3.0 * x2 - 2.0 * xi,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_matches_hand_calculation() {
        // h = 2, T = 30, EI = 8: EI/h³ = 1, T/(30h) = 0.5.
        let k = beam_stiffness(2.0, 30.0, 8.0);
        assert!((k[0][0] - (12.0 + 18.0)).abs() < 1e-12);
        assert!((k[0][1] - (12.0 + 3.0)).abs() < 1e-12);
        assert!((k[1][1] - (16.0 + 8.0)).abs() < 1e-12);
        assert!((k[1][3] - (8.0 - 2.0)).abs() < 1e-12);
        assert!((k[0][2] - (-12.0 - 18.0)).abs() < 1e-12);
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(k[i][j], k[j][i]);
            }
        }
    }

    #[test]
    fn rigid_translation_has_no_stiffness() {
        let k = beam_stiffness(0.7, 22_000.0, 195.0);
        for row in &k {
            let f = row[0] + row[2];
            assert!(f.abs() < 1e-8, "{f}");
        }
    }

    #[test]
    fn mass_sums_to_element_mass() {
        let m = beam_mass(0.5, 1.35);
        let u = [1.0, 0.0, 1.0, 0.0];
        let mut total = 0.0;
        for i in [0, 2] {
            for j in 0..4 {
                total += m[i][j] * u[j];
            }
        }
        assert!((total - 0.5 * 1.35).abs() < 1e-12);
    }

    #[test]
    fn shape_functions_interpolate_nodes_and_sum_to_one() {
        let h = 0.8;
        let n0 = hermite(h, 0.0);
        let n1 = hermite(h, 1.0);
        assert_eq!(n0, [1.0, 0.0, 0.0, 0.0]);
        assert!((n1[2] - 1.0).abs() < 1e-15 && n1[0].abs() < 1e-15);
        for xi in [0.1, 0.37, 0.9] {
            let n = hermite(h, xi);
            assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
        }
        // Uniform load equals the integral of the shape functions.
        let q = uniform_load(h, 1.0);
        let mut int = [0.0; 4];
        let steps = 1000;
        for s in 0..steps {
            let xi = (s as f64 + 0.5) / steps as f64;
            let n = hermite(h, xi);
            for k in 0..4 {
                int[k] += n[k] * h / steps as f64;
            }
        }
        for k in 0..4 {
            assert!((q[k] + int[k]).abs() < 1e-6, "{k}: {} vs {}", q[k], int[k]);
        }
    }
}
