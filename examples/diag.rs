use rheosph::case;
use rheosph::sim::Simulation;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let t_end: f64 = args[1].parse().unwrap();
    let sets: Vec<String> = args[2..].to_vec();
    let (c, _) = case::load(&args[0], &sets, None, Some(t_end)).unwrap();
    let mut sim = Simulation::new(&c);
    while sim.t < t_end {
        sim.step(t_end).unwrap();
    }
    let f = &sim.fluid;
    let mut idx: Vec<usize> = (0..f.len()).collect();
    idx.sort_by(|&a, &b| f.pos[b].x.total_cmp(&f.pos[a].x));
    for &i in idx.iter().take(12) {
        println!(
            "{:.4} {:.5}  u=({:.4},{:.4}) rho={:.2} nb={}",
            f.pos[i].x,
            f.pos[i].y,
            f.vel[i].x,
            f.vel[i].y,
            f.rho[i],
            sim.neighbours_of(f.pos[i])
        );
    }
}
