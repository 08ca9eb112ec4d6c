//! Issue 27: the loads of a 3D body. A body cut at mid-length by the symmetry plane y = 0
//! (half the particles) against the whole body in a tank twice as wide: the same force on
//! the whole body and on its measuring section (method.md (6.7)–(6.8), docs/dimensions.md).

use crate::common;

use common::pool;
use rheosph::case;

/// `wedge-3d` shrunk to what CI affords: dx = 30 mm, a 0.3 m long wedge in a 0.9 m long
/// tank 0.45 m deep, entering at a prescribed 6.15 m/s; `sets` adds the variant's keys.
fn small_wedge(sets: &[&str]) -> case::Case {
    let mut all = common::small_wedge_keys();
    all.push("body.length=0.3".into());
    all.extend(sets.iter().map(|s| s.to_string()));
    case::load("wedge-3d", &all, None, None).unwrap().0
}

/// The half on the symmetry plane (free-slip mirror face y = 0, width 0.45 m) gives the
/// whole body's force and the section's force of the whole body centred in a 0.9 m wide
/// tank: both are the same lattice mirrored, so they agree to round-off until the entry's
/// round-off grows; required within 0.1 % of the whole body's last force at every sample.
/// Measured: docs/dimensions.md.
#[test]
fn a_symmetry_plane_gives_the_whole_body_s_loads() {
    let half = small_wedge(&["tank.width=0.45", "fluid.blocks.0.y=[0.0, 0.45]"]);
    let whole = small_wedge(&[
        "tank.width=0.9",
        "fluid.blocks.0.y=[0.0, 0.9]",
        "body.y=0.45",
    ]);
    let (h, w) = pool(2).install(|| (common::entry_loads(&half), common::entry_loads(&whole)));
    let scale = w.last().unwrap()[0];
    assert!(scale > 1000.0, "the wedge is in the water: {scale} N");
    let mut worst = [0.0f64; 2];
    for (k, (a, b)) in h.iter().zip(&w).enumerate() {
        println!(
            "t = {} ms: half × 2 {:8.1} / {:7.1} N, whole {:8.1} / {:7.1} N (body / section)",
            13 + k,
            a[0],
            a[1],
            b[0],
            b[1]
        );
        for j in 0..2 {
            worst[j] = worst[j].max((a[j] - b[j]).abs() / scale);
        }
    }
    println!(
        "largest difference / {scale:.0} N: body {:.2e}, section {:.2e}",
        worst[0], worst[1]
    );
    assert!(
        worst[0] < 1e-3 && worst[1] < 1e-3,
        "half against whole: {worst:?} of {scale} N"
    );
}
