//! Tables written as CSV (RFC 4180, comma-separated, `\n` line ends, one header line).
//!
//! Numbers are written so that they parse back to the same `f64`: the shortest round-trip
//! decimal form (`{}`), or the shortest round-trip scientific form (`{:e}`) for magnitudes below
//! 1e-4 or from 1e15 on. Non-finite values are written `NaN`, `inf` and `-inf`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::Serialize;

use super::record;

/// Writes equal-length columns under a header line: row `i` holds `columns[j][i]` for every `j`.
///
/// # Errors
/// The number of headers and columns differ, there are no columns, a column's length differs
/// from the first one's (the error names both), or the file cannot be written.
pub fn write_columns(path: &Path, headers: &[&str], columns: &[&[f64]]) -> Result<()> {
    let write = || -> Result<()> {
        if headers.len() != columns.len() {
            bail!("{} headers for {} columns", headers.len(), columns.len());
        }
        let Some(first) = columns.first() else {
            bail!("a table needs at least one column");
        };
        for (header, column) in headers.iter().zip(columns).skip(1) {
            if column.len() != first.len() {
                bail!(
                    "column `{header}` has {} values, but column `{}` has {}",
                    column.len(),
                    headers[0],
                    first.len()
                );
            }
        }
        create_then(path, |out| {
            write_line(out, headers.iter().copied())?;
            let mut cell = String::new();
            for row in 0..first.len() {
                for (j, column) in columns.iter().enumerate() {
                    if j > 0 {
                        out.write_all(b",")?;
                    }
                    cell.clear();
                    push_number(&mut cell, column[row]);
                    out.write_all(cell.as_bytes())?;
                }
                out.write_all(b"\n")?;
            }
            Ok(())
        })
    };
    write().with_context(|| format!("writing table {}", path.display()))
}

/// Writes one record per element of `rows`, with the field names of the first as the header.
///
/// Each record must serialise as a flat struct or map whose values are numbers, booleans,
/// strings, unit enum variants or options of those (`None` is an empty cell). Floats are
/// written as in [`write_columns`]. An empty `rows` writes an empty file.
///
/// # Errors
/// A record is not flat, a record's field names differ from the first one's (the error names
/// the record), or the file cannot be written.
pub fn write_rows<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    let write = || -> Result<()> {
        create_then(path, |out| {
            let mut header: Option<Vec<String>> = None;
            for (i, row) in rows.iter().enumerate() {
                let record = record::to_record(row).with_context(|| format!("record {i}"))?;
                match &header {
                    None => {
                        write_line(out, record.names.iter().map(String::as_str))?;
                        header = Some(record.names);
                    }
                    Some(names) if *names != record.names => bail!(
                        "record {i} has fields [{}], but record 0 has [{}]",
                        record.names.join(", "),
                        names.join(", ")
                    ),
                    Some(_) => {}
                }
                write_line(out, record.values.iter().map(String::as_str))?;
            }
            Ok(())
        })
    };
    write().with_context(|| format!("writing table {}", path.display()))
}

/// Creates `path`, runs `fill` on a buffered writer and flushes it. On any error the partial
/// file is removed, so a failed table leaves no file behind.
fn create_then(path: &Path, fill: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    let result = fill(&mut out).and_then(|()| out.flush().map_err(anyhow::Error::from));
    drop(out);
    if result.is_err() {
        let _ = std::fs::remove_file(path);
    }
    result
}

