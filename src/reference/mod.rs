//! Built-in reference data: the EN 50318:2018 configs and targets, with their sources, so the
//! validation runs on a fresh machine with no arguments.

pub mod en50318;
