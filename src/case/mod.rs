//! Case files: schema, loading, overrides, validation, built-in cases and geometry.

pub mod body_spec;
pub mod builtin;
pub mod geometry;
pub mod overrides;
pub mod probe_spec;
pub mod schema;
pub mod validate;

pub use body_spec::*;
pub use probe_spec::*;
pub use schema::*;
pub use validate::{Problem, Validation};

use std::path::{Path, PathBuf};

/// Why a case could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// Neither a built-in case nor a readable file.
    #[error(
        "`{0}` is neither a built-in case nor a file; built-in cases are: {1} (see `rheosph cases`)"
    )]
    UnknownCase(String, String),
    /// The file could not be read.
    #[error("cannot read case file `{path}`: {source}")]
    Unreadable {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax error.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax {
        /// File or case name.
        origin: String,
        /// Parser message (with line and column).
        message: String,
    },
    /// A key with a wrong type, unknown key or missing key.
    #[error("{origin}: {message}")]
    Schema {
        /// File or case name.
        origin: String,
        /// Message naming the key path.
        message: String,
    },
    /// A `--set` that could not be applied.
    #[error("--set {0}")]
    Override(String),
    /// One or more values out of range.
    #[error("{origin}: the case is not valid:\n{problems}")]
    Invalid {
        /// File or case name.
        origin: String,
        /// One line per problem.
        problems: String,
    },
}

/// Where a case came from, and its raw TOML table (before typing).
#[derive(Debug, Clone)]
pub struct RawCase {
    /// "built-in case `x`" or the file path.
    pub origin: String,
    /// The TOML table.
    pub table: toml::Table,
    /// The case file's folder (none for a built-in case): where `body.mesh` is looked
    /// up first.
    pub dir: Option<PathBuf>,
}

/// Loads a built-in case by name or a TOML file by path.
pub fn load_raw(name_or_path: &str) -> Result<RawCase, CaseError> {
    let (origin, text) = if let Some(text) = builtin::get(name_or_path) {
        (format!("built-in case `{name_or_path}`"), text.to_string())
    } else {
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(CaseError::UnknownCase(
                name_or_path.to_string(),
                builtin::names().join(", "),
            ));
        }
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Unreadable {
            path: path.to_path_buf(),
            source,
        })?;
        (path.display().to_string(), text)
    };
    let mut raw = parse_raw(origin, &text)?;
    if builtin::get(name_or_path).is_none() {
        raw.dir = Path::new(name_or_path).parent().map(Path::to_path_buf);
    }
    Ok(raw)
}

/// Parses case text (TOML) that came from `origin` (used in messages).
pub fn parse_raw(origin: String, text: &str) -> Result<RawCase, CaseError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| CaseError::Syntax {
            origin: origin.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
    Ok(RawCase {
        origin,
        table,
        dir: None,
    })
}

impl RawCase {
    /// Applies one `KEY=VALUE` override (dotted TOML path).
    pub fn set(&mut self, assignment: &str) -> Result<(), CaseError> {
        overrides::apply(&mut self.table, assignment).map_err(CaseError::Override)
    }

    /// Types the table into a [`Case`]; errors name the key path.
    pub fn parse(&self) -> Result<Case, CaseError> {
        let value = toml::Value::Table(self.table.clone());
        serde_path_to_error::deserialize::<_, Case>(value).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            // The TOML error repeats the path on a line "in `a.b`"; the message already has it.
            let inner: Vec<&str> = inner.lines().filter(|l| !l.starts_with("in `")).collect();
            let inner = inner.join("\n");
            let inner = inner
                .trim_end()
                .replace("expected f64", "expected a number")
                .replace("expected u64", "expected a whole number ≥ 0")
                .replace("expected usize", "expected a whole number ≥ 0");
            let inner = inner.as_str();
            let message = if path == "." || path.is_empty() {
                inner.to_string()
            } else {
                format!("key `{path}`: {inner}")
            };
            CaseError::Schema {
                origin: self.origin.clone(),
                message,
            }
        })
    }
}

use crate::physics::params::Dissipation;

impl Case {
    /// Fills the defaults that depend on other keys (written out in the resolved case).
    pub fn resolve(&mut self) {
        if self.fluid.gravity.is_none() {
            self.fluid.gravity = Some(schema::default_gravity(self.dimension));
        }
        if self.boundary.d0.is_none() {
            let g = self.gravity_magnitude();
            self.boundary.d0 = Some(5.0 * g * self.fluid_height());
        }
        if self.numerics.artificial_viscosity.is_none() {
            self.numerics.artificial_viscosity = Some(self.default_artificial_viscosity());
        }
        if let Some(b) = self.body.as_mut() {
            b.reflect_crossings = Some(b.reflects_crossings());
        }
    }