/// Appends `v` in a form that parses back to the same bits (NaN payloads aside).
pub(crate) fn push_number(out: &mut String, v: f64) {
    use std::fmt::Write as _;
    // Writing to a String cannot fail.
    let _ = if v.is_nan() {
        out.write_str("NaN")
    } else if v == 0.0 || (v.abs() >= 1e-4 && v.abs() < 1e15) || v.is_infinite() {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
}

/// Writes cells separated by commas, quoting those that need it, and a line end.
fn write_line<'a>(out: &mut impl Write, cells: impl Iterator<Item = &'a str>) -> Result<()> {
    for (j, cell) in cells.enumerate() {
        if j > 0 {
            out.write_all(b",")?;
        }
        if cell.contains([',', '"', '\n', '\r']) {
            out.write_all(b"\"")?;
            out.write_all(cell.replace('"', "\"\"").as_bytes())?;
            out.write_all(b"\"")?;
        } else {
            out.write_all(cell.as_bytes())?;
        }
    }
    out.write_all(b"\n")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::plot::tests::test_dir;
    use super::*;
    use std::collections::BTreeMap;

    /// Splits a simple CSV (no quoted line ends) into header and cells.
    fn read(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines().map(split);
        let header = lines.next().unwrap_or_default();
        (header, lines.collect())
    }

    fn split(line: &str) -> Vec<String> {
        let (mut cells, mut cell, mut quoted, mut chars) =
            (Vec::new(), String::new(), false, line.chars().peekable());
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    chars.next();
                    cell.push('"');
                }
                ('"', _) => quoted = !quoted,
                (',', false) => cells.push(std::mem::take(&mut cell)),
                _ => cell.push(c),
            }
        }
        cells.push(cell);
        cells
    }

    #[test]
    fn columns_round_trip_bit_for_bit() {
        let path = test_dir("csv-columns").join("table.csv");
        let t: Vec<f64> = (0..500).map(|i| f64::from(i) * 1e-3).collect();
        let awkward = [
            0.1 + 0.2,
            -1.0 / 3.0,
            1e-300,
            -2.5e-7,
            6.02214076e23,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            0.0,
            -0.0,
            1e15,
            123456.789,
        ];
        let y: Vec<f64> = (0..500)
            .map(|i| awkward[i % awkward.len()] * 1.1f64.powi(i as i32 % 7))
            .collect();
        let mut z = vec![1.0; 500];
        z[1] = f64::NAN;
        z[2] = f64::INFINITY;
        z[3] = f64::NEG_INFINITY;
        write_columns(
            &path,
            &["time_s", "uplift_m", "force, \"raw\""],
            &[&t, &y, &z],
        )
        .unwrap();

        let (header, rows) = read(&path);
        assert_eq!(header, ["time_s", "uplift_m", "force, \"raw\""]);
        assert_eq!(rows.len(), 500);
        for (i, row) in rows.iter().enumerate() {
            let parsed: Vec<f64> = row.iter().map(|c| c.parse().unwrap()).collect();
            assert_eq!(parsed[0].to_bits(), t[i].to_bits());
            assert_eq!(parsed[1].to_bits(), y[i].to_bits(), "row {i}: {}", row[1]);
            if i == 1 {
                assert!(parsed[2].is_nan());
            } else {
                assert_eq!(parsed[2], z[i]);
            }
        }
    }

    #[test]
    fn unequal_columns_are_an_error_naming_the_column() {
        let path = test_dir("csv-unequal").join("table.csv");
        let e = write_columns(&path, &["a", "b", "c"], &[&[1.0, 2.0], &[1.0, 2.0], &[1.0]])
            .unwrap_err();
        let msg = format!("{e:#}");
        assert!(
            msg.contains("column `c` has 1 values, but column `a` has 2"),
            "{msg}"
        );
        assert!(write_columns(&path, &["a"], &[&[1.0], &[2.0]]).is_err());
        assert!(write_columns(&path, &[], &[]).is_err());
    }

    #[derive(Serialize)]
    enum Stage {
        Approach,
        Contact,
    }

    #[derive(Serialize)]
    struct Span {
        span: u32,
        stage: Stage,
        name: String,
        mean_force_n: f64,
        max_uplift_m: Option<f64>,
        ok: bool,
    }

    #[test]
    fn rows_round_trip_with_field_names_as_header() {
        let path = test_dir("csv-rows").join("spans.csv");
        let rows = [
            Span {
                span: 1,
                stage: Stage::Approach,
                name: "first, \"short\"".into(),
                mean_force_n: 0.1 + 0.2,
                max_uplift_m: Some(1.234e-5),
                ok: true,
            },
            Span {
                span: 2,
                stage: Stage::Contact,
                name: "second".into(),
                mean_force_n: -170.25,
                max_uplift_m: None,
                ok: false,
            },
        ];
        write_rows(&path, &rows).unwrap();
        let (header, cells) = read(&path);
        assert_eq!(
            header,
            [
                "span",
                "stage",
                "name",
                "mean_force_n",
                "max_uplift_m",
                "ok"
            ]
        );
        assert_eq!(cells[0][..3], ["1", "Approach", "first, \"short\""]);
        assert_eq!(cells[0][3].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(cells[0][4].parse::<f64>().unwrap(), 1.234e-5);
        assert_eq!(cells[1][3..], ["-170.25", "", "false"]);
    }

    #[test]
    fn maps_are_rows_and_nested_values_are_errors() {
        let dir = test_dir("csv-maps");
        let row: BTreeMap<&str, f64> = [("a", 1.5), ("b", -2.0)].into_iter().collect();
        write_rows(&dir.join("map.csv"), &[row.clone(), row]).unwrap();
        let (header, cells) = read(&dir.join("map.csv"));
        assert_eq!(header, ["a", "b"]);
        assert_eq!(cells[1], ["1.5", "-2"]);

        #[derive(Serialize)]
        struct Nested {
            values: Vec<f64>,
        }
        let e = write_rows(&dir.join("nested.csv"), &[Nested { values: vec![1.0] }]).unwrap_err();
        assert!(format!("{e:#}").contains("`values`"), "{e:#}");

        let e = write_rows(&dir.join("scalar.csv"), &[1.0]).unwrap_err();
        assert!(format!("{e:#}").contains("struct or map"), "{e:#}");

        write_rows::<Span>(&dir.join("none.csv"), &[]).unwrap();
        assert_eq!(std::fs::read(dir.join("none.csv")).unwrap().len(), 0);
    }

    #[test]
    fn differing_records_are_an_error_naming_the_record() {
        let path = test_dir("csv-differ").join("t.csv");
        let a: BTreeMap<&str, f64> = [("a", 1.0)].into_iter().collect();
        let b: BTreeMap<&str, f64> = [("b", 1.0)].into_iter().collect();
        let e = write_rows(&path, &[a, b]).unwrap_err();
        assert!(
            format!("{e:#}").contains("record 1 has fields [b]"),
            "{e:#}"
        );
        assert!(!path.exists(), "an error left a partial table behind");
    }
}
