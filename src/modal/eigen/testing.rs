//! Test-only helpers: FEM assembly of strings, beams and a two-wire line,
//! and a dense reference generalised eigensolver.

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Par, Side};

/// Sparse `K` and `M` of a test problem.
pub(super) struct Problem {
    pub(super) k: SparseColMat<usize, f64>,
    pub(super) m: SparseColMat<usize, f64>,
}

/// Assembles from element matrices; `dofs[e]` lists the global DOF of each
/// element DOF (`None` = constrained).
struct Assembler {
    n: usize,
    k: Vec<Triplet<usize, usize, f64>>,
    m: Vec<Triplet<usize, usize, f64>>,
}

impl Assembler {
    fn new(n: usize) -> Self {
        Self {
            n,
            k: Vec::new(),
            m: Vec::new(),
        }
    }

    fn add<const D: usize>(
        &mut self,
        dofs: [Option<usize>; D],
        ke: &[[f64; D]; D],
        me: &[[f64; D]; D],
    ) {
        for a in 0..D {
            for b in 0..D {
                if let (Some(i), Some(j)) = (dofs[a], dofs[b]) {
                    if ke[a][b] != 0.0 {
                        self.k.push(Triplet::new(i, j, ke[a][b]));
                    }
                    if me[a][b] != 0.0 {
                        self.m.push(Triplet::new(i, j, me[a][b]));
                    }
                }
            }
        }
    }

    fn spring(&mut self, i: usize, j: usize, s: f64) {
        self.k.push(Triplet::new(i, i, s));
        self.k.push(Triplet::new(j, j, s));
        self.k.push(Triplet::new(i, j, -s));
        self.k.push(Triplet::new(j, i, -s));
    }

    fn finish(self) -> Problem {
        let k = SparseColMat::try_new_from_triplets(self.n, self.n, &self.k).unwrap();
        let m = SparseColMat::try_new_from_triplets(self.n, self.n, &self.m).unwrap();
        Problem { k, m }
    }
}

/// Taut string, fixed ends, linear elements with consistent mass.
pub(super) fn string(n_el: usize, tension: f64, rho: f64, length: f64) -> Problem {
    let h = length / n_el as f64;
    let mut asm = Assembler::new(n_el - 1);
    let kk = tension / h;
    let mm = rho * h / 6.0;
    let ke = [[kk, -kk], [-kk, kk]];
    let me = [[2.0 * mm, mm], [mm, 2.0 * mm]];
    let dof = |node: usize| {
        if node == 0 || node == n_el {
            None
        } else {
            Some(node - 1)
        }
    };
    for e in 0..n_el {
        asm.add([dof(e), dof(e + 1)], &ke, &me);
    }
    asm.finish()
}

/// Exact eigenvalues of [`string`]'s discrete problem.
pub(super) fn string_exact(n_el: usize, tension: f64, rho: f64, length: f64) -> Vec<f64> {
    let h = length / n_el as f64;
    (1..n_el)
        .map(|k| {
            let c = (k as f64 * std::f64::consts::PI / n_el as f64).cos();
            6.0 * tension / (rho * h * h) * (1.0 - c) / (2.0 + c)
        })
        .collect()
}

/// Hermite cubic beam element matrices (bending EI, geometric T, mass ρA).
fn beam_element(h: f64, ei: f64, tension: f64, rho_a: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let b = ei / h.powi(3);
    let kb = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
    ];
    let g = tension / (30.0 * h);
    let kg = [
        [36.0, 3.0 * h, -36.0, 3.0 * h],
        [3.0 * h, 4.0 * h * h, -3.0 * h, -h * h],
        [-36.0, -3.0 * h, 36.0, -3.0 * h],
        [3.0 * h, -h * h, -3.0 * h, 4.0 * h * h],
    ];
    let mm = rho_a * h / 420.0;
    let me = [
        [156.0, 22.0 * h, 54.0, -13.0 * h],
        [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
        [54.0, 13.0 * h, 156.0, -22.0 * h],
        [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
    ];
    let mut ke = [[0.0; 4]; 4];
    let mut mo = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            ke[i][j] = b * kb[i][j] + g * kg[i][j];
            mo[i][j] = mm * me[i][j];
        }
    }
    (ke, mo)
}

