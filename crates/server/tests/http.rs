//! The HTTP side's limits over raw TCP on 127.0.0.1: a client that does not finish its
//! request head is closed after the header timeout, an oversized head is refused, and
//! connections beyond the cap are refused while those under it are served.

use std::time::{Duration, Instant};

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use crate::sessions::{connect, next_of, start};

fn addr(url: &str) -> String {
    url.trim_start_matches("ws://")
        .trim_end_matches("/ws")
        .to_string()
}

/// Everything the server sends until it closes the connection (or 5 s pass: None).
async fn read_until_closed(stream: &mut TcpStream) -> Option<Vec<u8>> {
    let mut got = Vec::new();
    let read = tokio::time::timeout(Duration::from_secs(5), async {
        let mut buf = [0u8; 4096];
        loop {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => break,
                Ok(n) => got.extend_from_slice(&buf[..n]),
            }
        }
    })
    .await;
    read.ok().map(|()| got)
}

async fn get_page(addr: &str) -> Option<String> {
    let mut stream = TcpStream::connect(addr).await.ok()?;
    let request = format!("GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.ok()?;
    let got = read_until_closed(&mut stream).await?;
    Some(String::from_utf8_lossy(&got).into_owned())
}

#[tokio::test]
async fn half_a_request_head_is_closed_after_the_header_timeout() {
    const TIMEOUT: Duration = Duration::from_millis(300);
    let server = start("slow-loris", |p| p.header_timeout = TIMEOUT).await;
    let addr = addr(&server.url);
    // A whole request is still answered.
    let page = get_page(&addr).await.expect("the page");
    assert!(page.starts_with("HTTP/1.1 200"), "{page}");
    for partial in ["GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n", ""] {
        let mut stream = TcpStream::connect(&addr).await.unwrap();
        stream.write_all(partial.as_bytes()).await.unwrap();
        let t0 = Instant::now();
        read_until_closed(&mut stream)
            .await
            .unwrap_or_else(|| panic!("{partial:?}: still open after 5 s"));
        let waited = t0.elapsed();
        assert!(
            waited >= TIMEOUT - Duration::from_millis(50),
            "{partial:?}: {waited:?}"
        );
        assert!(waited < Duration::from_secs(3), "{partial:?}: {waited:?}");
    }
    server.stop().await;
}

#[tokio::test]
async fn an_oversized_request_head_is_refused() {
    let server = start("big-head", |_| {}).await;
    let addr = addr(&server.url);
    let mut stream = TcpStream::connect(&addr).await.unwrap();
    let cookie = "a".repeat(coherence_server::HEAD_BYTES + 1);
    let request = format!("GET / HTTP/1.1\r\nHost: {addr}\r\nCookie: {cookie}\r\n\r\n");
    // The server may close before taking it all.
    let _ = stream.write_all(request.as_bytes()).await;
    let answer = read_until_closed(&mut stream).await.expect("closed");
    let answer = String::from_utf8_lossy(&answer);
    // A reset before the answer arrives is a refusal too.
    assert!(
        answer.is_empty() || answer.starts_with("HTTP/1.1 431"),
        "{answer}"
    );
    server.stop().await;
}

#[tokio::test]
async fn connections_beyond_the_cap_are_refused() {
    let server = start("connection-cap", |p| {
        p.max_sessions = 1;
        p.max_connections = 2;
    })
    .await;
    let addr = addr(&server.url);
    // A session holds its connection's slot, and an idle connection holds the other.
    let mut ws = connect(&server.url).await;
    next_of(&mut ws, "hello").await.unwrap();
    let idle = TcpStream::connect(&addr).await.unwrap();
    let mut third = TcpStream::connect(&addr).await.unwrap();
    let answer = read_until_closed(&mut third)
        .await
        .expect("refused at once");
    let answer = String::from_utf8_lossy(&answer);
    // The 503 is best effort: a reset before it arrives is a refusal too.
    assert!(
        answer.is_empty() || answer.starts_with("HTTP/1.1 503"),
        "{answer}"
    );
    // When the session ends and the idle connection goes, new ones are served again.
    drop(ws);
    drop(idle);
    let mut served = None;
    for _ in 0..50 {
        served = get_page(&addr)
            .await
            .filter(|p| p.starts_with("HTTP/1.1 200"));
        if served.is_some() {
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(served.is_some(), "a slot was given back");
    let (_, counts) = server.stop_counting().await;
    assert!(counts.refused_connections >= 1, "{counts:?}");
}
