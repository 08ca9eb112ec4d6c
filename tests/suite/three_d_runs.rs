//! 3D cases run end to end (issue 27): the box at rest (`hydrostatic-3d`), the start-up of
//! a channel flow, restart bit identity in 3D, and the 3D keys' checks.

use rheosph::analysis::channel::{ChannelSolution, l2_error, profile};
use rheosph::case;
use rheosph::sim::{SimSpace, Simulation};
use rheosph::space::{Coords, D3};

use crate::common;

use common::{pool, restart_is_bit_identical, run_builtin, step_at_rest, summary};

/// What a box at rest gave after 1 s.
struct AtRest {
    /// Mean pressure of the bottom particle layer (Pa).
    p_bottom: f64,
    /// ρ0 g H (Pa).
    p_floor: f64,
    /// ρ0 g (H − dx/2), the exact hydrostatic pressure at the bottom layer's depth (Pa).
    p_layer: f64,
}

impl AtRest {
    /// The bottom layer's mean pressure within `tol` (relative) of ρ0 g (H − dx/2).
    fn assert_layer_within(&self, tol: f64) {
        let err = (self.p_bottom / self.p_layer - 1.0).abs();
        assert!(
            err < tol,
            "bottom pressure {} Pa vs {} Pa: {:.2} %",
            self.p_bottom,
            self.p_layer,
            100.0 * err
        );
    }
}

/// Runs the built-in `hydrostatic-3d` with `sets` for 1 s on 2 threads and checks that no
/// particle crossed a wall (none reflected back, none outside the box) and that the kinetic
/// energy stayed below 1e-4 ρ0 g H² × the floor area throughout.
fn box_at_rest(sets: &[&str]) -> AtRest {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (c, _) = case::load("hydrostatic-3d", &sets, None, None).unwrap();
    let t_end = 1.0;
    assert_eq!((c.dimension, c.time.t_end), (3, t_end));
    let (rho0, g, h_water) = (c.fluid.rho0, c.gravity_magnitude(), c.fluid_height());
    let (dx, area) = (c.numerics.dx, c.tank.length * c.tank.width.unwrap());
    let ke_limit = 1e-4 * rho0 * g * h_water * h_water * area;
    pool(2).install(|| {
        let mut sim = Simulation::<D3>::new(&c);
        let (reflections, ke_max) = step_at_rest(&mut sim, t_end);
        assert_eq!(reflections, 0, "particles crossed a wall");
        sim.check().expect("all particles inside the box");
        assert!(ke_max < ke_limit, "kinetic energy {ke_max:.3e} J above {ke_limit:.3e}");
        let bottom: Vec<f64> = (0..sim.fluid.len())
            .filter(|&i| sim.fluid.pos[i].z < dx)
            .map(|i| sim.fluid.pressure(i, &sim.eos))
            .collect();
        let per_layer = (c.tank.length / dx).round() * (c.tank.width.unwrap() / dx).round();
        assert_eq!(bottom.len(), per_layer as usize, "bottom layer count");
        let r = AtRest {
            p_bottom: bottom.iter().sum::<f64>() / bottom.len() as f64,
            p_floor: rho0 * g * h_water,
            p_layer: rho0 * g * (h_water - 0.5 * dx),
        };
        println!(
            "{sets:?}: bottom-layer pressure {:.2} Pa: {:+.2} % from rho0 g H = {:.2} Pa, {:+.2} % from rho0 g (H - dx/2) = {:.2} Pa; KE max {ke_max:.3e} J (limit {ke_limit:.3e})",
            r.p_bottom,
            100.0 * (r.p_bottom / r.p_floor - 1.0),
            r.p_floor,
            100.0 * (r.p_bottom / r.p_layer - 1.0),
            r.p_layer
        );
        r
    })
}

