//! Modal analysis of a line: the sparse generalised eigensolver ([`eigen`])
//! and, built on it, the modes of a catenary [`crate::fem::Structure`].

pub mod eigen;
