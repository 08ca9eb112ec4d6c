//! The reference data of `reference/` (CSV with `#` comment lines, then one header line):
//! embedded in the binary, so that an installed `rheosph` draws experiments and theory from
//! any working directory. `reference/README.md` lists every file, its source and its reader.

use anyhow::{Context, Result, anyhow};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Generates the table of embedded files from their names: each is `reference/<name>`.
macro_rules! embedded {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../reference/", $name)))),*]
    };
}

/// The files of `reference/`, by name, with their text.
pub const EMBEDDED: &[(&str, &str)] = embedded![
    "boom2024_cone_drop_rigid_halfangle45_H100cm.csv",
    "lobovsky2014_H300_pressure_event5_sensors_1_2_2L_3.csv",
    "lobovsky2014_H300_pressure_sensor2_percentiles.csv",
    "martin_moyce1952_front_n2_2_a2p25in_pysph.csv",
    "martin_moyce1952_front_table_n2_2_ocellaris.csv",
    "poiseuille_steady_nonnewtonian_normalised.csv",
    "poiseuille_transient_newtonian_morris1997_nondim.csv",
    "spheric_test2_kleefsman2005_pressures_0to2s_fullrate.csv",
    "spheric_test2_kleefsman2005_water_heights.csv",
    "wedge30_V6p15_constant_velocity_theory_timeseries.csv",
    "wedge30_constant_velocity_theory_coefficients.csv",
    "wedge30_wagner_pressure_constant_velocity.csv",
    "zhao1996_wedge30_force_eyedigitised.csv",
    "zhao1996_wedge30_velocity_eyedigitised.csv",
    "zhao_faltinsen1993_similarity_peak.csv",
];

/// The override folder `$RHEOSPH_VALIDATION_DIR`, when it is set to a folder: a file there
/// takes the place of the embedded one of the same name.
pub fn override_dir() -> Option<PathBuf> {
    let d = PathBuf::from(std::env::var_os("RHEOSPH_VALIDATION_DIR")?);
    d.is_dir().then_some(d)
}

/// The text of the reference `name`: from the folder `overrides` when it holds a file of
/// that name, else the embedded copy, else the file at the path `name` itself.
pub fn text_in(overrides: Option<&Path>, name: &str) -> Option<Cow<'static, str>> {
    if let Some(p) = overrides.map(|d| d.join(name)).filter(|p| p.is_file()) {
        return std::fs::read_to_string(p).ok().map(Cow::Owned);
    }
    if let Some((_, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) {
        return Some(Cow::Borrowed(text));
    }
    let p = Path::new(name);
    p.is_file()
        .then(|| std::fs::read_to_string(p).ok().map(Cow::Owned))
        .flatten()
}

/// What a reference name may be, for messages: the built-in tables or a CSV file.
fn allowed() -> String {
    let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
    format!(
        "must name a built-in reference table ({}) or an existing CSV file",
        names.join(", ")
    )
}

/// Why a reference name is not usable, or `None` when it is: for the case validator, which
/// reports it with the key.
pub fn problem(name: &str) -> Option<String> {
    text_in(override_dir().as_deref(), name)
        .is_none()
        .then(allowed)
}

/// The text of the reference `name`, with `$RHEOSPH_VALIDATION_DIR` as the override folder
/// ([`text_in`]).
pub fn text(name: &str) -> Result<Cow<'static, str>> {
    text_in(override_dir().as_deref(), name)
        .ok_or_else(|| anyhow!("no reference data `{name}`: {}", allowed()))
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
    /// The reference table `name` ([`text`]).
    pub fn load(name: &str) -> Result<Self> {
        Self::parse(&text(name)?, name)
    }

    /// Parses a reference CSV; `label` names it in errors.
    pub fn parse(text: &str, label: &str) -> Result<Self> {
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
                .with_context(|| format!("{label}:{}: not a row of numbers", n + 1))?;
            rows.push(row);
        }
        let columns = columns.ok_or_else(|| anyhow!("{label}: no header line"))?;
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
