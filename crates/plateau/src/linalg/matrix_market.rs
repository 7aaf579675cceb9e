//! Matrix Market coordinate files (`%%MatrixMarket matrix coordinate real general|symmetric`) for
//! sparse matrices: writing (atomically) for exchange with other solvers, and reading, with parse
//! errors that name the 1-based line.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};

use crate::io::{write_atomic, IoError};

/// Which entries a Matrix Market file stores.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixMarketSymmetry {
    /// Every stored entry (`general`).
    General,
    /// The lower triangle only (`symmetric`); the matrix is assumed symmetric and its upper
    /// triangle is not written.
    SymmetricLower,
}

/// Encodes `a` (m×n) as Matrix Market coordinate text, 1-based indices, values in shortest
/// round-trip form.
pub fn to_matrix_market(
    a: SparseColMatRef<'_, usize, f64>,
    symmetry: MatrixMarketSymmetry,
) -> String {
    let keep = |i: usize, j: usize| symmetry == MatrixMarketSymmetry::General || i >= j;
    let mut nnz = 0;
    for j in 0..a.ncols() {
        nnz += a
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .filter(|&&i| keep(i, j))
            .count();
    }
    let mut s = String::with_capacity(64 + nnz * 32);
    let kind = match symmetry {
        MatrixMarketSymmetry::General => "general",
        MatrixMarketSymmetry::SymmetricLower => "symmetric",
    };
    let _ = writeln!(s, "%%MatrixMarket matrix coordinate real {kind}");
    let _ = writeln!(s, "{} {} {}", a.nrows(), a.ncols(), nnz);
    for j in 0..a.ncols() {
        for (&i, &v) in a
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .zip(a.val_of_col(j))
        {
            if keep(i, j) {
                let _ = writeln!(s, "{} {} {:?}", i + 1, j + 1, v);
            }
        }
    }
    s
}

/// Writes `a` to `path` as a Matrix Market coordinate real file, atomically (a temporary file in
/// the same directory, renamed over the target).
///
/// # Errors
/// [`IoError::Os`] if the file cannot be written.
pub fn write_matrix_market(
    path: &Path,
    a: SparseColMatRef<'_, usize, f64>,
    symmetry: MatrixMarketSymmetry,
) -> Result<(), IoError> {
    write_atomic(path, to_matrix_market(a, symmetry).as_bytes())
}

/// Reads a Matrix Market coordinate file (`real` or `integer`; `general` or `symmetric`, the
/// latter expanded to full storage). Duplicate entries are summed.
///
/// # Errors
/// [`IoError::Os`] if the file cannot be read, [`IoError::Parse`] naming the line otherwise.
pub fn read_matrix_market(path: &Path) -> Result<SparseColMat<usize, f64>, IoError> {
    let bytes = std::fs::read(path).map_err(|source| IoError::Os {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    parse_matrix_market(&text, path)
}

/// Parses Matrix Market text; `name` stands in for the path in error messages.
///
/// # Errors
/// [`IoError::Parse`] with the 1-based line of the first problem.
pub fn parse_matrix_market(text: &str, name: &Path) -> Result<SparseColMat<usize, f64>, IoError> {
    let err = |line: usize, message: String| IoError::Parse {
        path: PathBuf::from(name),
        line: Some(line),
        message,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (hl, header) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let words: Vec<String> = header
        .split_whitespace()
        .map(str::to_ascii_lowercase)
        .collect();
    if words.first().map(String::as_str) != Some("%%matrixmarket") {
        return Err(err(hl, "missing %%MatrixMarket header".into()));
    }
    if words.len() != 5 || words[1] != "matrix" || words[2] != "coordinate" {
        return Err(err(
            hl,
            format!("unsupported header {header:?} (need matrix coordinate)"),
        ));
    }
    if words[3] != "real" && words[3] != "integer" {
        return Err(err(
            hl,
            format!("unsupported field {:?} (need real or integer)", words[3]),
        ));
    }
    let symmetric = match words[4].as_str() {
        "general" => false,
        "symmetric" => true,
        other => return Err(err(hl, format!("unsupported symmetry {other:?}"))),
    };
    let mut data = lines.filter(|(_, l)| {
        let t = l.trim_start();
        !t.is_empty() && !t.starts_with('%')
    });
    let (sl, size) = data
        .next()
        .ok_or_else(|| err(hl + 1, "missing size line".into()))?;
    let nums: Vec<&str> = size.split_whitespace().collect();
    let parse_usize = |s: &str, line: usize, what: &str| -> Result<usize, IoError> {
        s.parse::<usize>()
            .map_err(|_| err(line, format!("invalid {what} {s:?}")))
    };
    if nums.len() != 3 {
        return Err(err(sl, "size line must be `rows cols entries`".into()));
    }
    let nrows = parse_usize(nums[0], sl, "row count")?;
    let ncols = parse_usize(nums[1], sl, "column count")?;
    let nnz = parse_usize(nums[2], sl, "entry count")?;
    if symmetric && nrows != ncols {
        return Err(err(sl, "a symmetric matrix must be square".into()));
    }
    let mut triplets = Vec::with_capacity(if symmetric { 2 * nnz } else { nnz }.min(1 << 28));
    let mut count = 0;
    let mut last_line = sl;
    for (l, line) in data {
        last_line = l;
        if count == nnz {
            return Err(err(l, format!("more than the {nnz} entries announced")));
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 3 {
            return Err(err(l, "an entry must be `row col value`".into()));
        }
        let i = parse_usize(f[0], l, "row index")?;
        let j = parse_usize(f[1], l, "column index")?;
        if i == 0 || i > nrows || j == 0 || j > ncols {
            return Err(err(
                l,
                format!("index ({i}, {j}) outside {nrows}×{ncols} (1-based)"),
            ));
        }
        let v: f64 = f[2]
            .parse()
            .map_err(|_| err(l, format!("invalid value {:?}", f[2])))?;
        triplets.push(Triplet::new(i - 1, j - 1, v));
        if symmetric && i != j {
            triplets.push(Triplet::new(j - 1, i - 1, v));
        }
        count += 1;
    }
    if count < nnz {
        return Err(err(
            last_line,
            format!("only {count} of the {nnz} announced entries"),
        ));
    }
    SparseColMat::try_new_from_triplets(nrows, ncols, &triplets)
        .map_err(|e| err(sl, format!("cannot build the matrix: {e:?}")))
}
