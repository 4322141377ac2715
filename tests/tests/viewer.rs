//! `GET /viewer` and every file it loads: served with their content type and the exact bytes
//! compiled into the server, and the page names its scripts as ES modules of the same origin.

use grasp_e2e::server;
use grasp_server::rest::viewer::ASSETS;

#[tokio::test]
async fn viewer_and_its_assets_are_served_with_their_content_types() {
    let s = server();
    for asset in ASSETS {
        let response = reqwest::get(format!("{}{}", s.http, asset.path))
            .await
            .unwrap_or_else(|e| panic!("GET {}: {e}", asset.path));
        assert_eq!(response.status().as_u16(), 200, "GET {}", asset.path);
        let content_type = response
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .to_owned();
        assert_eq!(content_type, asset.content_type, "GET {}", asset.path);
        let body = response.bytes().await.expect("body");
        assert!(!body.is_empty(), "GET {} is empty", asset.path);
        assert!(
            body == asset.body,
            "GET {} differs from the embedded file",
            asset.path
        );
    }
}

#[tokio::test]
async fn viewer_page_loads_its_module_from_the_server() {
    let s = server();
    let response = reqwest::get(format!("{}/viewer", s.http))
        .await
        .expect("GET /viewer");
    assert_eq!(response.status().as_u16(), 200);
    let page = response.text().await.expect("body");
    assert!(
        page.contains(r#"<script type="module" src="/viewer/app.js">"#),
        "{page}"
    );
}

/// The page must work without a network: none of its files names another origin.
#[test]
fn viewer_files_name_no_other_origin() {
    for asset in ASSETS
        .iter()
        .filter(|a| a.content_type.starts_with("text/"))
    {
        let text = std::str::from_utf8(asset.body).expect("text asset is UTF-8");
        for scheme in ["http://", "https://"] {
            assert!(!text.contains(scheme), "{} names {scheme}", asset.path);
        }
    }
}

#[tokio::test]
async fn unknown_viewer_file_is_the_json_404() {
    let s = server();
    let response = reqwest::get(format!("{}/viewer/missing.js", s.http))
        .await
        .expect("GET");
    assert_eq!(response.status().as_u16(), 404);
    let body: serde_json::Value = response.json().await.expect("JSON error body");
    assert_eq!(body["error"]["code"], "no_route", "{body}");
}
