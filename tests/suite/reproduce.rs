//! `rheosph reproduce` and `rheosph plot` end to end at a very coarse spacing (wedge
//! dx = 30 mm, dam breaks 12.5 mm): every case runs, the report lists every figure, a
//! second call skips the finished cases and resumes an interrupted one.

use crate::common;

use common::{rheosph, stderr, summary, temp_dir};
use std::path::Path;

fn status(dir: &Path) -> String {
    summary(dir)["status"].as_str().unwrap().to_string()
}

#[test]
fn reproduce_runs_every_case_reports_and_resumes() {
    let dir = temp_dir("coarse");
    let d = dir.to_str().unwrap();
    let o = rheosph(&[
        "reproduce",
        "-o",
        d,
        "--dx",
        "0.03",
        "--jobs",
        "2",
        "--quiet",
    ]);
    let err = stderr(&o);
    // At this spacing the HB dam break (8 particles tall) may go unstable: exit 1, still a report.
    assert!(matches!(o.status.code(), Some(0 | 1)), "{err}");
    for case in rheosph::reproduce::CASES {
        assert!(
            dir.join(case).join("summary.json").is_file(),
            "{case}: {err}"
        );
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for fig in [
        "figures/fronts.png",
        "figures/initial_pressure.png",
        "wedge/force_vertical.png",
        "wedge/force_horizontal.png",
        "wedge/cp_t0.01085_Zf.png",
        "wedge/cp_t0.0223_Zf.png",
        "wedge/cp_t0.0267_Zc.png",
        "wedge/velocity_vertical.png",
        "wedge/field_t0.024.png",
        "figures/fluids_force.png",
        "figures/fluids_velocity.png",
        "figures/fluids_cp_zc.png",
        "wedge-hb2/field_t0.024.png",
    ] {
        assert!(
            report.contains(&format!("]({fig})")),
            "{fig} not in the report"
        );
        assert!(dir.join(fig).is_file(), "{fig} missing");
    }
    assert!(report.contains("checked trends reproduced"), "{report}");
    assert!(
        report.contains("Run-to-run band of the free drop") && report.contains("Verdict: "),
        "{report}"
    );
    assert!(report.contains("| wedge | 0.0300 |"), "{report}");

    // Interrupt one wedge case as a kill would leave it (a checkpoint), then reproduce again:
    // the finished cases are skipped, the interrupted one resumes to the same result.
    let case_dir = dir.join("wedge-hb4");
    let before = std::fs::read(case_dir.join("body.csv")).unwrap();
    let o = rheosph(&[
        "run",
        "wedge-hb4",
        "--dx",
        "0.03",
        "-o",
        case_dir.to_str().unwrap(),
        "--force",
        "--stop-at",
        "0.012",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(status(&case_dir).starts_with("interrupted"));
    let o = rheosph(&["reproduce", "-o", d, "--dx", "0.03", "--quiet"]);
    let err = stderr(&o);
    assert!(err.contains("wedge-hb4: resuming"), "{err}");
    assert!(
        err.contains("wedge: finished results found, skipped"),
        "{err}"
    );
    assert!(!err.contains("wedge-hb1: running"), "{err}");
    assert_eq!(status(&case_dir), "ok");
    assert_eq!(
        std::fs::read(case_dir.join("body.csv")).unwrap(),
        before,
        "resumed case differs"
    );

    // `plot` rebuilds the report from the results alone.
    std::fs::remove_file(dir.join("report.md")).unwrap();
    std::fs::remove_file(dir.join("figures/fluids_force.png")).unwrap();
    let o = rheosph(&["plot", d]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(dir.join("report.md").is_file() && dir.join("figures/fluids_force.png").is_file());
}

#[test]
fn plot_of_an_empty_folder_names_what_is_missing() {
    let dir = temp_dir("empty");
    let o = rheosph(&["plot", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("missing"), "{report}");
    let none = format!("0 of {} cases finished", rheosph::reproduce::CASES.len());
    assert!(report.contains(&none), "{report}");
    assert!(report.contains(", 0.0 min of computing"), "{report}");
}
