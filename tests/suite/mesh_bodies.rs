//! Issue 27: bodies read from STL (`body.shape = "mesh"`). The 30° wedge section extruded
//! over 0.3 m as a mesh against the same body built by extrusion, in the reduced wedge
//! entry of `tests/three_d_bodies.rs`; the mesh on the symmetry plane against the whole
//! mesh; the checks of bad meshes (docs/dimensions.md, "Mesh bodies").

use crate::common;

use common::{pool, rheosph, stderr, temp_dir};
use rheosph::case;
use rheosph::sim::Simulation;
use rheosph::space::D3;
use std::path::Path;

/// An ASCII STL of the closed polygon `section` (counter-clockwise in (x, z)) extruded over
/// y in [−length/2, length/2], with rings at both ends and at y = 0 (the mesh is then
/// cut by no triangle at the mid-length), the ends closed by fans.
fn prism_stl(section: &[[f64; 2]], length: f64) -> String {
    let ys = [-0.5 * length, 0.0, 0.5 * length];
    let p = |k: usize, y: f64| {
        let v = section[k % section.len()];
        [v[0], y, v[1]]
    };
    let mut tris: Vec<[[f64; 3]; 3]> = Vec::new();
    // Each side quad split by the diagonal through its corner on the mid-length ring, so
    // that the two halves are mirror images (as their particles then are).
    for w in ys.windows(2) {
        for k in 0..section.len() {
            let (a, b, c, d) = (p(k, w[0]), p(k + 1, w[0]), p(k + 1, w[1]), p(k, w[1]));
            if w[0] < 0.0 {
                tris.push([a, c, b]);
                tris.push([a, d, c]);
            } else {
                tris.push([a, d, b]);
                tris.push([b, d, c]);
            }
        }
    }
    for k in 1..section.len() - 1 {
        tris.push([p(0, ys[0]), p(k, ys[0]), p(k + 1, ys[0])]);
        tris.push([p(0, ys[2]), p(k + 1, ys[2]), p(k, ys[2])]);
    }
    let mut s = String::from("solid prism\n");
    for t in tris {
        s += "facet normal 0 0 0\nouter loop\n";
        for v in t {
            s += &format!("vertex {:e} {:e} {:e}\n", v[0], v[1], v[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid prism\n"
}

/// The section of `wedge-3d` (30°, knuckles at ±0.25 m, 0.1 m sides), keel at the origin.
fn wedge_section() -> Vec<[f64; 2]> {
    let zk = 0.25 * 30f64.to_radians().tan();
    vec![
        [0.0, 0.0],
        [0.25, zk],
        [0.25, zk + 0.1],
        [-0.25, zk + 0.1],
        [-0.25, zk],
    ]
}

/// Writes the 0.3 m wedge prism into `dir` and returns its path.
fn wedge_mesh(dir: &Path) -> String {
    let path = dir.join("wedge.stl");
    std::fs::write(&path, prism_stl(&wedge_section(), 0.3)).unwrap();
    path.display().to_string()
}

/// The text of `wedge-3d` with its body the mesh `path` (no `body.length`).
fn mesh_case_text(path: &str) -> String {
    let text = case::builtin::get("wedge-3d").unwrap();
    let length = text
        .lines()
        .find(|l| l.starts_with("length = 1.0"))
        .expect("wedge-3d's body length");
    text.replace(length, "").replace(
        "shape = \"wedge\"",
        &format!("shape = \"mesh\"\nmesh = {path:?}"),
    )
}

/// `wedge-3d` (or, with `mesh`, [`mesh_case_text`]) shrunk to what CI affords (as
/// `tests/three_d_bodies.rs`): dx = 30 mm, a 0.3 m long wedge in a 0.9 m long tank
/// 0.45 m deep, entering at a prescribed 6.15 m/s; `sets` adds the variant's keys.
fn small_wedge(mesh: Option<&str>, sets: &[String]) -> case::Case {
    let mut all = common::small_wedge_keys();
    all.extend(sets.iter().cloned());
    match mesh {
        Some(path) => case::load_str("wedge-3d with a mesh", &mesh_case_text(path), &all),
        None => case::load("wedge-3d", &all, None, None),
    }
    .unwrap()
    .0
}

/// Whole-body fz by the interaction force (N) every millisecond from contact (t = 13 ms)
/// to 22 ms ([`common::entry_loads`]).
fn fz(case: &case::Case) -> Vec<f64> {
    common::entry_loads(case).iter().map(|l| l[0]).collect()
}

/// The half wedge on the symmetry plane at spacing `dx` (m), as a mesh and extruded:
/// (extruded, mesh) whole-body fz every millisecond from contact (13 ms) to 22 ms.
fn mesh_and_extruded(dx: f64) -> (Vec<f64>, Vec<f64>) {
    let dir = temp_dir(&format!("mesh-wedge-{dx}"));
    let path = wedge_mesh(&dir);
    let half = [
        "tank.width=0.45".to_string(),
        "fluid.blocks.0.y=[0.0, 0.45]".into(),
        format!("numerics.dx={dx}"),
    ];
    let extruded = small_wedge(
        None,
        &[half.to_vec(), vec!["body.length=0.3".into()]].concat(),
    );
    let mesh = small_wedge(Some(&path), &half);
    let b = Simulation::<D3>::new(&mesh).body.unwrap();
    let area: f64 = b.ds.iter().sum();
    let perimeter = 2.0 * (0.25 / 30f64.to_radians().cos() + 0.1) + 0.5;
    // Half the side (the half length) and one end face, the section's area.
    let section = 0.5 * 0.5 * 0.25 * 30f64.to_radians().tan() + 0.5 * 0.1;
    let exact = 0.5 * perimeter * 0.3 + section;
    assert!(
        (area - exact).abs() < 1e-6 * exact,
        "half surface {area} vs {exact} m²"
    );
    let (e, m) = pool(2).install(|| (fz(&extruded), fz(&mesh)));
    for (k, (a, b)) in e.iter().zip(&m).enumerate() {
        println!("t = {} ms: extruded {a:8.1} N, mesh {b:8.1} N", 13 + k);
    }
    (e, m)
}

/// The largest |mesh − extruded| over the samples `from..=to` (ms after t = 13 ms) as a
/// fraction of the extruded body's force at `to`.
fn largest_difference(e: &[f64], m: &[f64], from: usize, to: usize) -> f64 {
    let scale = e[to];
    assert!(scale > 1000.0, "the wedge is in the water: {scale} N");
    (from..=to)
        .map(|k| (e[k] - m[k]).abs() / scale)
        .fold(0.0, f64::max)
}

/// The wedge as a mesh, half on the symmetry plane, against the extruded wedge: the same
/// surface, its dummies in rows under the surface as the extruded body's, but the rows
/// sampled triangle by triangle, so the forces agree to the discretisation, not to
/// round-off. Required at dx = 30 mm: within 5 % of the extruded body's force at 18 ms
/// over the first 5 ms of the entry. Later, at this spacing (8 particles across the
/// half-breadth), they part by up to 20 %: the ignored test below refines.
/// Measured: docs/dimensions.md.
#[test]
fn a_mesh_wedge_gives_the_extruded_wedge_s_force() {
    let (e, m) = mesh_and_extruded(0.03);
    let worst = largest_difference(&e, &m, 0, 5);
    println!(
        "largest difference 13-18 ms: {:.2} % of {:.0} N",
        100.0 * worst,
        e[5]
    );
    assert!(worst < 0.05, "mesh against extruded: {worst}");
}

/// The same at dx = 15 mm, over the whole 9 ms: what the difference does as the spacing
/// falls (reported, docs/dimensions.md; required within 10 % of the force at 22 ms).
/// `cargo test --release --test suite mesh_bodies:: -- --ignored`.
#[test]
#[ignore]
fn a_mesh_wedge_converges_to_the_extruded_wedge() {
    let (e, m) = mesh_and_extruded(0.015);
    let worst = largest_difference(&e, &m, 0, 9);
    println!(
        "largest difference 13-22 ms: {:.2} % of {:.0} N",
        100.0 * worst,
        e[9]
    );
    assert!(worst < 0.10, "mesh against extruded: {worst}");
}

/// The mesh on the symmetry plane (the half at y ≥ 0, mirror copies of its dummies near the
/// plane) against the whole mesh in a tank twice as wide: the same lattice mirrored, so
/// the whole-body force agrees to round-off; required within 0.1 % of the last force, as
/// for the extruded body.
#[test]
fn a_mesh_on_the_symmetry_plane_gives_the_whole_mesh_s_force() {
    let dir = temp_dir("mesh-symmetry");
    let path = wedge_mesh(&dir);
    let half = [
        "tank.width=0.45".to_string(),
        "fluid.blocks.0.y=[0.0, 0.45]".into(),
    ];
    let whole = [
        "tank.width=0.9".to_string(),
        "fluid.blocks.0.y=[0.0, 0.9]".into(),
        "body.y=0.45".into(),
    ];
    let (h, w) = pool(2).install(|| {
        (
            fz(&small_wedge(Some(&path), &half)),
            fz(&small_wedge(Some(&path), &whole)),
        )
    });
    let scale = *w.last().unwrap();
    let worst = h
        .iter()
        .zip(&w)
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0, f64::max);
    println!("half × 2 {h:?}\nwhole {w:?}\nlargest difference {worst:.2e} of {scale:.0} N");
    assert!(scale > 1000.0 && worst < 1e-3, "{worst} of {scale} N");
}

/// Bad meshes get an error that names `body.mesh` and says what is wrong; a length beside
/// a mesh, an asymmetric mesh on the symmetry plane and a mesh in 2D are refused. A mesh
/// named relative to the case file is found beside it.
#[test]
fn bad_meshes_are_refused_with_the_reason() {
    let dir = temp_dir("mesh-bad");
    std::fs::write(dir.join("wedge.stl"), prism_stl(&wedge_section(), 0.3)).unwrap();
    let text = prism_stl(&wedge_section(), 0.3);
    let cut = text.rfind("facet normal").unwrap();
    std::fs::write(
        dir.join("open.stl"),
        format!("{}endsolid prism\n", &text[..cut]),
    )
    .unwrap();
    // The prism over y in [−0.15, 0.2]: not symmetric about y = 0.
    let long =
        prism_stl(&wedge_section(), 0.3).replace(&format!(" {:e} ", 0.15), &format!(" {:e} ", 0.2));
    std::fs::write(dir.join("shifted.stl"), long).unwrap();
    let case_file = |name: &str, mesh: &str| {
        let p = dir.join(name);
        std::fs::write(&p, mesh_case_text(mesh)).unwrap();
        p.display().to_string()
    };
    let good = case_file("good.toml", "wedge.stl");
    let out = dir.join("out").display().to_string();
    let check = |case: &str, sets: &[&str]| {
        let mut args = vec!["run", case, "-q", "-o", &out, "--t-end", "1e-9"];
        for s in sets {
            args.extend(["--set", s]);
        }
        rheosph(&args)
    };
    // The good mesh, found beside its case file, passes validation (a zero-length run),
    // and the snapshot at t = 0 comes with its plane pictures through the body.
    let o = check(&good, &["numerics.dx=0.05", "time.vtk_every=1e-9"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "plane_00000_p.png",
        "plane_00000_u.png",
        "pressure_final.png",
    ] {
        assert!(dir.join("out").join(f).is_file(), "{f} missing");
    }
    let cases: [(String, &[&str], &str, &str); 5] = [
        (
            case_file("none.toml", "no-such.stl"),
            &[],
            "body.mesh",
            "not a built-in mesh either",
        ),
        (
            case_file("open.toml", "open.stl"),
            &[],
            "body.mesh",
            "not a closed",
        ),
        (
            good.clone(),
            &["body.length=0.3"],
            "body.length",
            "the mesh has its own length",
        ),
        (
            case_file("shifted.toml", "shifted.stl"),
            &[],
            "body.mesh",
            "must be symmetric about its plane y = 0",
        ),
        (
            good.clone(),
            &["body.mesh_scale=0.0"],
            "body.mesh_scale",
            "must be",
        ),
    ];
    for (case, sets, key, says) in cases {
        let o = check(&case, sets);
        let e = stderr(&o);
        assert!(!o.status.success(), "{case} {sets:?} passed");
        assert!(e.contains(key) && e.contains(says), "{case} {sets:?}: {e}");
    }
    let o = check(
        "wedge",
        &["body.shape=\"mesh\"", "body.mesh=\"cone-45.stl\""],
    );
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("body.shape") && e.contains("3D key"),
        "{e}"
    );
}
