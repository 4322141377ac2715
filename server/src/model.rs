//! Which network `graspd` serves, decided once at startup before readiness turns green.
//!
//! - `--model PATH` (or `GRASPD_MODEL`): that ONNX file.
//! - otherwise the model embedded in the binary, [`EMBEDDED_MODEL`].
//!
//! A model that is configured (or embedded) but missing or corrupt stops `graspd` from starting
//! with the loader's message, unless `--allow-geometric-fallback` is set: then the network
//! planner answers with the geometric planner and reports `model.fallback = true`.
//!
//! The embedded model is `models/grasp_net.onnx` (see `models/MODEL_CARD.md`): replacing that
//! file (and its golden fixture, `core/tests/network_model.rs`) ships a new network.

use std::sync::Arc;

use anyhow::Context;
use grasp_core::network::NetworkModel;

use crate::config::Config;

/// The ONNX bytes of the default network, built into the binary (1.5 MB): the README's main
/// command needs no model file next to the binary. `None` would serve the geometric planner.
pub const EMBEDDED_MODEL: Option<&[u8]> = Some(include_bytes!("../../models/grasp_net.onnx"));

/// Loads the configured network: `Ok(None)` means "serve without a network" (none configured
/// or embedded, or loading failed and the fallback is allowed); `Err` means refuse to start.
pub fn load(config: &Config) -> anyhow::Result<Option<Arc<NetworkModel>>> {
    load_from(config, EMBEDDED_MODEL)
}

fn load_from(
    config: &Config,
    embedded: Option<&[u8]>,
) -> anyhow::Result<Option<Arc<NetworkModel>>> {
    let start = std::time::Instant::now();
    let (source, loaded) = match (&config.model, embedded) {
        (Some(path), _) => (path.display().to_string(), NetworkModel::from_path(path)),
        (None, Some(bytes)) => (
            "the embedded model".to_owned(),
            NetworkModel::from_bytes(bytes),
        ),
        (None, None) => {
            tracing::info!(
                "no network model configured or embedded: `planner: network` uses the \
                 geometric planner (model.fallback = true)"
            );
            return Ok(None);
        }
    };
    match loaded {
        Ok(model) => {
            let meta = model.meta();
            tracing::info!(source, name = %meta.name, version = %meta.version,
                params = meta.params, load_ms = start.elapsed().as_secs_f64() * 1e3,
                "network model loaded");
            Ok(Some(Arc::new(model)))
        }
        Err(e) if config.allow_geometric_fallback => {
            tracing::warn!(source, error = %e,
                "network model unusable; serving the geometric planner (--allow-geometric-fallback)");
            Ok(None)
        }
        Err(e) => Err(e).with_context(|| {
            format!(
                "graspd cannot start: the network model ({source}) did not load; fix or replace \
                 it, or pass --allow-geometric-fallback to serve the geometric planner"
            )
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture() -> std::path::PathBuf {
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../core/tests/fixtures/net/net_untrained.onnx")
    }

    fn config(model: Option<std::path::PathBuf>, fallback: bool) -> Config {
        Config {
            model,
            allow_geometric_fallback: fallback,
            ..Config::local()
        }
    }

    #[test]
    fn nothing_configured_serves_without_a_network() {
        assert!(load_from(&config(None, false), None).unwrap().is_none());
    }

    #[test]
    fn the_embedded_model_is_the_shipped_trained_network() {
        let model = load_from(&config(None, false), EMBEDDED_MODEL)
            .unwrap()
            .expect("a model is embedded");
        // Never the untrained test fixture; every plan size the API accepts is built.
        assert_eq!(model.meta().name, "graspd-contact-graspnet");
        assert!(model.meta().params > 100_000, "{}", model.meta().params);
        for n in [512, 720, 1024] {
            assert!(model.supports(n), "N = {n}");
        }
    }

    #[test]
    fn a_missing_or_corrupt_model_refuses_to_start_unless_fallback_is_allowed() {
        let missing = config(Some("/nonexistent/grasp_net.onnx".into()), false);
        let e = format!("{:#}", load_from(&missing, None).unwrap_err());
        assert!(
            e.contains("cannot start") && e.contains("/nonexistent/grasp_net.onnx"),
            "{e}"
        );
        assert!(e.contains("--allow-geometric-fallback"), "{e}");
        let corrupt = load_from(&config(None, false), Some(b"not an onnx file".as_slice()));
        let e = format!("{:#}", corrupt.unwrap_err());
        assert!(
            e.contains("embedded model") && e.contains("network model:"),
            "{e}"
        );
        let allowed = config(Some("/nonexistent/grasp_net.onnx".into()), true);
        assert!(load_from(&allowed, None).unwrap().is_none());
    }

    #[test]
    fn a_good_model_loads_from_a_path() {
        let model = load_from(&config(Some(fixture()), false), None)
            .unwrap()
            .unwrap();
        assert_eq!(model.meta().name, "grasp-net-untrained-fixture");
    }
}
