//! The server's settings and limits, checked once.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::Duration;

use coherence_sim::Arena;

/// Everything the server needs, with the limits that protect it from its clients.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// Where to listen (default 127.0.0.1:8080; port 0 picks a free one).
    pub addr: SocketAddr,
    /// Arenas on offer; the first is the default.
    pub arenas: Vec<Arena>,
    /// Where sessions are recorded, one folder each.
    pub record_dir: PathBuf,
    /// Sessions at once; a tab beyond it is told the server is full (default 16: each
    /// session is a thread stepping a robot and two maps at 10 Hz).
    pub max_sessions: usize,
    /// Largest client message answered, bytes (default 4 KiB: the largest real message, a
    /// reset with a 40-character name, is under 200 bytes).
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
    /// A held stick counts as released this long after its last message (default 0.5 s):
    /// a tab that stops sending does not keep the robot driving.
    pub stick_timeout: Duration,
    /// Control tick (default 100 ms, the simulator's 10 Hz).
    pub tick: Duration,
}

impl ServerConfig {
    /// Defaults on 127.0.0.1:`port`, recording into `record_dir`.
    pub fn new(port: u16, record_dir: PathBuf) -> Self {
        Self {
            addr: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port),
            arenas: coherence_sim::builtin_names()
                .into_iter()
                .filter_map(Arena::builtin)
                .collect(),
            record_dir,
            max_sessions: 16,
            max_message_bytes: 4096,
            max_frame_bytes: 64 * 1024,
            rate_per_s: 50.0,
            burst: 100.0,
            idle_timeout: Duration::from_secs(600),
            stick_timeout: Duration::from_millis(500),
            tick: Duration::from_millis(100),
        }
    }

    /// Puts `arena` first (the default), replacing an arena of the same name.
    pub fn with_default_arena(mut self, arena: Arena) -> Self {
        self.arenas.retain(|a| a.name() != arena.name());
        self.arenas.insert(0, arena);
        self
    }

    /// Whether the address is reachable from other machines (the caller warns then).
    pub fn is_exposed(&self) -> bool {
        !self.addr.ip().is_loopback()
    }
}
