//! The network stages at N = 1024 (SPEC step 3): the Rust neighborhood indexing (ball queries
//! and 3-NN of models/NETWORK_CONTRACT.md) and tract inference of the committed UNTRAINED
//! fixture model (46 k parameters; it measures the runtime, not the shipped network):
//! `cargo bench -p grasp-core --bench network -- --warm-up-time 1 --measurement-time 3`.
//!
//! The input is the committed golden sample: 1024 FPS points of a rendered training scene.

use criterion::{Criterion, black_box};
use grasp_core::math::{Point, Vector};
use grasp_core::network::indexing::{self, IndexingConfig};
use grasp_core::network::npy;
use grasp_core::network::{NetworkInput, NetworkModel};

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/net")
        .join(name)
}

fn floats(name: &str) -> Vec<f32> {
    npy::decode::<f32>(&std::fs::read(fixture(name)).unwrap())
        .unwrap()
        .1
}

fn main() {
    let xyz = floats("in_xyz.npy");
    let normals = floats("in_normals.npy");
    let points: Vec<Point> = xyz
        .chunks(3)
        .map(|c| Point::new(c[0] as f64, c[1] as f64, c[2] as f64))
        .collect();
    let config = IndexingConfig::default();
    let mut c = Criterion::default().configure_from_args();
    c.bench_function("network_indexing_1024", |b| {
        b.iter(|| indexing::compute(black_box(&points), &config).unwrap())
    });
    let input = NetworkInput {
        indices: indexing::compute(&points, &config).unwrap(),
        normals: normals
            .chunks(3)
            .map(|c| Vector::new(c[0] as f64, c[1] as f64, c[2] as f64))
            .collect(),
        source: (0..points.len()).collect(),
        centroid: Point::origin(),
        points,
        xyz,
        normals_f32: normals,
    };
    let model = NetworkModel::from_path(&fixture("net_untrained.onnx")).unwrap();
    c.bench_function("tract_inference_1024_untrained_fixture", |b| {
        b.iter(|| model.run(black_box(&input)).unwrap())
    });
    c.final_summary();
}
