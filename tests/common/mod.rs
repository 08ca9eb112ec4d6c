//! Helpers shared by the integration tests.
#![allow(dead_code)]

use rheosph::analysis::reference::{Table, validation_dir};
use rheosph::case;
use rheosph::run::{RunOptions, RunResult, run_case};
use std::path::PathBuf;

/// Runs a built-in case (with `--set`-style overrides, `--dx`, `--t-end`) on 2 threads into
/// a fresh temporary folder named by `tag`, asserts it reached its end time, and returns
/// the result and the folder.
pub fn run_builtin(
    name: &str,
    sets: &[&str],
    dx: Option<f64>,
    t_end: Option<f64>,
    tag: &str,
) -> (RunResult, PathBuf) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (c, _) = case::load(name, &sets, dx, t_end).unwrap();
    let dir =
        std::env::temp_dir().join(format!("rheosph-test-{name}-{tag}-{}", std::process::id()));
    let r = run_case(
        &c,
        &RunOptions {
            threads: 2,
            ..RunOptions::new(dir.clone())
        },
    )
    .unwrap();
    assert!(r.ok(), "{name} {sets:?}: {}", r.summary.status);
    (r, dir)
}

/// A reference table of `../shared/validation/`.
pub fn table(file: &str) -> Table {
    let dir = validation_dir().expect("../shared/validation is present");
    Table::read(&dir.join(file)).unwrap()
}
