//! The learned network, run by tract-onnx (DESIGN.md §5; models/NETWORK_CONTRACT.md).
//!
//! The ONNX file is parsed once, and an optimized plan is built for each supported N with every
//! input shape fixed (DESIGN.md §5: fixed shapes run 3–70 % faster than symbolic ones, and
//! the optimization is paid once at load, before the server reports ready). A plan is an `Arc`
//! of an immutable runnable model: `Send + Sync`, shared by every worker; each call runs in its
//! own fresh state.

use std::sync::Arc;

use tract_onnx::pb;
use tract_onnx::prelude::{
    DatumType, Framework, InferenceFact, InferenceModelExt, IntoRunnable, TValue, Tensor,
    TypedRunnableModel, tvec,
};

use crate::error::{Error, Result};
use crate::network::indexing::level_sizes;
use crate::network::input::NetworkInput;

/// The contract's input names, in the graph's input order.
pub const INPUT_NAMES: [&str; 8] = [
    "xyz", "normals", "sa1_idx", "sa2_idx", "fp2_idx", "fp2_w", "fp1_idx", "fp1_w",
];
/// The contract's output names, in the graph's output order.
pub const OUTPUT_NAMES: [&str; 4] = ["score", "base_offset", "quat", "width"];
/// Point counts a plan is built for (paper Fig. 8; the request's `num_points`).
pub const SUPPORTED_POINTS: [usize; 3] = [512, 720, 1024];

/// Identity of a loaded model, from the ONNX metadata (`name`, `version` props; the file's
/// `producer_name` and IR version when absent) and its initializers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelMeta {
    pub name: String,
    pub version: String,
    /// Learned parameters: elements of the floating-point initializers.
    pub params: u64,
}

/// The four per-point outputs, row-major ([N], [N, 3], [N, 4], [N]).
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkOutput {
    pub score: Vec<f32>,
    pub base_offset: Vec<f32>,
    pub quat: Vec<f32>,
    pub width: Vec<f32>,
}

/// A loaded network with one optimized plan per supported N.
#[derive(Clone)]
pub struct NetworkModel {
    meta: ModelMeta,
    plans: Vec<(usize, Arc<TypedRunnableModel>)>,
}

impl std::fmt::Debug for NetworkModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NetworkModel")
            .field("meta", &self.meta)
            .field(
                "points",
                &self.plans.iter().map(|p| p.0).collect::<Vec<_>>(),
            )
            .finish()
    }
}

fn model_error(reason: impl std::fmt::Display) -> Error {
    Error::Model {
        reason: reason.to_string(),
    }
}

/// Upper bound of an accepted model file: a 2 M-parameter f32 network is 8 MB; 256 MB leaves
/// room for any network this service could run in its latency budget.
pub const MAX_MODEL_BYTES: usize = 256 << 20;