    /// Whether the momentum equation uses the artificial viscosity (resolved default:
    /// only when there is no physical viscosity, method.md §7, and the dissipation is the
    /// artificial one).
    pub fn uses_artificial_viscosity(&self) -> bool {
        self.numerics
            .artificial_viscosity
            .unwrap_or(self.default_artificial_viscosity())
    }

    fn default_artificial_viscosity(&self) -> bool {
        !self.rheology.is_viscous() && self.numerics.dissipation == Dissipation::Artificial
    }

    /// The largest expected flow speed U_max (m/s): `fluid.u_max`, else 2 sqrt(g H) of the
    /// tallest block (the front speed of its dam break).
    pub fn u_max(&self) -> f64 {
        self.fluid
            .u_max
            .unwrap_or_else(|| 2.0 * (self.gravity_magnitude() * self.fluid_height()).sqrt())
    }

    /// The components of the gravity vector (m/s²): `fluid.gravity`, or the default of the
    /// case's dimension before [`Case::resolve`] filled it in.
    pub fn gravity_components(&self) -> Vec<f64> {
        self.fluid
            .gravity
            .clone()
            .unwrap_or_else(|| schema::default_gravity(self.dimension))
    }

    /// The gravity vector in the space `S` (m/s²); zero components where the case gives
    /// fewer than `S::DIM` (validation requires exactly that many).
    pub fn gravity<S: crate::space::Space>(&self) -> S::Vector {
        let mut g = <S::Vector as crate::space::Coords>::ZERO;
        for (a, v) in self
            .gravity_components()
            .into_iter()
            .take(S::DIM)
            .enumerate()
        {
            g[a] = v;
        }
        g
    }

    /// |g| (m/s²).
    pub fn gravity_magnitude(&self) -> f64 {
        self.gravity_components()
            .iter()
            .map(|g| g * g)
            .sum::<f64>()
            .sqrt()
    }

    /// Height of the tallest fluid block above the tank floor (m).
    pub fn fluid_height(&self) -> f64 {
        self.fluid.blocks.iter().map(|b| b.z[1]).fold(0.0, f64::max)
    }

    /// Smoothing length h = h_over_dx · dx (m).
    pub fn h(&self) -> f64 {
        self.numerics.h_over_dx * self.numerics.dx
    }

    /// The method.md §2 equation of state of the fluid.
    pub fn eos(&self) -> crate::eos::Tait {
        let f = &self.fluid;
        crate::eos::Tait {
            rho0: f.rho0,
            c0: f.c0,
            gamma: f.gamma,
            p0: f.p0,
            d1: f.d1,
            p_min: f.p_min.unwrap_or(f64::NEG_INFINITY),
        }
    }

    /// The resolved case as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a typed case always serialises")
    }
}

/// Loads, overrides, types, resolves and validates a case in one go. `dx` and `t_end` are
/// the `--dx` and `--t-end` shortcuts.
pub fn load(
    name_or_path: &str,
    sets: &[String],
    dx: Option<f64>,
    t_end: Option<f64>,
) -> Result<(Case, Validation), CaseError> {
    finish_load(load_raw(name_or_path)?, sets, dx, t_end)
}

/// [`load`] for case text that is already in memory (`origin` names it in messages).
pub fn load_str(
    origin: &str,
    text: &str,
    sets: &[String],
) -> Result<(Case, Validation), CaseError> {
    finish_load(parse_raw(origin.to_string(), text)?, sets, None, None)
}

fn finish_load(
    mut raw: RawCase,
    sets: &[String],
    dx: Option<f64>,
    t_end: Option<f64>,
) -> Result<(Case, Validation), CaseError> {
    for s in sets {
        raw.set(s)?;
    }
    if let Some(dx) = dx {
        raw.set(&format!("numerics.dx={dx:e}"))?;
    }
    if let Some(t) = t_end {
        raw.set(&format!("time.t_end={t:e}"))?;
    }
    let mut case = raw.parse()?;
    case.resolve();
    if let (Some(dir), Some(body)) = (&raw.dir, case.body.as_mut()) {
        body.resolve_mesh_path(dir);
    }
    let v = validate::validate(&case);
    if !v.errors.is_empty() {
        return Err(CaseError::Invalid {
            origin: raw.origin,
            problems: v
                .errors
                .iter()
                .map(|p| format!("  - {p}"))
                .collect::<Vec<_>>()
                .join("\n"),
        });
    }
    Ok((case, v))
}
