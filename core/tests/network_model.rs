//! The network runtime against its golden fixture: tract on the committed input must reproduce
//! the onnxruntime outputs stored by tools/net_fixture/make_untrained_model.py to 1e-4.
//!
//! The fixture model is a small UNTRAINED network (random weights): it checks the runtime and
//! the contract's tensor plumbing, not grasp quality.

use std::path::PathBuf;

use grasp_core::math::{Point, Vector};
use grasp_core::network::indexing::{self, IndexingConfig, NetworkIndices};
use grasp_core::network::model::SUPPORTED_POINTS;
use grasp_core::network::npy;
use grasp_core::network::{NetworkInput, NetworkModel};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/net")
        .join(name)
}

fn f32s(name: &str) -> (Vec<usize>, Vec<f32>) {
    npy::decode::<f32>(&std::fs::read(fixture(name)).unwrap()).unwrap()
}

fn u32s(name: &str) -> Vec<u32> {
    let (_, v) = npy::decode::<i32>(&std::fs::read(fixture(name)).unwrap()).unwrap();
    v.into_iter().map(|i| u32::try_from(i).unwrap()).collect()
}

/// The committed input sample (a Rust-generated training sample, N = 1024).
fn golden_input() -> NetworkInput {
    let (shape, xyz) = f32s("in_xyz.npy");
    let n = shape[1];
    let (_, normals) = f32s("in_normals.npy");
    let (s1, s2) = indexing::level_sizes(n);
    let indices = NetworkIndices {
        n,
        s1,
        s2,
        k1: 16,
        k2: 16,
        sa1_idx: u32s("in_sa1_idx.npy"),
        sa2_idx: u32s("in_sa2_idx.npy"),
        fp2_idx: u32s("in_fp2_idx.npy"),
        fp2_w: f32s("in_fp2_w.npy").1,
        fp1_idx: u32s("in_fp1_idx.npy"),
        fp1_w: f32s("in_fp1_w.npy").1,
    };
    let points: Vec<Point> = xyz
        .chunks(3)
        .map(|c| Point::new(c[0] as f64, c[1] as f64, c[2] as f64))
        .collect();
    NetworkInput {
        normals: normals
            .chunks(3)
            .map(|c| Vector::new(c[0] as f64, c[1] as f64, c[2] as f64))
            .collect(),
        source: (0..n).collect(),
        centroid: Point::origin(),
        points,
        xyz,
        normals_f32: normals,
        indices,
    }
}

