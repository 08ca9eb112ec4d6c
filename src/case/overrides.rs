//! `--set KEY=VALUE`: dotted TOML paths into the raw case table.

/// Sets `path = value` in `table`. The value is parsed as a TOML value (`1e-3`, `true`,
/// `[0.0, -9.81]`, `"gaussian"`); a bare word that is not valid TOML is taken as a string.
/// Intermediate tables are created; a number selects an element of an array (`fluid.blocks.0.x`).
pub fn apply(table: &mut toml::Table, assignment: &str) -> Result<(), String> {
    let (path, value) = assignment
        .split_once('=')
        .ok_or_else(|| format!("`{assignment}`: expected KEY=VALUE, e.g. fluid.rho0=1200"))?;
    let path = path.trim();
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.trim().is_empty()) {
        return Err(format!(
            "`{assignment}`: the key `{path}` has an empty part"
        ));
    }
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &keys, parse_value(value.trim()), assignment);
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result
}

fn set_path(
    root: &mut toml::Value,
    keys: &[&str],
    new: toml::Value,
    assignment: &str,
) -> Result<(), String> {
    let mut cur = root;
    for (n, key) in keys.iter().enumerate() {
        let last = n + 1 == keys.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert((*key).to_string(), new);
                    return Ok(());
                }
                t.entry((*key).to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = key.parse().map_err(|_| {
                    format!("`{assignment}`: `{key}` must be an array index (0, 1, ...)")
                })?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    format!(
                        "`{assignment}`: index {idx} is past the end (the array has {len} elements)"
                    )
                })?;
                if last {
                    *slot = new;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(format!(
                    "`{assignment}`: `{}` is a value, not a table",
                    keys[..n].join(".")
                ));
            }
        };
    }
    Ok(())
}

fn parse_value(value: &str) -> toml::Value {
    match format!("v = {value}").parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(value.to_string())),
        Err(_) => toml::Value::String(value.to_string()),
    }
}
