//! The pressure sensors (method.md (9.5)).

use crate::common;
use rheosph::case::load;
use rheosph::dim::Vector;
use rheosph::sim::Simulation;

/// Water at rest (`hydrostatic`, H = 0.1 m, from the method.md §5 state): after one step the
/// sensors on the side wall and the bed read the hydrostatic pressure ρ0 g (H − z).
/// Reference: ρ0 g (H − z); tolerance 0.1 % of ρ0 g H (the kernel average of a linear field
/// with its mirror images is exact but for one step's density changes; measured: 0.009 %
/// on the bed, below 1e-5 on the side walls).
/// A sensor above the free surface reads dry, 0 Pa.
#[test]
fn sensors_read_the_hydrostatic_pressure() {
    let (case, _) = load("hydrostatic", &[], None, None).unwrap();
    let (rho0, g) = (case.fluid.rho0, 9.81);
    let h = case.fluid.blocks[0].z[1];
    let mut sim = <Simulation>::new(&case);
    sim.step(f64::INFINITY).unwrap();
    let len = case.tank.length;
    let mut worst: f64 = 0.0;
    for x in [
        Vector::new(len, 0.0),
        Vector::new(len, 0.025),
        Vector::new(len, 0.05),
        Vector::new(len, 0.075),
        Vector::new(0.5 * len, 0.0),
        Vector::new(0.0, 0.04),
    ] {
        let p = sim.pressure_at(x, 0.5);
        let exact = rho0 * g * (h - x.y);
        let err = (p - exact).abs() / (rho0 * g * h);
        eprintln!(
            "sensor at {x:?}: {p:.2} Pa against {exact:.2} Pa ({:.3} % of ρ0 g H)",
            100.0 * err
        );
        worst = worst.max(err);
    }
    assert!(
        worst < 1e-3,
        "largest error {:.3} % of ρ0 g H",
        100.0 * worst
    );
    assert_eq!(sim.pressure_at(Vector::new(0.5 * len, h + 0.03), 0.5), 0.0);
}

/// A run with sensors and gauges (SPHERIC Test 2 at a coarse spacing, the box a fixed
/// body) stopped with a checkpoint and resumed writes the uninterrupted run's records byte
/// for byte: the probes keep only their samples in the checkpoint, the case gives back
/// their keys (a checkpoint that stored the case's optional keys could not be read back).
#[test]
fn restart_with_sensors_and_gauges_is_bit_identical() {
    common::restart_is_bit_identical(
        "restart-sensors",
        "dambreak-3d",
        &["--dx", "0.055", "--t-end", "0.05"],
        "0.021",
        &["series.csv", "pressure.csv", "levels.csv", "body.csv"],
    );
}
