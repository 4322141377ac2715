//! Depth rendering of a generated 5-object scene at the simulated sensor's resolution (640×480,
//! DESIGN.md §8).

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_sim::scene::{GeneratorConfig, NoiseLevel, generate, render};

fn bench_render(c: &mut Criterion) {
    let config = GeneratorConfig {
        objects: (5, 5),
        ..GeneratorConfig::default()
    };
    let scene = generate(2024, &config).expect("the default config is valid");
    assert_eq!(scene.objects.len(), 5, "all five objects placed");
    let mut group = c.benchmark_group("render_640x480_5_objects");
    group.bench_function("exact", |b| {
        b.iter(|| render(&scene, NoiseLevel::None, 0).expect("valid scene"))
    });
    group.bench_function("normal_noise", |b| {
        b.iter(|| render(&scene, NoiseLevel::Normal, 1).expect("valid scene"))
    });
    group.bench_function("exact_and_back_project", |b| {
        b.iter(|| {
            render(&scene, NoiseLevel::None, 0)
                .expect("valid scene")
                .back_project()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
