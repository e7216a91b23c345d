//! Finite elements of the catenary in the vertical plane: mesh and DOF numbering, element
//! matrices, sparse assembly and factorisation.

pub mod band_product;
pub mod banded;
pub mod element;
pub mod factor;
pub mod mesh;
pub mod partitioned;
pub mod sparse;
pub mod structure;

pub use mesh::{Dof, Mesh};
pub use structure::{DropperElement, Structure};

/// Errors of assembly, factorisation and static solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FemError {
    /// The sparse matrix could not be built.
    #[error("sparse assembly failed: {0}")]
    Assembly(String),
    /// The matrix is not positive definite (a mechanism, or a wrong constraint).
    #[error(
        "factorisation failed (matrix not positive definite: is the structure a mechanism?): {0}"
    )]
    Factorization(String),
    /// Shape finding has no physical solution.
    #[error("shape finding failed: {0}")]
    ShapeFinding(String),
    /// The line does not suit the analysis asked for.
    #[error("{0}")]
    Unsuitable(String),
    /// The mesh would be too large to build (memory).
    #[error("mesh too large: {0}")]
    TooLarge(String),
    /// A nonlinear solve did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// What was being solved.
        what: &'static str,
        /// Iterations made.
        iterations: usize,
    },
}
