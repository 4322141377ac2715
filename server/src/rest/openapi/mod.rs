//! The REST contract, generated from the DTOs and handlers with the rules of [`constraints`];
//! `openapi.yaml` at the repository root is this document, kept equal by a golden test and
//! served from the same bytes.

mod constraints;

use grasp_api::rest as dto;
use utoipa::OpenApi;

use super::{handlers, handlers_register};

/// The committed contract, served at `/openapi.yaml`.
pub const OPENAPI_YAML: &str = include_str!("../../../../openapi.yaml");

#[derive(Debug, OpenApi)]
#[openapi(
    info(
        title = "graspd",
        description = "Grasp planning: ranked 6-DoF parallel-jaw grasps for a point cloud, and their evaluation against known shapes. Units: meters, radians, seconds; poses are 16 row-major numbers, quaternions (w, x, y, z).",
        license(name = "Apache-2.0")
    ),
    paths(
        handlers::plan,
        handlers::evaluate,
        handlers_register::register,
        handlers::healthz,
        handlers::readyz,
        handlers::metrics,
        handlers::openapi
    ),
    components(schemas(dto::ErrorBody, dto::ErrorDetail)),
    modifiers(&BearerScheme)
)]
pub struct ApiDoc;

/// The `bearer` security scheme the working routes name: required only when the server is
/// started with a token (`--auth-token-file`), hence each route's alternative of none.
#[derive(Debug)]
struct BearerScheme;

impl utoipa::Modify for BearerScheme {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
        let scheme = HttpBuilder::new()
            .scheme(HttpAuthScheme::Bearer)
            .description(Some(
                "`Authorization: Bearer <token>` when graspd runs with --auth-token-file or GRASPD_AUTH_TOKEN",
            ))
            .build();
        openapi
            .components
            .get_or_insert_with(Default::default)
            .add_security_scheme("bearer", SecurityScheme::Http(scheme));
    }
}

/// The contract as YAML.
pub fn generate() -> String {
    // Through YAML values, whose mappings keep utoipa's key order.
    let mut doc = serde_norway::to_value(ApiDoc::openapi())
        .expect("a generated OpenAPI document always serializes");
    constraints::add(&mut doc);
    serde_norway::to_string(&doc).expect("YAML values always serialize")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regenerate with `GRASPD_BLESS_OPENAPI=1 cargo test -p grasp-server openapi`.
    #[test]
    fn committed_openapi_yaml_is_the_generated_one() {
        let generated = generate();
        if std::env::var_os("GRASPD_BLESS_OPENAPI").is_some() {
            let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../openapi.yaml");
            std::fs::write(path, &generated).unwrap();
            return;
        }
        assert!(
            generated == OPENAPI_YAML,
            "openapi.yaml is stale: rerun with GRASPD_BLESS_OPENAPI=1 and commit it"
        );
    }
}
