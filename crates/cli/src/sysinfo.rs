//! Facts about the machine and about processes on it (Linux `/proc`), for the benchmarks'
//! JSON and the analyzer's `summary.json`.

/// What the numbers were measured on.
pub fn machine() -> serde_json::Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string());
    serde_json::json!({
        "cpu": cpu,
        "logical_cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
    })
}

/// Peak resident memory so far of process `pid` (`self`: this one; Linux), MiB.
pub fn peak_rss_mib(pid: &str) -> Option<f64> {
    status_mib(pid, "VmHWM:")
}

/// Resident memory now of process `pid` (Linux), MiB.
pub fn rss_mib(pid: &str) -> Option<f64> {
    status_mib(pid, "VmRSS:")
}

/// A `kB` line of `/proc/PID/status`, MiB.
fn status_mib(pid: &str, key: &str) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: f64 = status
        .lines()
        .find(|l| l.starts_with(key))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

/// CPU seconds (user + system) of process `pid` so far (Linux).
pub fn cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let (utime, stime): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
    // Linux reports these in clock ticks of 1/100 s on every mainstream configuration.
    Some((utime + stime) / 100.0)
}
