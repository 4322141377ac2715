//! Preprocessing stages on synthetic tabletop clouds (DESIGN.md §4, stages 2–7):
//! `cargo bench -p grasp-core --bench preprocess -- --warm-up-time 1 --measurement-time 3`.
//!
//! With `GRASPD_BENCH_CPU=1` the benchmark measures the thread's on-CPU time (Linux
//! `/proc/thread-self/schedstat`) instead of wall time, which stays meaningful on a machine
//! shared with other jobs (time spent waiting for a core is not counted; cache contention is).

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{BenchmarkId, Criterion, black_box};
use grasp_core::cloud::PointCloud;
use grasp_core::cloud::fps::farthest_point_sampling;
use grasp_core::cloud::normals::estimate_normals_at;
use grasp_core::cloud::plane::{RansacConfig, fit_table_plane};
use grasp_core::cloud::voxel::voxel_downsample;
use grasp_core::math::{Point, Real, Vector};
use grasp_core::rng::SplitMix64;

/// A camera-frame tabletop: the camera at the origin looking down +z at a 0.8 × 0.6 m table
/// 0.75 m away (65 % of the points) with spheres and boxes standing on it (35 %), σ = 1.5 mm
/// depth noise (the normal-light σ of DESIGN.md §8).
fn tabletop(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = SplitMix64::new(seed);
    let table_z = 0.75;
    let spheres = [(-0.2, -0.1, 0.04), (0.1, 0.12, 0.06), (0.25, -0.15, 0.03)];
    let boxes = [
        (-0.05, -0.05, 0.05, 0.03, 0.08),
        (0.3, 0.1, 0.04, 0.06, 0.12),
    ];
    (0..n)
        .map(|i| {
            let p = match i % 20 {
                0..13 => Point::new(rng.range(-0.4, 0.4), rng.range(-0.3, 0.3), table_z),
                13..17 => {
                    let (x, y, r) = spheres[i % spheres.len()];
                    let mut d = rng.unit_vector();
                    // The camera sees the upper (−z) half.
                    d.z = -d.z.abs();
                    Point::new(x, y, table_z - r) + d * r
                }
                _ => {
                    let (x, y, hx, hy, h) = boxes[i % boxes.len()];
                    Point::new(x + rng.range(-hx, hx), y + rng.range(-hy, hy), table_z - h)
                }
            };
            p + Vector::z() * (0.0015 * rng.normal())
        })
        .collect()
}

fn fps<M: Measurement>(c: &mut Criterion<M>) {
    let mut group = c.benchmark_group("fps");
    group.sample_size(10);
    let large = tabletop(300_000, 1);
    group.bench_function("300k/1", |b| {
        b.iter(|| farthest_point_sampling(black_box(&large), 1, 0).unwrap())
    });
    group.bench_function("300k/1024", |b| {
        b.iter(|| farthest_point_sampling(black_box(&large), 1024, 0).unwrap())
    });
    let small = tabletop(20_000, 2);
    for n in [512, 720, 1024] {
        group.bench_with_input(BenchmarkId::new("20k", n), &n, |b, &n| {
            b.iter(|| farthest_point_sampling(black_box(&small), n, 0).unwrap())
        });
    }
    group.finish();
}

fn voxel<M: Measurement>(c: &mut Criterion<M>) {
    let mut group = c.benchmark_group("voxel");
    group.sample_size(10);
    let cloud = PointCloud::new(tabletop(300_000, 3)).unwrap();
    let voxel: Real = 0.003;
    group.bench_function("300k/3mm", |b| {
        b.iter(|| voxel_downsample(black_box(&cloud), voxel).unwrap())
    });
    group.finish();
}

fn ransac<M: Measurement>(c: &mut Criterion<M>) {
    let mut group = c.benchmark_group("ransac");
    group.sample_size(10);
    let points = tabletop(300_000, 4);
    let config = RansacConfig::default();
    group.bench_function("300k", |b| {
        b.iter(|| {
            let mut rng = SplitMix64::new(7);
            fit_table_plane(black_box(&points), &config, &Point::origin(), &mut rng)
                .unwrap()
                .expect("the table")
        })
    });
    group.finish();
}

fn normals<M: Measurement>(c: &mut Criterion<M>) {
    let mut group = c.benchmark_group("normals");
    group.sample_size(20);
    let cloud = tabletop(30_000, 5);
    let picks = farthest_point_sampling(&cloud, 1024, 0).unwrap();
    let queries: Vec<Point> = picks.iter().map(|&i| cloud[i]).collect();
    group.bench_function("k16/1024_of_30k", |b| {
        b.iter(|| estimate_normals_at(black_box(&cloud), &queries, 16, &Point::origin()).unwrap())
    });
    group.finish();
}

/// Nanoseconds this thread has run on a CPU.
fn thread_cpu_ns() -> u64 {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat")
        .expect("GRASPD_BENCH_CPU needs Linux /proc/thread-self/schedstat");
    stat.split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .expect("schedstat starts with the on-CPU time in ns")
}

/// On-CPU time in nanoseconds, displayed like wall time.
struct OnCpu(WallTime);

impl Measurement for OnCpu {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        self.0.formatter()
    }
}

fn run<M: Measurement>(mut c: Criterion<M>) {
    fps(&mut c);
    voxel(&mut c);
    ransac(&mut c);
    normals(&mut c);
    c.final_summary();
}

fn main() {
    if std::env::var_os("GRASPD_BENCH_CPU").is_some_and(|v| v == "1") {
        run(Criterion::default()
            .with_measurement(OnCpu(WallTime))
            .configure_from_args());
    } else {
        run(Criterion::default().configure_from_args());
    }
}
