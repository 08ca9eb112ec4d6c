//! The reference data of `reference/`: every file embedded in the binary, readable, with its
//! source line and its entry in `reference/README.md`; an installed binary draws it from any
//! folder; a case naming a table that does not exist is refused with the key.

use crate::common;

use common::{rheosph_in, stderr, summary, temp_dir};
use rheosph::reference::{self, EMBEDDED, Table};
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference");

#[test]
fn every_reference_file_is_embedded_sourced_and_listed() {
    let readme = std::fs::read_to_string(Path::new(DIR).join("README.md")).unwrap();
    let mut on_disk: Vec<String> = std::fs::read_dir(DIR)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    on_disk.sort();
    let mut embedded: Vec<String> = EMBEDDED.iter().map(|(n, _)| n.to_string()).collect();
    embedded.sort();
    assert_eq!(
        on_disk, embedded,
        "reference/*.csv and the embedded list differ"
    );
    for (name, text) in EMBEDDED {
        let disk = std::fs::read_to_string(Path::new(DIR).join(name)).unwrap();
        assert_eq!(&disk, text, "{name}: the embedded copy is not the file");
        assert!(
            readme.contains(&format!("`{name}`")),
            "{name} is not in README.md"
        );
        assert!(
            text.lines()
                .next()
                .is_some_and(|l| l.starts_with("# source:")),
            "{name} does not open with its `# source:` line"
        );
        // `quantity,value` tables have text keys (read as text by their test).
        if !text.contains("\nquantity,value\n") {
            let t = Table::parse(text, name).unwrap();
            assert!(
                !t.rows.is_empty() && t.rows.iter().all(|r| r.len() == t.columns.len()),
                "{name}: rows do not match the header"
            );
        }
    }
}

#[test]
fn a_file_of_the_override_folder_replaces_the_embedded_one() {
    let dir = temp_dir("reference-override");
    let name = "zhao1996_wedge30_velocity_eyedigitised.csv";
    let own = "# source: a test\nt_s,V_measured_m_per_s\n0.0,1.5\n";
    std::fs::write(dir.join(name), own).unwrap();
    assert_eq!(reference::text_in(Some(&dir), name).unwrap(), own);
    assert!(reference::text_in(None, name).unwrap().contains("Zhao"));
    // A name that is neither embedded nor in the folder is read as a path.
    let path = dir.join(name);
    assert_eq!(
        reference::text_in(None, path.to_str().unwrap()).unwrap(),
        own
    );
    assert!(reference::text_in(Some(&dir), "nowhere.csv").is_none());
}

/// A dam break run from an empty folder with no validation folder anywhere: Martin & Moyce
/// is compared (the front error is in the summary) and nothing is warned about.
#[test]
fn an_installed_binary_compares_with_the_experiment_from_any_folder() {
    let cwd = temp_dir("reference-anywhere");
    let out = cwd.join("db");
    let o = rheosph_in(
        &cwd,
        &[
            "run", "dambreak", "--dx", "4e-3", "--t-end", "0.05", "-o", "db", "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let s = summary(&out);
    assert!(
        s["front_max_rel_error"].as_f64().is_some(),
        "no front error: {s}"
    );
    assert!(out.join("front.png").is_file());
}

#[test]
fn a_missing_reference_table_is_refused_with_its_key() {
    let cwd = temp_dir("reference-missing");
    let o = rheosph_in(
        &cwd,
        &[
            "run",
            "dambreak",
            "--set",
            "dambreak.reference=[\"nowhere.csv\"]",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    for e in [
        "dambreak.reference[0]",
        "nowhere.csv",
        "martin_moyce1952_front_table",
    ] {
        assert!(msg.contains(e), "message lacks `{e}`:\n{msg}");
    }
    assert!(!cwd.join("out").exists(), "a refused case wrote output");
}
