//! Built-in cases, embedded in the binary from `cases/*.toml`.

/// (name, one-line summary, TOML text) of each built-in case.
pub const CASES: &[(&str, &str, &str)] = &[
    (
        "wedge",
        "method.md §10.2 free drop of a 30° wedge into water (the default case)",
        include_str!("../../cases/wedge.toml"),
    ),
    (
        "wedge-constant",
        "the method.md §10.2 wedge entering water at a constant 6.15 m/s",
        include_str!("../../cases/wedge-constant.toml"),
    ),
    (
        "wedge-similarity",
        "a 1 m wedge entering water at a constant 6.15 m/s: Cp against the similarity solution",
        include_str!("../../cases/wedge-similarity.toml"),
    ),
    (
        "wedge-hb1",
        "method.md §10.3 wedge drop into Herschel–Bulkley fluid 1 (τ_y = 10 Pa, N = 1.6)",
        include_str!("../../cases/wedge-hb1.toml"),
    ),
    (
        "wedge-hb2",
        "method.md §10.3 wedge drop into Herschel–Bulkley fluid 2 (τ_y = 200 Pa, N = 1.6)",
        include_str!("../../cases/wedge-hb2.toml"),
    ),
    (
        "wedge-hb3",
        "method.md §10.3 wedge drop into Herschel–Bulkley fluid 3 (τ_y = 200 Pa, N = 1.35)",
        include_str!("../../cases/wedge-hb3.toml"),
    ),
    (
        "wedge-hb4",
        "method.md §10.3 wedge drop into Herschel–Bulkley fluid 4 (τ_y = 10 Pa, N = 1.6)",
        include_str!("../../cases/wedge-hb4.toml"),
    ),
    (
        "wedge-newtonian-viscous",
        "method.md §10.3 fluid 5: the wedge drop into a Newtonian fluid with μ = 0.001 Pa·s",
        include_str!("../../cases/wedge-newtonian-viscous.toml"),
    ),
    (
        "dambreak",
        "Martin & Moyce (1952) water column collapse, n² = 2",
        include_str!("../../cases/dambreak.toml"),
    ),
    (
        "dambreak-lobovsky",
        "Lobovsky et al. (2014) dam break, H = 0.3 m: impact pressure on the far wall",
        include_str!("../../cases/dambreak-lobovsky.toml"),
    ),
    (
        "hydrostatic",
        "water at rest in a tank, from the method.md §5 hydrostatic state",
        include_str!("../../cases/hydrostatic.toml"),
    ),
    (
        "dambreak-3d",
        "SPHERIC Test 2: 3D dam break against a box, water levels and pressures (3D)",
        include_str!("../../cases/dambreak-3d.toml"),
    ),
    (
        "wedge-3d",
        "the 30° drop-test wedge at its real length, 1 m and 241 kg, dropped at 6.15 m/s (3D)",
        include_str!("../../cases/wedge-3d.toml"),
    ),
    (
        "cone-drop",
        "the 45° cone of Boom et al. 2024 dropped from 1 m, a body read from STL (3D)",
        include_str!("../../cases/cone-drop.toml"),
    ),
    (
        "hydrostatic-3d",
        "water at rest in a box (3D), from the method.md §5 hydrostatic state",
        include_str!("../../cases/hydrostatic-3d.toml"),
    ),
    (
        "buoyancy",
        "a square box held half submerged in water at rest (Archimedes check of the body force)",
        include_str!("../../cases/buoyancy.toml"),
    ),
    (
        "poiseuille-newtonian",
        "start-up of Newtonian channel flow against the Morris et al. (1997) series",
        include_str!("../../cases/poiseuille-newtonian.toml"),
    ),
    (
        "poiseuille-powerlaw",
        "steady power-law channel flow (n = 0.5) against the slit-flow solution",
        include_str!("../../cases/poiseuille-powerlaw.toml"),
    ),
    (
        "poiseuille-bingham",
        "steady Bingham channel flow (y0/H = 0.25) against the slit-flow solution",
        include_str!("../../cases/poiseuille-bingham.toml"),
    ),
    (
        "poiseuille-hb",
        "steady Herschel–Bulkley channel flow (n = 0.5, y0/H = 0.25)",
        include_str!("../../cases/poiseuille-hb.toml"),
    ),
    (
        "dambreak-pseudoplastic",
        "method.md §10.1 power-law (N = 0.15) mud dam break",
        include_str!("../../cases/dambreak-pseudoplastic.toml"),
    ),
    (
        "dambreak-bingham",
        "method.md §10.1 Bingham (τ_y = 25 Pa) mud dam break, with the static slump profile",
        include_str!("../../cases/dambreak-bingham.toml"),
    ),
    (
        "dambreak-hb",
        "method.md §10.1 Herschel–Bulkley (τ_y = 3.5 Pa, N = 0.4) mud dam break",
        include_str!("../../cases/dambreak-hb.toml"),
    ),
];

/// The case `rheosph run` runs without a CASE argument.
pub const DEFAULT_CASE: &str = "wedge";

/// The TOML text of a built-in case.
pub fn get(name: &str) -> Option<&'static str> {
    CASES.iter().find(|c| c.0 == name).map(|c| c.2)
}

/// Names of the built-in cases.
pub fn names() -> Vec<&'static str> {
    CASES.iter().map(|c| c.0).collect()
}
