//! The REST bodies of /plan, /evaluate and /register: JSON parsing, the conversion to the core's
//! requests, their validation and the cloud decoding, as the server runs them.
#![no_main]

use grasp_api::rest as dto;
use grasp_core::cloud::io::DecodeLimits;
use grasp_core::eval::{EvalLimits, EvaluateRequest};
use grasp_core::pipeline::{Limits, PlanRequest};
use grasp_core::registration::RegisterRequest;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((which, body)) = data.split_first() else {
        return;
    };
    match which % 3 {
        0 => {
            if let Ok(rest) = serde_json::from_slice::<dto::PlanRequest>(body)
                && let Ok(request) = PlanRequest::try_from(rest)
                && request.validate(&Limits::default()).is_ok()
            {
                let _ = request.cloud.decode(&DecodeLimits::default());
            }
        }
        1 => {
            if let Ok(rest) = serde_json::from_slice::<dto::EvaluateRequest>(body)
                && let Ok(request) = EvaluateRequest::try_from(rest)
            {
                let _ = request.validate(&EvalLimits::default());
            }
        }
        _ => {
            if let Ok(rest) = serde_json::from_slice::<dto::RegisterRequest>(body) {
                let _ = RegisterRequest::try_from(rest);
            }
        }
    }
});
