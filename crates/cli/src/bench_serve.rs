//! `coherence bench serve`: a load test of `coherence serve`. Starts the server as a child
//! process on a free loopback port (so that its CPU and memory are measured alone), runs the
//! clients of [`coherence_server::loadtest`] against it, and reports as JSON what they saw,
//! the server process's CPU use, its memory every ten seconds and its peak, and the server's own line on stopping (ticks
//! and other messages it dropped, tabs it disconnected for falling behind, connections it
//! refused).

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use coherence_server::loadtest;

use crate::flags::refused_flag;
use crate::io::ScratchDir;
use crate::sysinfo;

/// How often the server's memory is sampled, s.
const MEMORY_EVERY_S: u64 = 10;

/// Runs the load test.
pub fn run(params: loadtest::LoadParams) -> Result<serde_json::Value> {
    let flags = [
        ("clients", "--clients"),
        ("seconds", "--seconds"),
        ("session_seconds", "--session-seconds"),
    ];
    let test = params.validate().map_err(|e| -> anyhow::Error {
        refused_flag(&flags, e.field, &e.value, &e.expected).map_or(e.into(), Into::into)
    })?;
    let clients = params.clients;
    // The server records into a private scratch folder, removed however the bench ends.
    let scratch = ScratchDir::new("coherence-bench-serve")?;
    let record = scratch.path().join("recordings");
    let exe = std::env::current_exe().context("locating the coherence binary")?;
    let mut child = Command::new(exe)
        .args([
            "serve",
            "--port",
            "0",
            // A closed tab's session holds its slot until its recording is finished, while
            // its client is already opening the next tab: room for both.
            "--max-sessions",
            &(2 * clients).min(1000).to_string(),
            "--max-connections",
            &(2 * clients + 16).max(256).to_string(),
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
        let cpu0 = sysinfo::cpu_seconds(pid);
        let (stop, samples) = (AtomicBool::new(false), Mutex::new(Vec::new()));
        let report = std::thread::scope(|scope| {
            scope.spawn(|| sample_memory(pid, &stop, &samples));
            let report = loadtest::run_clients(&format!("ws://{addr}/ws"), &test);
            stop.store(true, Ordering::Relaxed);
            report
        })
        .context("starting the clients' runtime")?;
        let cpu = match (cpu0, sysinfo::cpu_seconds(pid)) {
            (Some(a), Some(b)) => Some((b - a) / report.seconds),
            _ => None,
        };
        let mut json = serde_json::to_value(&report)?;
        json["bench"] = "serve".into();
        json["machine"] = sysinfo::machine();
        json["server_cpu_cores"] = cpu.into();
        json["server_peak_rss_mib"] = sysinfo::peak_rss_mib(&pid.to_string()).into();
        json["session_seconds"] = params.session_seconds.into();
        json["server_memory_every_10_s"] = samples.into_inner().unwrap_or_default().into();
        Ok(json)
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

/// Samples the server's resident and peak memory every [`MEMORY_EVERY_S`] seconds until
/// `stop` (checked every 100 ms, so the bench ends on time).
fn sample_memory(pid: u32, stop: &AtomicBool, samples: &Mutex<Vec<serde_json::Value>>) {
    let (pid, t0) = (pid.to_string(), Instant::now());
    let mut next = MEMORY_EVERY_S;
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(100));
        if t0.elapsed().as_secs() >= next {
            let sample = serde_json::json!({
                "seconds": next,
                "rss_mib": sysinfo::rss_mib(&pid),
                "peak_rss_mib": sysinfo::peak_rss_mib(&pid),
            });
            if let Ok(mut v) = samples.lock() {
                v.push(sample);
            }
            next += MEMORY_EVERY_S;
        }
    }
}
