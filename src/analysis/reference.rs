//! Reading the reference data of `../shared/validation/` (CSV with `#` comment lines, then
//! one header line).

use anyhow::{Context, Result, anyhow};
use std::path::{Path, PathBuf};

/// The validation folder: `$RHEOSPH_VALIDATION_DIR`, else `../shared/validation` from the
/// working directory, else the one beside the source checkout this binary was built from.
pub fn validation_dir() -> Option<PathBuf> {
    if let Ok(d) = std::env::var("RHEOSPH_VALIDATION_DIR") {
        let p = PathBuf::from(d);
        if p.is_dir() {
            return Some(p);
        }
    }
    let candidates = [
        PathBuf::from("../shared/validation"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/validation"),
    ];
    candidates.into_iter().find(|p| p.is_dir())
}

/// A reference table: its column names, rows and the `# source:` line.
#[derive(Debug, Clone)]
pub struct Table {
    /// Column names from the header line.
    pub columns: Vec<String>,
    /// Data rows.
    pub rows: Vec<Vec<f64>>,
    /// The `# source:` comment, if any.
    pub source: String,
}

impl Table {
    /// Reads a reference CSV.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading reference data {}", path.display()))?;
        let mut source = String::new();
        let mut columns = None;
        let mut rows = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(c) = line.strip_prefix('#') {
                if let Some(s) = c.trim().strip_prefix("source:") {
                    source = s.trim().to_string();
                }
                continue;
            }
            if columns.is_none() {
                columns = Some(
                    line.split(',')
                        .map(|s| s.trim().to_string())
                        .collect::<Vec<_>>(),
                );
                continue;
            }
            let row = line
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
                .with_context(|| format!("{}:{}: not a row of numbers", path.display(), n + 1))?;
            rows.push(row);
        }
        let columns = columns.ok_or_else(|| anyhow!("{}: no header line", path.display()))?;
        Ok(Self {
            columns,
            rows,
            source,
        })
    }

    /// The values of the named column.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let k =
            self.columns.iter().position(|c| c == name).ok_or_else(|| {
                anyhow!("no column `{name}` (columns: {})", self.columns.join(", "))
            })?;
        Ok(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Linear interpolation of a sampled curve (x increasing) at `x`; `None` outside its range.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    if xs.is_empty() || x < xs[0] || x > xs[xs.len() - 1] {
        return None;
    }
    let k = xs.partition_point(|&v| v < x);
    if k == 0 {
        return Some(ys[0]);
    }
    let (xa, xb, ya, yb) = (xs[k - 1], xs[k], ys[k - 1], ys[k]);
    if xb == xa {
        return Some(yb);
    }
    Some(ya + (yb - ya) * (x - xa) / (xb - xa))
}
