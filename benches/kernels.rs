//! Criterion benchmarks of the hot kernels: one force evaluation (images, neighbour set and
//! the fused pass) of the 51 k dam break with each implementation of the fused pass, on one
//! thread, and the kernel functions alone. `cargo bench` runs them; figures in
//! `target/criterion`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rheosph::bench::dambreak_case;
use rheosph::kernel::{Gaussian, Kernel, WendlandC2};
use rheosph::physics::lanes::{F64s, LANES};
use rheosph::sim::{FusedImpl, Simulation};
use rheosph::space::D2;
use std::hint::black_box;

fn evaluation(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (label, wendland) in [("wendland-1.41", true), ("gaussian-1.3", false)] {
        let case = dambreak_case(51_200.0, wendland).unwrap();
        let mut sim = <Simulation>::new(&case);
        pool.install(|| {
            for _ in 0..5 {
                sim.step(f64::INFINITY).unwrap();
            }
        });
        let mut g = c.benchmark_group(format!("evaluation-51k-{label}"));
        g.throughput(Throughput::Elements(sim.fluid.len() as u64));
        g.sample_size(20);
        for (name, imp) in [
            ("scalar", FusedImpl::Scalar),
            ("symmetric-lanes-baseline", FusedImpl::Baseline),
            ("symmetric-lanes-auto", FusedImpl::Auto),
        ] {
            sim.set_passes(imp);
            g.bench_function(name, |b| b.iter(|| pool.install(|| sim.evaluate())));
        }
        g.finish();
    }
}

fn kernels(c: &mut Criterion) {
    let h = 1e-3;
    let r2: Vec<f64> = (0..1024)
        .map(|i| (i as f64 / 1024.0 * 2.0 * h).powi(2))
        .collect();
    let mut g = c.benchmark_group("kernel-w-and-f-1024");
    g.throughput(Throughput::Elements(1024));
    let wk = WendlandC2::new::<D2>(h);
    let gk = Gaussian::new::<D2>(h / 1.5);
    g.bench_function("wendland-scalar", |b| {
        b.iter(|| r2.iter().map(|&x| wk.w_and_f(black_box(x)).1).sum::<f64>())
    });
    g.bench_function("wendland-lanes", |b| {
        b.iter(|| {
            r2.chunks_exact(LANES)
                .map(|x| {
                    wk.w_and_f_inside(black_box(F64s(x.try_into().unwrap())))
                        .1
                        .0[0]
                })
                .sum::<f64>()
        })
    });
    g.bench_function("gaussian-scalar", |b| {
        b.iter(|| r2.iter().map(|&x| gk.w_and_f(black_box(x)).1).sum::<f64>())
    });
    g.bench_function("gaussian-lanes", |b| {
        b.iter(|| {
            r2.chunks_exact(LANES)
                .map(|x| {
                    gk.w_and_f_inside(black_box(F64s(x.try_into().unwrap())))
                        .1
                        .0[0]
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, evaluation, kernels);
criterion_main!(benches);