/// Water at rest in a box (built-in `hydrostatic-3d`, 10 layers at its default spacing),
/// 1 s of physical time (method.md §5, §4 mirror walls on faces, edges and corners): no
/// wall crossing, kinetic energy below 1e-4 ρ0 g H² × the floor area, and the bottom
/// layer's mean pressure within 1 % of the exact hydrostatic pressure at its depth,
/// ρ0 g (H − dx/2) (measured: +0.24 %). At 10 layers that depth is 5 % short of the floor's
/// ρ0 g H; the comparison with ρ0 g H itself is the ignored test below, at 30 layers.
#[test]
fn hydrostatic_box_stays_at_rest() {
    box_at_rest(&[]).assert_layer_within(0.01);
}

/// The same box with the Verlet scheme (method.md (8.4)–(8.6)): the same criteria and
/// tolerance (measured: see docs/performance.md, "One evaluation a step").
#[test]
fn hydrostatic_box_stays_at_rest_with_verlet() {
    box_at_rest(&["numerics.integrator=\"verlet\""]).assert_layer_within(0.01);
}

/// The criterion, bottom-layer pressure within 2 % of ρ0 g H, needs about 30 layers
/// (the layer's depth alone is dx/(2H) short): `hydrostatic-3d` at dx = H/30 in a
/// 0.04 m × 0.04 m box, 4320 particles (measured −0.66 %; about 20 minutes here,
/// docs/dimensions.md):
/// `cargo test --release --test suite three_d_runs:: -- --ignored`.
#[test]
#[ignore]
fn hydrostatic_box_at_30_layers_meets_rho0_g_h() {
    let r = box_at_rest(&[
        "numerics.dx=3.3333333333333335e-3",
        "tank.length=0.04",
        "tank.width=0.04",
        "fluid.blocks.0.x=[0.0, 0.04]",
        "fluid.blocks.0.y=[0.0, 0.04]",
    ]);
    let err = (r.p_bottom / r.p_floor - 1.0).abs();
    assert!(
        err < 0.02,
        "bottom pressure {} Pa vs {} Pa: {:.2} %",
        r.p_bottom,
        r.p_floor,
        100.0 * err
    );
}

/// A 3D run stopped with a checkpoint and resumed on another thread count writes the same
/// series and snapshots byte for byte as the uninterrupted run.
#[test]
fn restart_is_bit_identical_in_3d() {
    restart_is_bit_identical(
        "restart-3d",
        "hydrostatic-3d",
        &["--t-end", "0.05", "--set", "time.vtk_every=0.02"],
        "0.021",
        &[
            "series.csv",
            "particles_00002.vtu",
            "particles.pvd",
            "case.toml",
        ],
    );
}