impl NetworkModel {
    /// Loads an ONNX model from a file (see [`NetworkModel::from_bytes`]).
    pub fn from_path(path: &std::path::Path) -> Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| model_error(format!("cannot read {}: {e}", path.display())))?;
        Self::from_bytes(&bytes).map_err(|e| match e {
            Error::Model { reason } => model_error(format!("{}: {reason}", path.display())),
            other => other,
        })
    }

    /// Parses and checks the model (input and output names of the contract) and builds a plan
    /// for each of [`SUPPORTED_POINTS`]. A corrupt or non-conforming file is an
    /// [`Error::Model`] naming what is wrong.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        if bytes.len() > MAX_MODEL_BYTES {
            return Err(Error::TooLarge {
                what: "the network model",
                size: bytes.len(),
                limit: MAX_MODEL_BYTES,
            });
        }
        let onnx = tract_onnx::onnx().with_ignore_value_info(true);
        let proto = onnx
            .proto_model_for_read(&mut &bytes[..])
            .map_err(|e| model_error(format!("not a readable ONNX file: {e}")))?;
        let meta = meta_of(&proto)?;
        let model = onnx
            .model_for_proto_model(&proto)
            .map_err(|e| model_error(format!("unsupported ONNX graph: {e:#}")))?;
        let mut plans = Vec::with_capacity(SUPPORTED_POINTS.len());
        for n in SUPPORTED_POINTS {
            let (s1, s2) = level_sizes(n);
            let graph = proto.graph.as_ref().map(|g| &g.input);
            let k1 = input_dim(graph, "sa1_idx", 2)?;
            let k2 = input_dim(graph, "sa2_idx", 2)?;
            let shapes: [(DatumType, Vec<usize>); 8] = [
                (DatumType::F32, vec![1, n, 3]),
                (DatumType::F32, vec![1, n, 3]),
                (DatumType::I64, vec![1, s1, k1]),
                (DatumType::I64, vec![1, s2, k2]),
                (DatumType::I64, vec![1, s1, 3]),
                (DatumType::F32, vec![1, s1, 3]),
                (DatumType::I64, vec![1, n, 3]),
                (DatumType::F32, vec![1, n, 3]),
            ];
            let mut m = model.clone();
            for (i, (dt, shape)) in shapes.iter().enumerate() {
                m = m
                    .with_input_fact(i, InferenceFact::dt_shape(*dt, shape.as_slice()))
                    .map_err(|e| model_error(format!("input {}: {e}", INPUT_NAMES[i])))?;
            }
            let plan = m
                .into_optimized()
                .and_then(|t| t.into_runnable())
                .map_err(|e| model_error(format!("cannot build the plan for N = {n}: {e:#}")))?;
            plans.push((n, plan));
        }
        Ok(Self { meta, plans })
    }

    pub fn meta(&self) -> &ModelMeta {
        &self.meta
    }

    pub fn supports(&self, n: usize) -> bool {
        self.plans.iter().any(|p| p.0 == n)
    }

    /// Runs the network on one input (B = 1).
    pub fn run(&self, input: &NetworkInput) -> Result<NetworkOutput> {
        let ix = &input.indices;
        let n = ix.n;
        let plan = self
            .plans
            .iter()
            .find(|p| p.0 == n)
            .map(|p| &p.1)
            .ok_or_else(|| {
                Error::invalid(
                    "num_points",
                    format!("the network runs on {SUPPORTED_POINTS:?} points, got {n}"),
                )
            })?;
        let f = |shape: &[usize], data: &[f32]| Tensor::from_shape(shape, data);
        let i = |shape: &[usize], data: &[u32]| {
            let wide: Vec<i64> = data.iter().map(|&v| v as i64).collect();
            Tensor::from_shape(shape, &wide)
        };
        let tensors = [
            f(&[1, n, 3], &input.xyz),
            f(&[1, n, 3], &input.normals_f32),
            i(&[1, ix.s1, ix.k1], &ix.sa1_idx),
            i(&[1, ix.s2, ix.k2], &ix.sa2_idx),
            i(&[1, ix.s1, 3], &ix.fp2_idx),
            f(&[1, ix.s1, 3], &ix.fp2_w),
            i(&[1, n, 3], &ix.fp1_idx),
            f(&[1, n, 3], &ix.fp1_w),
        ];
        let mut inputs = tvec![];
        for t in tensors {
            inputs.push(TValue::from(t.map_err(|e| Error::Internal(e.to_string()))?));
        }
        let outputs = plan
            .run(inputs)
            .map_err(|e| model_error(format!("inference failed: {e:#}")))?;
        if outputs.len() != OUTPUT_NAMES.len() {
            return Err(model_error(format!(
                "expected {} outputs, the graph gave {}",
                OUTPUT_NAMES.len(),
                outputs.len()
            )));
        }
        let take = |k: usize, per_point: usize| -> Result<Vec<f32>> {
            let view = outputs[k]
                .to_plain_array_view::<f32>()
                .map_err(|e| model_error(format!("output {}: {e}", OUTPUT_NAMES[k])))?;
            if view.len() != n * per_point {
                return Err(model_error(format!(
                    "output {} has {} values, expected {}",
                    OUTPUT_NAMES[k],
                    view.len(),
                    n * per_point
                )));
            }
            // Logical (C) order whatever the tensor's layout.
            Ok(view.iter().copied().collect())
        };
        Ok(NetworkOutput {
            score: take(0, 1)?,
            base_offset: take(1, 3)?,
            quat: take(2, 4)?,
            width: take(3, 1)?,
        })
    }
}

/// Name, version and parameter count, after checking the contract's input and output names.
fn meta_of(proto: &pb::ModelProto) -> Result<ModelMeta> {
    let graph = proto
        .graph
        .as_ref()
        .ok_or_else(|| model_error("the ONNX file has no graph"))?;
    let initializers: std::collections::HashSet<&str> =
        graph.initializer.iter().map(|t| t.name.as_str()).collect();
    let inputs: Vec<&str> = graph
        .input
        .iter()
        .map(|v| v.name.as_str())
        .filter(|name| !initializers.contains(name))
        .collect();
    let outputs: Vec<&str> = graph.output.iter().map(|v| v.name.as_str()).collect();
    if inputs != INPUT_NAMES || outputs != OUTPUT_NAMES {
        return Err(model_error(format!(
            "the graph's inputs {inputs:?} and outputs {outputs:?} are not the contract's \
             {INPUT_NAMES:?} and {OUTPUT_NAMES:?} (models/NETWORK_CONTRACT.md)"
        )));
    }
    let prop = |key: &str| {
        proto
            .metadata_props
            .iter()
            .find(|p| p.key == key)
            .map(|p| p.value.clone())
    };
    // ONNX TensorProto.DataType: FLOAT = 1, FLOAT16 = 10, DOUBLE = 11, BFLOAT16 = 16.
    let params = graph
        .initializer
        .iter()
        .filter(|t| matches!(t.data_type, 1 | 10 | 11 | 16))
        .map(|t| t.dims.iter().map(|&d| d.max(0) as u64).product::<u64>())
        .sum();
    Ok(ModelMeta {
        name: prop("name").unwrap_or_else(|| proto.producer_name.clone()),
        version: prop("version").unwrap_or_else(|| format!("ir{}", proto.ir_version)),
        params,
    })
}

/// A fixed dimension of a graph input (K of the ball queries is part of the architecture).
fn input_dim(inputs: Option<&Vec<pb::ValueInfoProto>>, name: &str, axis: usize) -> Result<usize> {
    use pb::tensor_shape_proto::dimension::Value;
    use pb::type_proto::Value as TypeValue;
    let dim = inputs
        .and_then(|list| list.iter().find(|v| v.name == name))
        .and_then(|v| v.r#type.as_ref())
        .and_then(|t| match &t.value {
            Some(TypeValue::TensorType(tt)) => tt.shape.as_ref(),
            _ => None,
        })
        .and_then(|s| s.dim.get(axis))
        .and_then(|d| match d.value {
            Some(Value::DimValue(v)) if v > 0 => Some(v as usize),
            _ => None,
        });
    dim.ok_or_else(|| {
        model_error(format!(
            "input `{name}` must declare a fixed size on axis {axis} (the neighbor count)"
        ))
    })
}