/// DOF numbering of a simply supported beam with `n_el` elements starting
/// at global DOF `offset`: node `i` has `w` and `θ`, `w` removed at both
/// ends. Returns (map node -> [w, θ], number of DOFs).
fn ss_beam_dofs(n_el: usize, offset: usize) -> (Vec<[Option<usize>; 2]>, usize) {
    let mut next = offset;
    let mut map = Vec::with_capacity(n_el + 1);
    for node in 0..=n_el {
        let w = if node == 0 || node == n_el {
            None
        } else {
            next += 1;
            Some(next - 1)
        };
        next += 1;
        map.push([w, Some(next - 1)]);
    }
    (map, next - offset)
}

/// Simply supported (tensioned) Euler–Bernoulli beam, Hermite cubics.
pub(super) fn beam(n_el: usize, ei: f64, rho_a: f64, tension: f64, length: f64) -> Problem {
    let h = length / n_el as f64;
    let (map, n) = ss_beam_dofs(n_el, 0);
    let (ke, me) = beam_element(h, ei, tension, rho_a);
    let mut asm = Assembler::new(n);
    for e in 0..n_el {
        let d = [map[e][0], map[e][1], map[e + 1][0], map[e + 1][1]];
        asm.add(d, &ke, &me);
    }
    asm.finish()
}

/// Two tensioned beams of equal length side by side (contact and messenger
/// wire), simply supported, coupled by springs between their transverse
/// DOFs every `spacing` metres.
#[allow(clippy::too_many_arguments)]
pub(super) fn two_wire(
    length: f64,
    h: f64,
    spacing: f64,
    spring: f64,
    (t1, rho1, ei1): (f64, f64, f64),
    (t2, rho2, ei2): (f64, f64, f64),
) -> Problem {
    let n_el = (length / h).round() as usize;
    let h = length / n_el as f64;
    let (map1, n1) = ss_beam_dofs(n_el, 0);
    let (map2, n2) = ss_beam_dofs(n_el, n1);
    let mut asm = Assembler::new(n1 + n2);
    let (ke1, me1) = beam_element(h, ei1, t1, rho1);
    let (ke2, me2) = beam_element(h, ei2, t2, rho2);
    for e in 0..n_el {
        asm.add(
            [map1[e][0], map1[e][1], map1[e + 1][0], map1[e + 1][1]],
            &ke1,
            &me1,
        );
        asm.add(
            [map2[e][0], map2[e][1], map2[e + 1][0], map2[e + 1][1]],
            &ke2,
            &me2,
        );
    }
    let every = (spacing / h).round().max(1.0) as usize;
    let mut node = every;
    while node < n_el {
        if let (Some(i), Some(j)) = (map1[node][0], map2[node][0]) {
            asm.spring(i, j, spring);
        }
        node += every;
    }
    asm.finish()
}

/// Eigenvalues (ascending) of `L⁻¹ A L⁻ᵀ` with `B = LLᵀ`.
fn dense_transformed(a: &Mat<f64>, b: &Mat<f64>) -> Option<Vec<f64>> {
    let n = a.nrows();
    let llt = b.llt(Side::Lower).ok()?;
    let l = llt.L();
    let mut x: Mat<f64> = a.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
    let mut c: Mat<f64> = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let mut ev = c.self_adjoint_eigenvalues(Side::Lower).ok()?;
    ev.sort_by(f64::total_cmp);
    Some(ev)
}

/// Dense generalised eigenvalues (ascending) of `Kφ = λMφ`.
///
/// `L_M⁻¹ K L_M⁻ᵀ` has absolute errors ~ε·λ_max, which is poor for the
/// lowest eigenvalues of stiff (beam) problems; when `K` is positive
/// definite the inverse problem `L_K⁻¹ M L_K⁻ᵀ` (eigenvalues 1/λ, absolute
/// errors ~ε/λ_min) is used for the lower part of the spectrum.
pub(super) fn dense_eigenvalues(p: &Problem) -> Vec<f64> {
    let kd = p.k.to_dense();
    let md = p.m.to_dense();
    let mut ev = dense_transformed(&kd, &md).unwrap();
    if let Some(inv) = dense_transformed(&md, &kd) {
        let n = ev.len();
        if inv.iter().all(|&mu| mu > 0.0) && n > 0 {
            let low: Vec<f64> = inv.iter().rev().map(|mu| 1.0 / mu).collect();
            let split = (ev[0].abs() * ev[n - 1].abs()).sqrt();
            for i in 0..n {
                if low[i] < split {
                    ev[i] = low[i];
                }
            }
        }
    }
    ev
}
