//! The server's settings and limits: [`ServerParams`] as given, checked once by
//! [`ServerParams::validate`] into the [`ServerConfig`] the server accepts.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::ops::Deref;
use std::path::PathBuf;
use std::time::Duration;

use coherence_learn::LearnerConfig;
use coherence_sim::Arena;

/// How long shutdown waits for sessions to finish their recordings.
pub(crate) const FINISH_WAIT: Duration = Duration::from_secs(10);

/// Most sessions at once: each is a thread stepping a robot and two maps at 10 Hz.
const MOST_SESSIONS: usize = 1000;
/// Most connections at once: each is a socket and a task, and the usual per-process limit
/// on open files is 1024 (raise it before going past that).
const MOST_CONNECTIONS: usize = 10_000;
/// Longest idle timeout and session: a day.
const LONGEST_IDLE: Duration = Duration::from_secs(86_400);
/// Longest header timeout: five minutes; past that the limit protects nothing.
const LONGEST_HEADER_WAIT: Duration = Duration::from_secs(300);
/// Smallest message limit: the largest real message, a reset with a 40-character name, is
/// under 200 bytes.
const LEAST_MESSAGE: usize = 256;
/// Largest frame limit (16 MiB): tungstenite holds a whole frame in memory.
const MOST_FRAME: usize = 16 << 20;
/// Kernel send buffer: Linux will not go below about 4 KiB, and past 4 MiB (its usual
/// ceiling) a stalled tab would hold megabytes.
const SEND_BUFFER_RANGE: (usize, usize) = (4 << 10, 4 << 20);

/// The server's settings as given (by flags or by a test); [`ServerParams::validate`] checks
/// them. Field names are those of `coherence serve`'s flags where there is one
/// (`max_sessions` is `--max-sessions`).
#[derive(Debug, Clone)]
pub struct ServerParams {
    /// Where to listen (default 127.0.0.1:8080; port 0 picks a free one).
    pub addr: SocketAddr,
    /// Arenas on offer; the first is the default.
    pub arenas: Vec<Arena>,
    /// Where sessions are recorded, one folder each.
    pub record_dir: PathBuf,
    /// Sessions at once; a tab beyond it is told the server is full (default 16).
    pub max_sessions: usize,
    /// HTTP and WebSocket connections at once (default 256); a connection beyond it gets a
    /// 503 and is closed. A tab holds one socket for its session and loads its page over up
    /// to six more, which the browser keeps open between requests.
    pub max_connections: usize,
    /// A connection that has not sent a whole request head this long after it opened, or
    /// after its last response, is closed (default 10 s): slow or silent clients cannot hold
    /// connections.
    pub header_timeout: Duration,
    /// Largest client message answered, bytes (default 4 KiB).
    pub max_message_bytes: usize,
    /// Largest frame the socket accepts at all, bytes (default 64 KiB); a bigger one ends
    /// the connection.
    pub max_frame_bytes: usize,
    /// Sustained client messages per second (default 50: the page sends its stick at 20 Hz).
    pub rate_per_s: f64,
    /// Burst of client messages allowed above the rate (default 100).
    pub burst: f64,
    /// A session with no client message for this long ends (default 10 minutes).
    pub idle_timeout: Duration,
    /// A session ends this long after it started, input or not (default an hour: a
    /// person's ten laps take minutes). The exact MQE needs every example a session has
    /// learned, so a session's memory grows with its length; this bounds it.
    pub session_limit: Duration,
    /// How long one message may wait for a tab to take it before the tab counts as gone
    /// (default 5 s). At most half the shutdown's 10 s wait, so that a session stuck on a
    /// tab that stopped reading still finishes its recording in time.
    pub send_timeout: Duration,
    /// Kernel send buffer of each connection, bytes (default 32 KiB, eight seconds of ticks;
    /// Linux doubles it for its bookkeeping). Without a cap the kernel grows it to 4 MiB for
    /// a tab that stops reading.
    pub send_buffer_bytes: usize,
    /// A held stick counts as released this long after its last message (default 0.5 s):
    /// a tab that stops sending does not keep the robot driving.
    pub stick_timeout: Duration,
    /// Control tick (default 100 ms, the simulator's 10 Hz).
    pub tick: Duration,
    /// The learner every session starts with (default the paper's).
    pub learner: LearnerConfig,
}

/// A setting out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: expected {expected}")]
pub struct ConfigError {
    /// The [`ServerParams`] field (`coherence serve`'s flag of the same name).
    pub field: &'static str,
    /// What it was.
    pub value: String,
    /// What it may be.
    pub expected: String,
}