/// The keys that follow the dimension: each mistake is refused with the key, the value and
/// what is allowed.
#[test]
fn the_dimension_keys_are_checked() {
    let cases: &[(&str, &[&str], &[&str])] = &[
        (
            "hydrostatic-3d",
            &["dimension=4"],
            &["dimension", "4", "2 or 3"],
        ),
        (
            "hydrostatic-3d",
            &["fluid.gravity=[0.0, -9.81]"],
            &["fluid.gravity", "3 components"],
        ),
        (
            "hydrostatic-3d",
            &["tank.width=-0.1"],
            &["tank.width", "positive"],
        ),
        (
            "hydrostatic-3d",
            &["fluid.blocks.0.y=[0.0, 0.2]"],
            &["fluid.blocks[0].y", "outside"],
        ),
        (
            "hydrostatic-3d",
            &["tank.walls=\"repulsive\""],
            &["tank.walls", "not available in 3D"],
        ),
        (
            "hydrostatic-3d",
            &["dimension=2"],
            &["tank.width", "3D key"],
        ),
        (
            "hydrostatic",
            &["tank.width=0.1"],
            &["tank.width", "3D key", "dimension = 3"],
        ),
        ("hydrostatic", &["dimension=3"], &["tank.width", "required"]),
        (
            "wedge",
            &["dimension=3", "tank.width=0.5"],
            &["body.length", "required in 3D unless tank.periodic_y"],
        ),
        ("wedge", &["body.length=0.5"], &["body.length", "3D key"]),
        (
            "dambreak-3d",
            &["body.length=2.0"],
            &["body.y", "outside the tank"],
        ),
        (
            "wedge-3d",
            &["tank.slip=\"no-slip\""],
            &["tank.slip", "free-slip", "symmetry plane"],
        ),
        (
            "wedge-3d",
            &["tank.periodic_y=true"],
            &["body.y", "symmetry plane", "periodic_y"],
        ),
        (
            "wedge-3d",
            &["tank.width=0.4"],
            &["body.length", "length/2", "tank.width = 0.4"],
        ),
        (
            "dambreak-3d",
            &["sensors.points.0=[0.8, 0.02]"],
            &["sensors.points[0]", "3 coordinates [x, y, z]"],
        ),
        (
            "dambreak-3d",
            &["gauges.points.1=[0.9, 0.5, 0.0]"],
            &["gauges.points[1]", "2 coordinates [x, y]"],
        ),
        (
            "dambreak-3d",
            &["gauges.points.1=[0.9, 1.5]"],
            &["gauges.points[1][1]", "0 ≤ y ≤ tank.width"],
        ),
        (
            "dambreak-3d",
            &["gauges.wet_kernel_sum=1.0"],
            &["gauges.wet_kernel_sum", "strictly between 0 and 1"],
        ),
        (
            "dambreak-3d",
            &["time.plane_y=1.5"],
            &["time.plane_y", "0 ≤ y ≤ tank.width"],
        ),
        (
            "dambreak",
            &["time.plane_y=0.1"],
            &["time.plane_y", "3D key"],
        ),
    ];
    let mut failures = Vec::new();
    for (name, sets, expect) in cases {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        match case::load(name, &sets, None, None) {
            Ok(_) => failures.push(format!("{name} {sets:?}: accepted")),
            Err(e) => {
                let msg = e.to_string();
                if let Some(miss) = expect.iter().find(|w| !msg.contains(*w)) {
                    failures.push(format!("{name} {sets:?}: no `{miss}` in: {msg}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The method.md §7 viscous term in 3D: the start-up of Newtonian Poiseuille flow
/// (`poiseuille-newtonian`, Morris et al. 1997) in a channel periodic along x and y,
/// 12 × 12 × 40 particles, against the exact series at νt/L² = 0.0225 and 0.1125 (t = 0.0225
/// and 0.1125 s): the L2 error of the layer-averaged u_x below 2 % of the steady centre-line
/// speed, the 2D case's tolerance (`tests/channel.rs`).
#[test]
fn transient_poiseuille_in_3d_matches_morris() {
    let text = rheosph::case::builtin::get("poiseuille-newtonian").unwrap();
    let (plane, _) = case::load_str("poiseuille-newtonian", text, &[]).unwrap();
    let exact = ChannelSolution::for_case(&plane).unwrap();
    // The same channel without its 2D profile probe, periodic along y as well.
    let text = &text[..text.find("[channel]").unwrap()];
    let sets: Vec<String> = [
        "dimension=3",
        "tank.width=3.0e-4",
        "tank.periodic_y=true",
        "fluid.gravity=[1.0e-4, 0.0, 0.0]",
        "time.t_end=0.1125",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let (c, _) = case::load_str("poiseuille-3d", text, &sets).unwrap();
    let (l, dx) = (c.tank.height, c.numerics.dx);
    pool(2).install(|| {
        let mut sim = Simulation::<D3>::new(&c);
        assert_eq!(sim.fluid.len(), 12 * 12 * 40);
        for t in [0.0225, 0.1125] {
            while sim.t < t - 1e-12 {
                sim.step(t).expect("the channel flow stays stable");
            }
            let z: Vec<f64> = sim.fluid.pos.iter().map(|x| x.z).collect();
            let u: Vec<f64> = sim.fluid.vel.iter().map(|v| v.x).collect();
            let bins = profile(&z, &u, &vec![1.0; z.len()], 0.0, l, dx);
            let e = l2_error(&bins, &exact, sim.t, exact.reference_speed());
            let v_max = sim.fluid.vel.iter().map(|v| v.y.abs().max(v.z.abs())).fold(0.0, f64::max);
            println!(
                "t = {:.4} s: L2 error {:.3} % of the centre-line speed; largest |u_y|, |u_z| {v_max:.2e} m/s",
                sim.t,
                100.0 * e
            );
            assert!(e < 0.02, "L2 error {:.2} % at t = {} s (target 2 %)", 100.0 * e, sim.t);
        }
    });
}

/// The body force of `sim` (N/m in 2D, N in 3D) at every multiple of `every` up to
/// `t_end`, each step landing on those times.
fn body_forces<S: SimSpace>(sim: &mut Simulation<S>, t_end: f64, every: f64) -> Vec<f64> {
    let n = (t_end / every).round() as usize;
    (1..=n)
        .map(|k| {
            let t = k as f64 * every;
            while sim.t < t - 1e-12 {
                sim.step(t).expect("the wedge entry stays stable");
            }
            sim.body.as_ref().unwrap().force().vertical()
        })
        .collect()
}

/// 2D ↔ 3D: the `wedge-constant` wedge (30°, 6.15 m/s prescribed) extruded across a periodic
/// width of 8 dx gives the 2D force per metre. Both in the same reduced mirror-wall tank
/// (1.2 m long, 1 m high, 0.6 m deep) at dx = 12 mm, 12 ms of entry; the vertical force sampled every
/// 0.5 ms, per metre of span in 3D. The mean over 4–12 ms must agree within 2 %, and every
/// sample within 5 % of the 2D mean force (the samples carry the particle noise of either run).
/// Measured: −0.11 % (docs/dimensions.md). About 3 minutes here, so out of CI:
/// `cargo test --release --test suite three_d_runs::extruded -- --ignored`.
#[test]
#[ignore]
fn extruded_wedge_gives_the_2d_force_per_metre() {
    let dx = 0.012;
    let width = 8.0 * dx;
    let common = [
        "tank.walls=\"mirror\"".to_string(),
        "tank.length=1.2".into(),
        "tank.height=1.0".into(),
        "fluid.blocks.0.x=[0.0, 1.2]".into(),
        "fluid.blocks.0.z=[0.0, 0.6]".into(),
        format!("numerics.dx={dx}"),
        "time.t_end=0.012".into(),
        "body.pressure_reading=\"kernel\"".into(),
    ];
    let (plane, _) = case::load("wedge-constant", &common, None, None).unwrap();
    let mut sets = common.to_vec();
    sets.extend([
        "dimension=3".to_string(),
        format!("tank.width={width}"),
        "tank.periodic_y=true".into(),
        "fluid.gravity=[0.0, 0.0, -9.81]".into(),
    ]);
    let (solid, _) = case::load("wedge-constant", &sets, None, None).unwrap();
    let (t_end, every) = (0.012, 5e-4);
    let (f2, f3) = pool(2).install(|| {
        let f2 = body_forces(&mut <Simulation>::new(&plane), t_end, every);
        let mut sim3 = Simulation::<D3>::new(&solid);
        println!("3D: {} fluid particles", sim3.fluid.len());
        let f3: Vec<f64> = body_forces(&mut sim3, t_end, every)
            .iter()
            .map(|f| f / width)
            .collect();
        (f2, f3)
    });
    let window = |f: &[f64]| {
        let w: Vec<f64> = f.iter().skip(7).copied().collect(); // from t = 4 ms
        w.iter().sum::<f64>() / w.len() as f64
    };
    let (m2, m3) = (window(&f2), window(&f3));
    for (k, (a, b)) in f2.iter().zip(&f3).enumerate() {
        println!(
            "t = {:.1} ms: 2D {a:9.1} N/m, 3D {b:9.1} N/m ({:+.2} %)",
            (k + 1) as f64 * 0.5,
            100.0 * (b / a - 1.0)
        );
    }
    println!(
        "mean over 4-12 ms: 2D {m2:.1} N/m, 3D {m3:.1} N/m ({:+.2} %)",
        100.0 * (m3 / m2 - 1.0)
    );
    assert!(
        (m3 / m2 - 1.0).abs() < 0.02,
        "3D mean {m3} N/m vs 2D {m2} N/m"
    );
    let worst = f2
        .iter()
        .zip(&f3)
        .skip(7)
        .map(|(a, b)| (b - a).abs() / m2)
        .fold(0.0, f64::max);
    assert!(
        worst < 0.05,
        "a sample differs by {:.1} % of the mean",
        100.0 * worst
    );
}

/// SPHERIC Test 2 (`dambreak-3d`, Kleefsman et al. 2005) at a coarse spacing, dx = 0.05 m
/// (about 5 000 particles, three across the box's height), to 0.5 s. The first impact on
/// the box, P1's first reading at or above 0.2 ρ0 g H (`sensors.arrival_level`), against
/// the measured record's (0.394 s,
/// `reference/spheric_test2_kleefsman2005_pressures_0to2s_fullrate.csv`): the issue asks
/// 0.02 s at the validation spacings (docs/validation.md: +17 ms at dx = H/17); at this
/// spacing the thin front arrives 22 ms late (28 ms with the artificial viscosity), and the
/// bound here is 0.03 s, the coarse spacing's, so that the check fails when the front or
/// the sensors change. The water has
/// reached gauge H2 (measured from 0.36 s) but not H1 behind the box (from 0.92 s).
#[test]
fn dambreak_3d_first_impact_on_the_box() {
    let (_, dir) = run_builtin(
        "dambreak-3d",
        &["time.vtk_every=0.0"],
        Some(0.05),
        Some(0.5),
        "first-impact",
    );
    let s = summary(&dir);
    let (c, _) = case::load("dambreak-3d", &[], None, None).unwrap();
    let h = c.sensors.as_ref().unwrap().scale_height;
    let scale = (c.gravity_magnitude() / h).sqrt();
    let p1 = &s["sensors"][0];
    assert_eq!(p1["name"], "1");
    let t = p1["t_star_of_arrival"]
        .as_f64()
        .expect("the flow reached P1")
        / scale;
    let t_ref = p1["reference_t_star_of_arrival"].as_f64().unwrap() / scale;
    assert!((t_ref - 0.394).abs() < 1e-3, "measured arrival {t_ref} s");
    assert!(
        (t - t_ref).abs() < 0.03,
        "first impact at {t:.4} s, measured {t_ref:.4} s"
    );
    let level = |k: usize| s["gauges"][k]["peak"][0].as_f64().unwrap() * h;
    assert!(level(1) > 0.01, "H2 dry: {}", level(1));
    assert!(
        level(0) < 0.01,
        "H1 wet before the water could pass the box: {}",
        level(0)
    );
    // The box's loads (body.csv, method.md (6.4)): the front pushes it towards −x once it
    // hits the face; before, the water has not reached it. The surface pressure at 0.45 s.
    let text = std::fs::read_to_string(dir.join("body.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (ct, cx) = (col("t"), col("fx"));
    assert!(
        head.contains(&"fz_section") && head.contains(&"my"),
        "{head:?}"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let fx_in = |a: f64, b: f64| {
        rows.iter()
            .filter(move |r| r[ct] >= a && r[ct] <= b)
            .map(|r| r[cx])
    };
    let before = fx_in(0.0, 0.38).fold(0.0f64, |m, f| m.max(f.abs()));
    let after = fx_in(t, 0.5).fold(0.0f64, f64::min);
    println!("box: |fx| ≤ {before:.1} N before 0.38 s, down to {after:.1} N after the impact");
    assert!(
        before < 1.0 && after < -50.0,
        "fx {before} N before, {after} N after"
    );
    assert!(dir.join("surface_t0.45.vtu").exists());
    // method.md (6.7): no fluid stays inside the box (2 particles by 0.5 s without the
    // reflection at this spacing, 161 by 0.6 s at H/21).
    let inside = col("fluid_inside");
    let leaked = rows.iter().map(|r| r[inside]).fold(0.0f64, f64::max);
    assert_eq!(leaked, 0.0, "fluid particles inside the box");
    let _ = std::fs::remove_dir_all(dir);
}
