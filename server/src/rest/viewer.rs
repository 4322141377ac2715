//! `GET /viewer`: a browser page that draws a cloud, the grasps planned for it and the candidates
//! the filters rejected. Its files are compiled into the binary, so the page works without a
//! network or a build step; it talks to the server through the public `/plan`, `/register` and
//! `/evaluate` endpoints only.

use axum::Router;
use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::get;

/// One file the page loads: the path it is served at, its content type, its bytes.
#[derive(Debug, Clone, Copy)]
pub struct Asset {
    pub path: &'static str,
    pub content_type: &'static str,
    pub body: &'static [u8],
}

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const JSON: &str = "application/json";
const BINARY: &str = "application/octet-stream";

/// Every file of the viewer. The example clouds and the library object meshes are the repository's
/// own files, so the page shows exactly what the CLI and the tests use.
pub const ASSETS: [Asset; 12] = [
    Asset {
        path: "/viewer",
        content_type: HTML,
        body: include_bytes!("../../static/viewer/index.html"),
    },
    Asset {
        path: "/viewer/viewer.css",
        content_type: CSS,
        body: include_bytes!("../../static/viewer/viewer.css"),
    },
    Asset {
        path: "/viewer/app.js",
        content_type: JS,
        body: include_bytes!("../../static/viewer/app.js"),
    },
    Asset {
        path: "/viewer/panels.js",
        content_type: JS,
        body: include_bytes!("../../static/viewer/panels.js"),
    },
    Asset {
        path: "/viewer/render.js",
        content_type: JS,
        body: include_bytes!("../../static/viewer/render.js"),
    },
    Asset {
        path: "/viewer/clouds.js",
        content_type: JS,
        body: include_bytes!("../../static/viewer/clouds.js"),
    },
    Asset {
        path: "/viewer/scene.js",
        content_type: JS,
        body: include_bytes!("../../static/viewer/scene.js"),
    },
    Asset {
        path: "/viewer/examples/scene.ply",
        content_type: BINARY,
        body: include_bytes!("../../../examples/scene.ply"),
    },
    Asset {
        path: "/viewer/examples/door_handle.ply",
        content_type: BINARY,
        body: include_bytes!("../../../examples/functional/door_handle.ply"),
    },
    Asset {
        path: "/viewer/objects/door_lever.json",
        content_type: JSON,
        body: include_bytes!("../../../models/objects/door_lever.json"),
    },
    Asset {
        path: "/viewer/objects/drawer_pull.json",
        content_type: JSON,
        body: include_bytes!("../../../models/objects/drawer_pull.json"),
    },
    Asset {
        path: "/viewer/objects/kettle.json",
        content_type: JSON,
        body: include_bytes!("../../../models/objects/kettle.json"),
    },
];

/// The viewer's routes, merged into the REST router (they need no state).
pub fn routes<S: Clone + Send + Sync + 'static>() -> Router<S> {
    ASSETS.iter().fold(Router::new(), |router, asset| {
        let Asset {
            path,
            content_type,
            body,
        } = *asset;
        router.route(
            path,
            get(move || async move { ([(header::CONTENT_TYPE, content_type)], body).into_response() }),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `/viewer/...` path named in the page's own files is one the router serves, so a
    /// renamed file cannot leave the page with a dangling reference.
    #[test]
    fn every_path_the_page_names_is_served() {
        let served: Vec<&str> = ASSETS.iter().map(|a| a.path).collect();
        let texts = ASSETS
            .iter()
            .filter(|a| a.content_type == HTML || a.content_type == JS)
            .map(|a| (a.path, std::str::from_utf8(a.body).unwrap()));
        let mut named = 0;
        for (file, text) in texts {
            for (start, _) in text.match_indices("/viewer/") {
                let rest = &text[start..];
                let end = rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || "/._-".contains(c)))
                    .unwrap_or(rest.len());
                let path = &rest[..end];
                // Paths built at run time end at the interpolation (`/viewer/objects/${id}`).
                if path.ends_with('/') {
                    continue;
                }
                named += 1;
                assert!(
                    served.contains(&path),
                    "{file} names {path}, which is not served"
                );
            }
        }
        assert!(named >= 5, "only {named} paths found: is the scan broken?");
    }
}