fn model() -> NetworkModel {
    NetworkModel::from_path(&fixture("net_untrained.onnx")).unwrap()
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn tract_reproduces_onnxruntime_on_the_golden_input() {
    let model = model();
    let out = model.run(&golden_input()).unwrap();
    for (name, got) in [
        ("out_score.npy", &out.score),
        ("out_base_offset.npy", &out.base_offset),
        ("out_quat.npy", &out.quat),
        ("out_width.npy", &out.width),
    ] {
        let (_, want) = f32s(name);
        let d = max_abs_diff(got, &want);
        assert!(d <= 1e-4, "{name}: max |tract − onnxruntime| = {d}");
    }
    // An untrained model's scores still vary per point: the comparison is not of constants.
    let (lo, hi) = out
        .score
        .iter()
        .fold((1.0f32, 0.0f32), |(lo, hi), s| (lo.min(*s), hi.max(*s)));
    assert!(hi - lo > 1e-3, "scores span only [{lo}, {hi}]");
}

#[test]
fn metadata_and_parameter_count_come_from_the_file() {
    let meta = model().meta().clone();
    assert_eq!(meta.name, "grasp-net-untrained-fixture");
    assert_eq!(meta.version, "0-untrained");
    // The exporter's own count (torch parameters), recorded in the file's metadata.
    assert_eq!(meta.params, 46_313);
}

#[test]
fn every_supported_size_runs_on_rust_indices() {
    // The first k FPS points are FPS-k (contract), so prefixes of the golden cloud are valid
    // inputs of the smaller sizes; their indices come from the Rust indexing.
    let golden = golden_input();
    let model = model();
    for n in SUPPORTED_POINTS {
        let points = golden.points[..n].to_vec();
        let indices = indexing::compute(&points, &IndexingConfig::default()).unwrap();
        let input = NetworkInput {
            xyz: golden.xyz[..3 * n].to_vec(),
            normals_f32: golden.normals_f32[..3 * n].to_vec(),
            normals: golden.normals[..n].to_vec(),
            source: (0..n).collect(),
            centroid: Point::origin(),
            points,
            indices,
        };
        let out = model.run(&input).unwrap();
        assert_eq!(out.score.len(), n);
        assert_eq!(out.quat.len(), 4 * n);
        assert!(out.width.iter().all(|w| *w > 0.0 && *w <= 0.085));
        for q in out.quat.chunks(4) {
            let norm = q.iter().map(|v| v * v).sum::<f32>().sqrt();
            assert!((norm - 1.0).abs() < 1e-4);
        }
        if n == 1024 {
            // Re-indexing the stored (centered, f32-rounded) points reproduces the generator's
            // indices up to neighbors within rounding of the ball radius.
            let (a, b) = (&input.indices, &golden.indices);
            for (name, x, y) in [
                ("sa1", &a.sa1_idx, &b.sa1_idx),
                ("sa2", &a.sa2_idx, &b.sa2_idx),
                ("fp2", &a.fp2_idx, &b.fp2_idx),
                ("fp1", &a.fp1_idx, &b.fp1_idx),
            ] {
                let same = x.iter().zip(y.iter()).filter(|(p, q)| p == q).count();
                assert!(
                    same * 1000 >= x.len() * 999,
                    "{name}: {same} of {}",
                    x.len()
                );
            }
        }
    }
}

#[test]
fn a_corrupt_or_missing_model_is_a_clear_error() {
    let bytes = std::fs::read(fixture("net_untrained.onnx")).unwrap();
    let e = NetworkModel::from_bytes(&bytes[..bytes.len() / 2]).unwrap_err();
    assert!(e.to_string().starts_with("network model:"), "{e}");
    let e = NetworkModel::from_bytes(b"definitely not onnx").unwrap_err();
    assert!(e.to_string().contains("network model"), "{e}");
    let e = NetworkModel::from_path(&fixture("no_such_model.onnx")).unwrap_err();
    assert!(e.to_string().contains("no_such_model.onnx"), "{e}");
    assert_eq!(e.kind(), grasp_core::ErrorKind::Internal);
}

#[test]
fn the_wrong_point_count_is_an_invalid_argument() {
    let golden = golden_input();
    let n = 600;
    let points = golden.points[..n].to_vec();
    let input = NetworkInput {
        xyz: golden.xyz[..3 * n].to_vec(),
        normals_f32: golden.normals_f32[..3 * n].to_vec(),
        normals: golden.normals[..n].to_vec(),
        source: (0..n).collect(),
        centroid: Point::origin(),
        indices: indexing::compute(&points, &IndexingConfig::default()).unwrap(),
        points,
    };
    let e = model().run(&input).unwrap_err();
    assert_eq!(e.kind(), grasp_core::ErrorKind::InvalidArgument);
}

#[test]
fn the_pipeline_plans_with_the_network_through_the_same_filter_and_nms() {
    use grasp_core::cloud::io::CloudInput;
    use grasp_core::pipeline::{Limits, Pipeline, PlanRequest, PlannerKind};
    use std::sync::Arc;

    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
    let ply = std::fs::read(format!("{root}/scene.ply")).unwrap();
    let pipeline = Pipeline::new(Limits::default()).with_network(Arc::new(model()));
    let mut request = PlanRequest::new(CloudInput::Ply(ply));
    request.planner = PlannerKind::Network;
    let r = pipeline.plan(&request).unwrap();
    assert_eq!(r.model.name, "grasp-net-untrained-fixture");
    assert!(!r.model.fallback && r.model.params == 46_313);
    let stages: Vec<&str> = r.timings.iter().map(|t| t.0).collect();
    for stage in [
        "sample",
        "network_indexing",
        "inference",
        "candidates",
        "scene_filter",
    ] {
        assert!(stages.contains(&stage), "{stages:?}");
    }
    // Every decoded candidate is accounted for: returned or rejected with a reason.
    assert_eq!(r.candidates, r.grasps.len() + r.rejected.total());
    // The geometric planner is still there on request, and reports itself.
    request.planner = PlannerKind::Geometric;
    let g = pipeline.plan(&request).unwrap();
    assert_eq!(
        (g.model.name.as_str(), g.model.fallback),
        ("geometric-gpd", false)
    );
    // A network-less pipeline falls back, as before.
    request.planner = PlannerKind::Network;
    let f = Pipeline::new(Limits::default()).plan(&request).unwrap();
    assert!(f.model.fallback);
}
