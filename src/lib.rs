//! # catenary
//!
//! Pantograph–catenary simulation by nonlinear finite elements, and (in later layers) a
//! hardware-in-the-loop catenary emulator.
//!
//! The physics modules are pure: no threads, sockets, clocks or files. Config files are read
//! by [`spec`] and validated once into the [`model`] types the physics takes.
//!
//! ```no_run
//! use catenary::spec::LineSpec;
//! let line = LineSpec::load(std::path::Path::new("configs/lines/en50318-2018.toml")).unwrap();
//! let report = catenary::statics::analyse(&line, 200.0).unwrap();
//! for p in &report.points {
//!     println!("{:>20} {:7.3} mm/N", p.label, p.elasticity_m_per_n * 1e3);
//! }
//! ```

// Index loops mirror the matrix notation of the element and solver formulas.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod display;
pub mod dynamics;
pub mod emulator;
pub mod fem;
pub mod method;
pub mod modal;
pub mod model;
pub mod pantograph;
pub mod reference;
pub mod rig;
pub mod spec;
pub mod statics;
