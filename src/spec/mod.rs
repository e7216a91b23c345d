//! Config files (TOML) and their validation into model types.
//!
//! Each file maps to a `…Spec` struct with `deny_unknown_fields`, unit-suffixed keys and a
//! `schema_version`; `…Spec::load` validates it once into the plain model type. Errors name the
//! file, the key path and what was expected.

mod error;
pub mod line;
pub mod pantograph;
pub mod plausible;
pub mod run;

pub use error::ConfigError;
// For the other config files of the crate (src/rig/config.rs): same errors, same parsing.
pub(crate) use error::{Checker, check_schema, parse_toml, read_referenced, read_toml};
pub use line::LineSpec;
pub use pantograph::PantographSpec;
pub use run::{Run, RunSpec};
