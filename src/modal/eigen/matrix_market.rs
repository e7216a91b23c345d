//! Matrix Market (`coordinate real symmetric`, lower triangle) writer and
//! reader for exporting `K` and `M`.
//!
//! The writer emits `%%MatrixMarket matrix coordinate real symmetric`, the
//! size line and the entries `i j value` (1-based, `i ≥ j`) with 17
//! significant digits so that values round-trip exactly. The reader accepts
//! `coordinate real|integer` files with `symmetric` or `general` symmetry and
//! returns full symmetric storage (the mirror of every off-diagonal entry of
//! a symmetric file is added; duplicates are summed).

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;

use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};

use super::EigenError;

/// Writes the lower triangle of the (symmetric) `mat` in Matrix Market
/// coordinate real symmetric format. Upper-triangle entries are ignored.
pub fn write_matrix_market<W: Write>(
    out: W,
    mat: SparseColMatRef<'_, usize, f64>,
) -> Result<(), EigenError> {
    let mut out = BufWriter::new(out);
    let n = mat.ncols();
    if mat.nrows() != n {
        return Err(EigenError::DimensionMismatch {
            detail: format!("matrix is {}x{}, not square", mat.nrows(), n),
        });
    }
    let sym = mat.symbolic();
    let mut entries: Vec<(usize, usize, f64)> = Vec::new();
    for j in 0..n {
        for (&i, &v) in sym.row_idx_of_col_raw(j).iter().zip(mat.val_of_col(j)) {
            if i >= j {
                entries.push((i, j, v));
            }
        }
    }
    entries.sort_unstable_by_key(|&(i, j, _)| (j, i));
    writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(out, "% written by catenary::modal::eigen")?;
    writeln!(out, "{n} {n} {}", entries.len())?;
    for (i, j, v) in entries {
        writeln!(out, "{} {} {:.17e}", i + 1, j + 1, v)?;
    }
    out.flush()?;
    Ok(())
}

/// Writes `mat` to the file `path` (see [`write_matrix_market`]).
pub fn export_matrix_market(
    path: impl AsRef<Path>,
    mat: SparseColMatRef<'_, usize, f64>,
) -> Result<(), EigenError> {
    write_matrix_market(File::create(path)?, mat)
}

fn parse_err(line: usize, detail: impl Into<String>) -> EigenError {
    EigenError::Parse {
        line,
        detail: detail.into(),
    }
}

