//! The gRPC messages of Plan, Evaluate and Register: protobuf decoding, the conversion to the
//! core's requests, their validation and the cloud decoding, as the server runs them.
#![no_main]

use grasp_api::pb;
use grasp_core::cloud::io::DecodeLimits;
use grasp_core::eval::{EvalLimits, EvaluateRequest};
use grasp_core::pipeline::{Limits, PlanRequest};
use grasp_core::registration::RegisterRequest;
use libfuzzer_sys::fuzz_target;
use prost::Message;

fuzz_target!(|data: &[u8]| {
    let Some((which, message)) = data.split_first() else {
        return;
    };
    match which % 3 {
        0 => {
            if let Ok(wire) = pb::PlanRequest::decode(message)
                && let Ok(request) = PlanRequest::try_from(wire)
                && request.validate(&Limits::default()).is_ok()
            {
                let _ = request.cloud.decode(&DecodeLimits::default());
            }
        }
        1 => {
            if let Ok(wire) = pb::EvaluateRequest::decode(message)
                && let Ok(request) = EvaluateRequest::try_from(wire)
            {
                let _ = request.validate(&EvalLimits::default());
            }
        }
        _ => {
            if let Ok(wire) = pb::RegisterRequest::decode(message) {
                let _ = RegisterRequest::try_from(wire);
            }
        }
    }
});
