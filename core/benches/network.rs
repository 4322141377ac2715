//! The network stages at N = 1024 (DESIGN.md §5): the Rust neighborhood indexing (ball queries
//! and 3-NN of models/NETWORK_CONTRACT.md), tract inference of the committed UNTRAINED fixture
//! model (46 k parameters; the runtime alone) and of the shipped network
//! (`models/grasp_net.onnx`), plus any other export named by `GRASPD_BENCH_MODEL` (the width
//! comparison of models/MODEL_CARD.md):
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
    let shipped =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/grasp_net.onnx");
    let mut models = vec![
        (
            "untrained_fixture".to_owned(),
            fixture("net_untrained.onnx"),
        ),
        ("shipped".to_owned(), shipped),
    ];
    if let Some(path) = std::env::var_os("GRASPD_BENCH_MODEL") {
        let path = std::path::PathBuf::from(path);
        let stem = path
            .file_stem()
            .map_or("extra".into(), |s| s.to_string_lossy().into_owned());
        models.push((stem, path));
    }
    for (name, path) in models {
        let model =
            NetworkModel::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        c.bench_function(&format!("tract_inference_1024/{name}"), |b| {
            b.iter(|| model.run(black_box(&input)).unwrap())
        });
    }
    c.final_summary();
}
