//! The model file: a versioned little-endian binary encoding of a [`ReducedModel`], carrying
//! the hash of the line it was built from and a SHA-256 checksum of its contents. Encoding and
//! decoding work on byte slices; the command line does the file I/O.
//!
//! Layout: `b"CATMODAL"`, format version (u32), line hash (32 bytes), cut-off (f64), counts
//! (modes, stations, supports, droppers, pseudo-modes among the modes: u64), then the arrays
//! in the order of the [`ReducedModel`] fields, the residual flexibility (reach, band,
//! interface count, station index table, band values), and finally the SHA-256 of everything
//! before it.

use super::reduced::{ReducedDropper, ReducedModel, hash_hex};
use sha2::{Digest, Sha256};

/// Magic bytes at the start of a model file.
pub const MAGIC: &[u8; 8] = b"CATMODAL";
/// Format version written by this build (the only one it reads). Version 2 added the count
/// of dropper pseudo-modes (modal truncation augmentation).
pub const FORMAT_VERSION: u32 = 2;

/// Errors reading a model file. `source` names the file (or other origin) of the bytes.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ModelFileError {
    /// Not a model file.
    #[error("{origin}: not a catenary modal model file (bad magic bytes)")]
    BadMagic {
        /// Origin of the bytes.
        origin: String,
    },
    /// Written by another format version.
    #[error(
        "{origin}: model file format version {found}, this build reads version {expected}; rebuild it with `catenary reduce`"
    )]
    Version {
        /// Origin of the bytes.
        origin: String,
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        expected: u32,
    },
    /// Shorter than its header says.
    #[error("{origin}: truncated model file ({len} bytes, needs at least {needed})")]
    Truncated {
        /// Origin of the bytes.
        origin: String,
        /// Bytes present.
        len: usize,
        /// Bytes needed.
        needed: usize,
    },
    /// Checksum or contents wrong.
    #[error("{origin}: corrupt model file ({detail})")]
    Corrupt {
        /// Origin of the bytes.
        origin: String,
        /// What is wrong.
        detail: String,
    },
    /// Built from another line config.
    #[error(
        "{origin}: the model was built from a different line (model line hash {file_hash}, this run's line hash {run_hash}); rebuild it with `catenary reduce`"
    )]
    LineMismatch {
        /// Origin of the bytes.
        origin: String,
        /// Hash stored in the file.
        file_hash: String,
        /// Hash of the run's line.
        run_hash: String,
    },
}

/// Encodes `model`.
pub fn encode(model: &ReducedModel) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(&model.line_hash);
    b.extend_from_slice(&model.max_frequency_hz.to_le_bytes());
    for n in [
        model.mode_count(),
        model.station_x_m.len(),
        model.support_stations.len(),
        model.droppers.len(),
        model.pseudo_mode_count,
    ] {
        b.extend_from_slice(&(n as u64).to_le_bytes());
    }
    let f =
        |b: &mut Vec<u8>, v: &[f64]| v.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    f(&mut b, &model.omega2);
    f(&mut b, &model.damping_per_s);
    f(&mut b, &model.station_x_m);
    f(&mut b, &model.cw_height_m);
    f(&mut b, &model.cw_slope);
    f(&mut b, &model.cw_w_rows);
    f(&mut b, &model.cw_rot_rows);
    for s in &model.support_stations {
        b.extend_from_slice(&(*s as u64).to_le_bytes());
    }
    for d in &model.droppers {
        b.extend_from_slice(&(d.station as u64).to_le_bytes());
        f(
            &mut b,
            &[d.stiffness_n_per_m, d.damping_n_s_per_m, d.tension_n],
        );
    }
    f(&mut b, &model.dropper_rows);
    let res = &model.residual;
    f(&mut b, &[model.residual_reach_m]);
    b.extend_from_slice(&(res.band as u64).to_le_bytes());
    b.extend_from_slice(&(res.len() as u64).to_le_bytes());
    b.extend_from_slice(&(res.index.len() as u64).to_le_bytes());
    for ix in &res.index {
        for i in ix {
            b.extend_from_slice(&i.to_le_bytes());
        }
    }
    f(&mut b, &res.values);
    let sum = Sha256::digest(&b);
    b.extend_from_slice(&sum);
    b
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
    source: &'a str,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], ModelFileError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.b.len());
        let Some(end) = end else {
            return Err(ModelFileError::Truncated {
                origin: self.source.into(),
                len: self.b.len(),
                needed: self.pos.saturating_add(n),
            });
        };
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, ModelFileError> {
        let s = self.take(8)?;
        Ok(u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
    }
    fn f64(&mut self) -> Result<f64, ModelFileError> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn f64s(&mut self, n: usize) -> Result<Vec<f64>, ModelFileError> {
        let bytes = n
            .checked_mul(8)
            .ok_or_else(|| self.corrupt("array size overflows"))?;
        let s = self.take(bytes)?;
        Ok(s.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect())
    }
    fn count(&mut self) -> Result<usize, ModelFileError> {
        let n = self.u64()?;
        // Every counted item takes at least 8 bytes: larger counts cannot fit the file.
        if n > (self.b.len() / 8) as u64 {
            return Err(self.corrupt("count larger than the file"));
        }
        Ok(n as usize)
    }
    fn corrupt(&self, detail: &str) -> ModelFileError {
        ModelFileError::Corrupt {
            origin: self.source.into(),
            detail: detail.into(),
        }
    }
}