impl ServerParams {
    /// Defaults on 127.0.0.1:`port`, recording into `record_dir`, every built-in arena.
    pub fn new(port: u16, record_dir: PathBuf) -> Self {
        Self {
            addr: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port),
            arenas: coherence_sim::builtin_names()
                .into_iter()
                .filter_map(Arena::builtin)
                .collect(),
            record_dir,
            max_sessions: 16,
            max_connections: 256,
            header_timeout: Duration::from_secs(10),
            max_message_bytes: 4096,
            max_frame_bytes: 64 * 1024,
            rate_per_s: 50.0,
            burst: 100.0,
            idle_timeout: Duration::from_secs(600),
            session_limit: Duration::from_secs(3600),
            send_timeout: Duration::from_secs(5),
            send_buffer_bytes: 32 << 10,
            stick_timeout: Duration::from_millis(500),
            tick: Duration::from_millis(100),
            learner: LearnerConfig::default(),
        }
    }

    /// Puts `arena` first (the default), replacing an arena of the same name.
    pub fn with_default_arena(mut self, arena: Arena) -> Self {
        self.arenas.retain(|a| a.name() != arena.name());
        self.arenas.insert(0, arena);
        self
    }

    /// Checks every limit (non-zero, within its range, consistent with the others).
    pub fn validate(self) -> Result<ServerConfig, ConfigError> {
        let fail = |field, value: String, expected: String| ConfigError {
            field,
            value,
            expected,
        };
        let count = |field, value: usize, lo: usize, hi: usize, what: &str| {
            if (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(fail(
                    field,
                    value.to_string(),
                    format!("{lo} to {hi} {what}"),
                ))
            }
        };
        let span = |field, value: Duration, hi: Duration| {
            if !value.is_zero() && value <= hi {
                Ok(())
            } else {
                Err(fail(
                    field,
                    format!("{} s", value.as_secs_f64()),
                    format!("more than 0 s and at most {} s", hi.as_secs_f64()),
                ))
            }
        };
        let rate = |field, value: f64, lo: f64| {
            if value.is_finite() && value >= lo && value <= 10_000.0 {
                Ok(())
            } else {
                Err(fail(field, value.to_string(), format!("{lo} to 10000")))
            }
        };
        if self.arenas.is_empty() {
            return Err(fail("arenas", "none".into(), "at least one arena".into()));
        }
        if let Some(a) = self.arenas.iter().find(|a| a.starts().is_empty()) {
            return Err(fail(
                "arenas",
                format!("'{}'", a.name()),
                "arenas with at least one start pose".into(),
            ));
        }
        count(
            "max_sessions",
            self.max_sessions,
            1,
            MOST_SESSIONS,
            "sessions",
        )?;
        count(
            "max_connections",
            self.max_connections,
            self.max_sessions + 1,
            MOST_CONNECTIONS,
            "connections (more than the sessions at once: each holds one, and its tab loads the page over more)",
        )?;
        span("header_timeout", self.header_timeout, LONGEST_HEADER_WAIT)?;
        span("idle_timeout", self.idle_timeout, LONGEST_IDLE)?;
        span("session_limit", self.session_limit, LONGEST_IDLE)?;
        span("send_timeout", self.send_timeout, FINISH_WAIT / 2)?;
        span("stick_timeout", self.stick_timeout, Duration::from_secs(10))?;
        span("tick", self.tick, Duration::from_secs(1))?;
        count(
            "max_frame_bytes",
            self.max_frame_bytes,
            LEAST_MESSAGE,
            MOST_FRAME,
            "bytes",
        )?;
        count(
            "max_message_bytes",
            self.max_message_bytes,
            LEAST_MESSAGE,
            self.max_frame_bytes,
            "bytes (at most max_frame_bytes)",
        )?;
        count(
            "send_buffer_bytes",
            self.send_buffer_bytes,
            SEND_BUFFER_RANGE.0,
            SEND_BUFFER_RANGE.1,
            "bytes",
        )?;
        rate("rate_per_s", self.rate_per_s, f64::MIN_POSITIVE)?;
        rate("burst", self.burst, 1.0)?;
        if let Err(e) = coherence_learn::Learner::new(&self.learner) {
            return Err(fail(
                "learner",
                format!("{:?}", self.learner),
                e.to_string(),
            ));
        }
        Ok(ServerConfig(self))
    }
}

/// Settings that [`ServerParams::validate`] accepted; read them through `Deref`.
#[derive(Debug, Clone)]
pub struct ServerConfig(ServerParams);

impl Deref for ServerConfig {
    type Target = ServerParams;

    fn deref(&self) -> &ServerParams {
        &self.0
    }
}

impl ServerConfig {
    /// The defaults of [`ServerParams::new`], which are valid.
    pub fn new(port: u16, record_dir: PathBuf) -> Self {
        Self(ServerParams::new(port, record_dir))
    }

    /// Whether the address is reachable from other machines (the caller warns then).
    pub fn is_exposed(&self) -> bool {
        !self.addr.ip().is_loopback()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ServerParams {
        ServerParams::new(0, PathBuf::from("recordings"))
    }

    #[test]
    fn the_defaults_are_valid() {
        assert!(params().validate().is_ok());
    }

    #[test]
    fn each_limit_is_checked_and_named() {
        type Spoil = fn(&mut ServerParams);
        let cases: [(&str, Spoil); 12] = [
            ("max_sessions", |p| p.max_sessions = 0),
            ("max_sessions", |p| p.max_sessions = 5000),
            ("max_connections", |p| p.max_connections = p.max_sessions),
            ("header_timeout", |p| p.header_timeout = Duration::ZERO),
            ("idle_timeout", |p| {
                p.idle_timeout = Duration::from_secs(100_000)
            }),
            ("session_limit", |p| p.session_limit = Duration::ZERO),
            ("send_timeout", |p| p.send_timeout = Duration::from_secs(6)),
            ("max_message_bytes", |p| p.max_message_bytes = 1 << 20),
            ("rate_per_s", |p| p.rate_per_s = f64::NAN),
            ("burst", |p| p.burst = 0.5),
            ("arenas", |p| p.arenas.clear()),
            ("learner", |p| p.learner.sensor_map.width = 0),
        ];
        for (field, spoil) in cases {
            let mut p = params();
            spoil(&mut p);
            let e = p.validate().expect_err(field);
            assert_eq!(e.field, field, "{e}");
            assert!(e.to_string().starts_with(field), "{e}");
        }
    }
}
