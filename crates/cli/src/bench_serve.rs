//! `coherence bench serve`: a load test of `coherence serve`. Starts the server as a child
//! process on a free loopback port, connects that many WebSocket clients that teach like a
//! person (interactive learning, stick held two seconds of every four, sent at 20 Hz), and
//! reports as JSON: tick interval as the clients see it (nominal 100 ms; its p50/p99 is the
//! tick latency), messages per second both ways, sessions dropped or failed (target 0), and
//! the server process's CPU use and peak memory, and the server's own line on stopping (ticks
//! and other messages it dropped, tabs it disconnected for falling behind, connections it
//! refused).

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use coherence_learn::stats::quantile_sorted;
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use crate::flags::UsageError;
use crate::io::ScratchDir;
use crate::sysinfo;

/// What one client saw.
#[derive(Default)]
struct ClientReport {
    intervals_ms: Vec<f64>,
    received: u64,
    sent: u64,
    errors: u64,
    failed: Option<String>,
}

async fn client(url: String, seconds: f64, phase: f64) -> ClientReport {
    let mut rep = ClientReport::default();
    let ws = match tokio_tungstenite::connect_async(url.as_str()).await {
        Ok((ws, _)) => ws,
        Err(e) => {
            rep.failed = Some(format!("connect: {e}"));
            return rep;
        }
    };
    let (mut tx, mut rx) = ws.split();
    let start = Instant::now();
    let end = start + Duration::from_secs_f64(seconds);
    let begin = r#"{"type":"start","mode":"interactive"}"#;
    if tx.send(Message::Text(begin.into())).await.is_err() {
        rep.failed = Some("send failed".into());
        return rep;
    }
    rep.sent += 1;
    let mut send_tick = tokio::time::interval(Duration::from_millis(50));
    let mut last_tick: Option<Instant> = None;
    let mut released_sent = false;
    while Instant::now() < end {
        tokio::select! {
            _ = send_tick.tick() => {
                let t = start.elapsed().as_secs_f64() + phase;
                let holding = t % 4.0 < 2.0;
                if holding || !released_sent {
                    let (f, turn) = if holding { (0.8, 0.4 * (t * 1.3).sin()) } else { (0.0, 0.0) };
                    let msg = format!(r#"{{"type":"stick","forward":{f},"turn":{turn}}}"#);
                    if tx.send(Message::Text(msg.into())).await.is_err() {
                        rep.failed = Some("send failed".into());
                        return rep;
                    }
                    rep.sent += 1;
                    released_sent = !holding;
                }
                if holding { released_sent = false; }
            }
            msg = rx.next() => match msg {
                Some(Ok(Message::Text(text))) => {
                    rep.received += 1;
                    if text.as_str().starts_with(r#"{"type":"tick""#) {
                        let now = Instant::now();
                        if let Some(prev) = last_tick {
                            rep.intervals_ms.push(now.duration_since(prev).as_secs_f64() * 1e3);
                        }
                        last_tick = Some(now);
                    } else if text.as_str().starts_with(r#"{"type":"error""#) {
                        rep.errors += 1;
                    } else if text.as_str().starts_with(r#"{"type":"bye""#) {
                        rep.failed = Some(format!("ended by the server: {}", text.as_str()));
                        return rep;
                    }
                }
                Some(Ok(_)) => {}
                Some(Err(e)) => { rep.failed = Some(format!("socket: {e}")); return rep; }
                None => { rep.failed = Some("closed by the server".into()); return rep; }
            }
        }
    }
    let _ = tx.send(Message::Close(None)).await;
    rep
}

/// Runs the load test.
pub fn run(clients: usize, seconds: f64) -> Result<serde_json::Value> {
    if clients == 0 {
        return Err(UsageError::new("--clients", clients, "expected at least 1 client").into());
    }
    if !(seconds > 0.0 && seconds <= 3600.0) {
        return Err(UsageError::new(
            "--seconds",
            seconds,
            "expected more than 0 and at most 3600",
        )
        .into());
    }
    // The server records into a private scratch folder, removed however the bench ends.
    let scratch = ScratchDir::new("coherence-bench-serve")?;
    let record = scratch.path().join("recordings");
    let exe = std::env::current_exe().context("locating the coherence binary")?;
    let mut child = Command::new(exe)
        .args([
            "serve",
            "--port",
            "0",
            "--max-sessions",
            &clients.to_string(),
            // Each client holds one connection; room to spare for nothing else.
            "--max-connections",
            &(clients + 16).max(256).to_string(),
            "--record-dir",
        ])
        .arg(&record)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .context("starting coherence serve")?;
    let pid = child.id();
    let mut line = String::new();
    let mut out = child.stdout.take().map(BufReader::new);
    if let Some(out) = out.as_mut() {
        out.read_line(&mut line)
            .context("reading the server's URL")?;
    }
    let result = (|| -> Result<serde_json::Value> {
        let addr = line
            .split_whitespace()
            .find_map(|w| w.strip_prefix("http://"))
            .map(|w| w.trim_end_matches('/').to_string())
            .with_context(|| format!("no URL in the server's first line {line:?}"))?;
        let url = format!("ws://{addr}/ws");
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()
            .context("runtime")?;
        let cpu0 = sysinfo::cpu_seconds(pid);
        let t0 = Instant::now();
        let reports = runtime.block_on(async {
            let tasks: Vec<_> = (0..clients)
                .map(|i| {
                    tokio::spawn(client(
                        url.clone(),
                        seconds,
                        i as f64 * 4.0 / clients as f64,
                    ))
                })
                .collect();
            let mut out = Vec::new();
            for t in tasks {
                out.push(t.await.unwrap_or_else(|e| ClientReport {
                    failed: Some(format!("client task: {e}")),
                    ..ClientReport::default()
                }));
            }
            out
        });
        let wall = t0.elapsed().as_secs_f64();
        let cpu = match (cpu0, sysinfo::cpu_seconds(pid)) {
            (Some(a), Some(b)) => Some((b - a) / wall),
            _ => None,
        };
        let peak = sysinfo::peak_rss_mib(&pid.to_string());
        let mut intervals: Vec<f64> = reports
            .iter()
            .flat_map(|r| r.intervals_ms.iter().copied())
            .collect();
        intervals.sort_by(f64::total_cmp);
        let failed: Vec<&String> = reports.iter().filter_map(|r| r.failed.as_ref()).collect();
        let received: u64 = reports.iter().map(|r| r.received).sum();
        let sent: u64 = reports.iter().map(|r| r.sent).sum();
        Ok(serde_json::json!({
            "bench": "serve",
            "machine": sysinfo::machine(),
            "clients": clients,
            "seconds": wall,
            "tick_interval_ms": {
                "nominal": 100.0,
                "p50": quantile_sorted(&intervals, 0.5),
                "p99": quantile_sorted(&intervals, 0.99),
                "max": intervals.last().copied().unwrap_or(f64::NAN),
                "count": intervals.len(),
            },
            "messages_per_s": { "to_clients": received as f64 / wall, "from_clients": sent as f64 / wall },
            "error_messages": reports.iter().map(|r| r.errors).sum::<u64>(),
            "dropped_or_failed_sessions": failed.len(),
            "failures": failed.iter().take(5).collect::<Vec<_>>(),
            "server_cpu_cores": cpu,
            "server_peak_rss_mib": peak,
        }))
    })();
    let _ = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status();
    let _ = child.wait();
    // The server's own count of what it dropped, refused and disconnected, as it says it.
    let mut rest = String::new();
    if let Some(out) = out.as_mut() {
        let _ = out.read_to_string(&mut rest);
    }
    let stopped = rest
        .lines()
        .find(|l| l.contains("stopped"))
        .map(str::to_string);
    result.map(|mut v| {
        v["server_stopped"] = stopped.into();
        v
    })
}