/// Decodes a model file's bytes; `source` names them in errors.
///
/// # Errors
/// [`ModelFileError`] for a wrong magic, version, truncation, checksum or inconsistent
/// contents. Never panics on malformed input.
pub fn decode(bytes: &[u8], source: &str) -> Result<ReducedModel, ModelFileError> {
    let mut r = Reader {
        b: bytes,
        pos: 0,
        source,
    };
    if r.take(8)? != MAGIC {
        return Err(ModelFileError::BadMagic {
            origin: source.into(),
        });
    }
    let version = u32::from_le_bytes(r.take(4)?.try_into().unwrap_or([0; 4]));
    if version != FORMAT_VERSION {
        return Err(ModelFileError::Version {
            origin: source.into(),
            found: version,
            expected: FORMAT_VERSION,
        });
    }
    let mut line_hash = [0u8; 32];
    line_hash.copy_from_slice(r.take(32)?);
    let max_frequency_hz = r.f64()?;
    let m = r.count()?;
    let ns = r.count()?;
    let nsup = r.count()?;
    let nd = r.count()?;
    let pseudo_mode_count = r.count()?;
    let big = |a: usize, b: usize| {
        a.checked_mul(b).ok_or_else(|| ModelFileError::Corrupt {
            origin: source.into(),
            detail: "array size overflows".into(),
        })
    };
    let (ns_m, nd_m) = (big(ns, m)?, big(nd, m)?);
    let omega2 = r.f64s(m)?;
    let damping_per_s = r.f64s(m)?;
    let station_x_m = r.f64s(ns)?;
    let cw_height_m = r.f64s(ns)?;
    let cw_slope = r.f64s(ns)?;
    let cw_w_rows = r.f64s(ns_m)?;
    let cw_rot_rows = r.f64s(ns_m)?;
    let mut support_stations = Vec::with_capacity(nsup);
    for _ in 0..nsup {
        support_stations.push(r.u64()? as usize);
    }
    let mut droppers = Vec::with_capacity(nd);
    for _ in 0..nd {
        let station = r.u64()? as usize;
        let v = r.f64s(3)?;
        droppers.push(ReducedDropper {
            station,
            stiffness_n_per_m: v[0],
            damping_n_s_per_m: v[1],
            tension_n: v[2],
        });
    }
    let dropper_rows = r.f64s(nd_m)?;
    let residual_reach_m = r.f64()?;
    let band = r.count()?;
    let ni = r.count()?;
    let nix = r.count()?;
    let mut index = Vec::with_capacity(nix);
    for _ in 0..nix {
        let mut ix = [0u32; 3];
        for v in ix.iter_mut() {
            *v = u32::from_le_bytes(r.take(4)?.try_into().unwrap_or([0; 4]));
        }
        index.push(ix);
    }
    let width = band
        .checked_mul(2)
        .and_then(|w| w.checked_add(1))
        .ok_or_else(|| r.corrupt("band overflows"))?;
    let nvals = big(ni, width)?;
    let values = r.f64s(nvals)?;
    let body_end = r.pos;
    let sum = r.take(32)?;
    if sum != Sha256::digest(&bytes[..body_end]).as_slice() {
        return Err(r.corrupt("checksum mismatch"));
    }
    if r.pos != bytes.len() {
        return Err(r.corrupt("trailing bytes"));
    }
    if ns < 2
        || m == 0
        || pseudo_mode_count >= m
        || support_stations.iter().any(|&s| s >= ns)
        || droppers.iter().any(|d| d.station >= ns)
        || omega2.iter().any(|w| w.is_nan() || *w <= 0.0)
        || nix != ns
        || index
            .iter()
            .flatten()
            .any(|&i| i != super::residual::NONE && i as usize >= ni)
    {
        return Err(r.corrupt("inconsistent contents"));
    }
    Ok(ReducedModel {
        line_hash,
        max_frequency_hz,
        pseudo_mode_count,
        omega2,
        damping_per_s,
        station_x_m,
        cw_height_m,
        cw_slope,
        cw_w_rows,
        cw_rot_rows,
        support_stations,
        droppers,
        dropper_rows,
        residual_reach_m,
        residual: super::residual::Residual {
            index,
            band,
            values,
        },
    })
}

/// Decodes and checks that the model belongs to the line with hash `line_hash`.
///
/// # Errors
/// As [`decode`], and [`ModelFileError::LineMismatch`] naming the source and both hashes.
pub fn decode_checked(
    bytes: &[u8],
    source: &str,
    line_hash: &[u8; 32],
) -> Result<ReducedModel, ModelFileError> {
    let model = decode(bytes, source)?;
    if &model.line_hash != line_hash {
        return Err(ModelFileError::LineMismatch {
            origin: source.into(),
            file_hash: hash_hex(&model.line_hash),
            run_hash: hash_hex(line_hash),
        });
    }
    Ok(model)
}
