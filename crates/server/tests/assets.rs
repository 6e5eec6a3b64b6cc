//! The page's files: headers, and no way out of the fixed table.

use std::sync::Arc;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use coherence_server::{app, ServerConfig, Shared};
use tower::ServiceExt;

fn router() -> axum::Router {
    let dir = std::env::temp_dir().join("coherence-server-assets-test");
    let (_tx, rx) = tokio::sync::watch::channel(false);
    app(
        Arc::new(Shared::new(ServerConfig::new(0, dir)).expect("built-in reference")),
        rx,
    )
}

async fn get(path: &str) -> (StatusCode, axum::http::HeaderMap, Vec<u8>) {
    let response = router()
        .oneshot(Request::get(path).body(Body::empty()).unwrap())
        .await
        .unwrap();
    let status = response.status();
    let headers = response.headers().clone();
    let body = axum::body::to_bytes(response.into_body(), 1 << 20)
        .await
        .unwrap();
    (status, headers, body.to_vec())
}

#[tokio::test]
async fn page_and_scripts_with_safe_headers() {
    let (status, h, body) = get("/").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(h["content-type"], "text/html; charset=utf-8");
    assert_eq!(h["x-content-type-options"], "nosniff");
    assert_eq!(h["cache-control"], "no-cache");
    assert!(h["content-security-policy"]
        .to_str()
        .unwrap()
        .contains("frame-ancestors 'none'"));
    assert!(String::from_utf8_lossy(&body).contains("<canvas id=\"arena\""));
    for js in ["/app.js", "/view.js", "/charts.js", "/input.js"] {
        let (status, h, _) = get(js).await;
        assert_eq!(status, StatusCode::OK, "{js}");
        assert_eq!(h["content-type"], "text/javascript; charset=utf-8");
    }
}

#[tokio::test]
async fn no_listing_no_traversal() {
    for path in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/%2E%2E%2FCargo.toml",
        "/..%2fsrc/lib.rs",
        "/ui/",
        "/ui/app.js",
        "/src/lib.rs",
        "/app.js/../../Cargo.toml",
        "/%252e%252e/Cargo.toml",
        "//etc/passwd",
    ] {
        let (status, _, body) = get(path).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{path}");
        assert_eq!(body, b"not found\n", "{path}");
    }
    let response = router()
        .oneshot(Request::post("/").body(Body::empty()).unwrap())
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::METHOD_NOT_ALLOWED);
}