/// Reads a Matrix Market coordinate matrix into full storage.
pub fn read_matrix_market<R: BufRead>(input: R) -> Result<SparseColMat<usize, f64>, EigenError> {
    let mut lines = input.lines().enumerate();
    let (_, header) = lines.next().ok_or_else(|| parse_err(1, "empty file"))?;
    let header = header?;
    let h: Vec<String> = header
        .split_whitespace()
        .map(|s| s.to_ascii_lowercase())
        .collect();
    if h.len() < 5 || h[0] != "%%matrixmarket" || h[1] != "matrix" || h[2] != "coordinate" {
        return Err(parse_err(1, format!("unsupported header {header:?}")));
    }
    if h[3] != "real" && h[3] != "integer" && h[3] != "double" {
        return Err(parse_err(1, format!("unsupported field {:?}", h[3])));
    }
    let symmetric = match h[4].as_str() {
        "symmetric" => true,
        "general" => false,
        other => return Err(parse_err(1, format!("unsupported symmetry {other:?}"))),
    };
    let mut size: Option<(usize, usize, usize)> = None;
    let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::new();
    for (ln, line) in lines {
        let line = line?;
        let lno = ln + 1;
        let t = line.trim();
        if t.is_empty() || t.starts_with('%') {
            continue;
        }
        let f: Vec<&str> = t.split_whitespace().collect();
        match size {
            None => {
                if f.len() != 3 {
                    return Err(parse_err(lno, "size line must be 'rows cols nnz'"));
                }
                let p = |s: &str| {
                    s.parse::<usize>()
                        .map_err(|e| parse_err(lno, e.to_string()))
                };
                let (r, c, nnz) = (p(f[0])?, p(f[1])?, p(f[2])?);
                trip.reserve(if symmetric { 2 * nnz } else { nnz });
                size = Some((r, c, nnz));
            }
            Some((r, c, _)) => {
                if f.len() < 3 {
                    return Err(parse_err(lno, "entry line must be 'i j value'"));
                }
                let pi = |s: &str| {
                    s.parse::<usize>()
                        .map_err(|e| parse_err(lno, e.to_string()))
                };
                let (i, j) = (pi(f[0])?, pi(f[1])?);
                let v: f64 = f[2]
                    .parse()
                    .map_err(|e: std::num::ParseFloatError| parse_err(lno, e.to_string()))?;
                if i == 0 || j == 0 || i > r || j > c {
                    return Err(parse_err(lno, format!("index ({i}, {j}) out of range")));
                }
                trip.push(Triplet::new(i - 1, j - 1, v));
                if symmetric && i != j {
                    trip.push(Triplet::new(j - 1, i - 1, v));
                }
            }
        }
    }
    let (r, c, nnz) = size.ok_or_else(|| parse_err(0, "missing size line"))?;
    let stored = if symmetric {
        trip.iter().filter(|t| t.row >= t.col).count()
    } else {
        trip.len()
    };
    if stored != nnz {
        return Err(parse_err(
            0,
            format!("expected {nnz} entries, found {stored}"),
        ));
    }
    SparseColMat::try_new_from_triplets(r, c, &trip).map_err(|e| parse_err(0, format!("{e:?}")))
}

/// Reads the Matrix Market file `path` (see [`read_matrix_market`]).
pub fn import_matrix_market(
    path: impl AsRef<Path>,
) -> Result<SparseColMat<usize, f64>, EigenError> {
    read_matrix_market(BufReader::new(File::open(path)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let t = [
            Triplet::new(0, 0, 2.0 / 3.0),
            Triplet::new(1, 0, -1e-300),
            Triplet::new(0, 1, -1e-300),
            Triplet::new(1, 1, std::f64::consts::PI),
            Triplet::new(3, 3, 1.0),
            Triplet::new(3, 1, 0.1),
            Triplet::new(1, 3, 0.1),
        ];
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(4, 4, &t).unwrap();
        let mut buf = Vec::new();
        write_matrix_market(&mut buf, a.as_ref()).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(text.starts_with("%%MatrixMarket matrix coordinate real symmetric"));
        assert!(text.contains("4 4 5\n"));
        let b = read_matrix_market(&buf[..]).unwrap();
        let (da, db) = (a.to_dense(), b.to_dense());
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(da[(i, j)], db[(i, j)]);
            }
        }
        let dir = std::env::temp_dir().join(format!("eigen_mm_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.mtx");
        export_matrix_market(&p, a.as_ref()).unwrap();
        let c = import_matrix_market(&p).unwrap();
        assert_eq!(c.to_dense(), da);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn general_files_and_errors() {
        let g = "%%MatrixMarket matrix coordinate real general\n% c\n2 2 3\n1 1 1.0\n2 1 3\n2 2 -2.5e0\n";
        let a = read_matrix_market(g.as_bytes()).unwrap();
        let d = a.to_dense();
        assert_eq!(
            (d[(0, 0)], d[(1, 0)], d[(0, 1)], d[(1, 1)]),
            (1.0, 3.0, 0.0, -2.5)
        );
        assert!(
            read_matrix_market("%%MatrixMarket matrix array real general\n".as_bytes()).is_err()
        );
        assert!(
            read_matrix_market(
                "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n".as_bytes()
            )
            .is_err()
        );
        assert!(
            read_matrix_market(
                "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n3 1 1\n".as_bytes()
            )
            .is_err()
        );
    }
}
