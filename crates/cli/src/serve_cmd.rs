//! `coherence serve`: the browser teaching UI; `coherence replay`: a recorded session's
//! examples re-run through the learner; `coherence recover`: a recording cut off by a crash,
//! made whole.

use std::io::Write;
use std::net::IpAddr;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use clap::Args;
use coherence_record::SessionDir;
use coherence_server::{ServerConfig, ServerParams};
use coherence_sim::Arena;
use coherence_teach::mcap_record::{config_from_info, read_recording};
use coherence_teach::{record, replay, MqeAgreement};

use crate::flags::LearnerFlags;
use crate::io::OutputDir;

/// Flags of `coherence serve`.
#[derive(Args)]
pub struct ServeArgs {
    /// Port (0 picks a free one).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to listen on. Anything but a loopback address exposes the server to the
    /// network: it has no authentication.
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// Default arena: built-in name or TOML file (the built-in ones stay on offer).
    #[arg(long, default_value = "paper")]
    pub arena: String,
    /// Folder where each session is recorded (one sub-folder per session).
    #[arg(long, default_value = "recordings")]
    pub record_dir: PathBuf,
    /// Sessions at once (1 to 1000).
    #[arg(long, default_value_t = 16)]
    pub max_sessions: usize,
    /// A session with no input for this many seconds ends (1 to 86400).
    #[arg(long, default_value_t = 600)]
    pub idle_timeout: u64,
    /// A session ends this many seconds after it started, its recording saved (1 to 86400):
    /// a session's memory grows with the examples it has learned.
    #[arg(long, default_value_t = 3600)]
    pub session_limit: u64,
    /// HTTP and WebSocket connections at once (more than --max-sessions, at most 10000); a
    /// tab holds one for its session and a few more while it loads the page.
    #[arg(long, default_value_t = 256)]
    pub max_connections: usize,
    /// Seconds a connection may take to send a request (1 to 300); slower or silent
    /// connections are closed.
    #[arg(long, default_value_t = 10)]
    pub header_timeout: u64,
    /// The learner every session starts with.
    #[command(flatten)]
    pub learner: LearnerFlags,
}

impl ServeArgs {
    /// The server's settings, checked once by [`ServerParams::validate`]; an error names the
    /// flag.
    fn config(&self, arena: Arena) -> Result<ServerConfig> {
        let mut params =
            ServerParams::new(self.port, self.record_dir.clone()).with_default_arena(arena);
        params.addr.set_ip(self.bind);
        params.max_sessions = self.max_sessions;
        params.idle_timeout = Duration::from_secs(self.idle_timeout);
        params.session_limit = Duration::from_secs(self.session_limit);
        params.max_connections = self.max_connections;
        params.header_timeout = Duration::from_secs(self.header_timeout);
        self.learner.apply(&mut params.learner);
        params.validate().map_err(|e| {
            // The settings a flag sets are named like the flag.
            let flag = match e.field {
                "arenas" => "--arena".to_string(),
                "learner" => "the learner flags (--association, --relevance, --memory, --takeover)"
                    .to_string(),
                f => format!("--{}", f.replace('_', "-")),
            };
            anyhow!("{flag} {}: expected {}", e.value, e.expected)
        })
    }
}

pub fn run(args: ServeArgs) -> Result<()> {
    let arena = Arena::by_name_or_path(&args.arena)?;
    let config = args.config(arena)?;
    std::fs::create_dir_all(&args.record_dir)
        .with_context(|| format!("{}: cannot create folder", args.record_dir.display()))?;
    if config.is_exposed() {
        eprintln!(
            "warning: listening on {}, reachable from other machines; the server has no \
             authentication (see SECURITY.md)",
            args.bind
        );
    }
    let record_dir = args.record_dir.display().to_string();
    // A closed stdout (the reader went away) must not stop the server: these lines are
    // for a person, errors writing them are ignored.
    let served = coherence_server::run(config, |addr| {
        let _ = writeln!(
            std::io::stdout(),
            "coherence serve: open http://{addr}/ in a browser (recording into {record_dir}; Ctrl-C stops)"
        );
    })
    .context("coherence serve")?;
    let _ = writeln!(
        std::io::stdout(),
        "coherence serve: stopped, every recording finished ({served})"
    );
    Ok(())
}

/// Flags of `coherence replay`.
#[derive(Args)]
pub struct ReplayArgs {
    /// A `session.mcap` written by `coherence serve`.
    pub file: PathBuf,
}

pub fn replay_cmd(args: ReplayArgs) -> Result<()> {
    let bytes = std::fs::read(&args.file)
        .with_context(|| format!("{}: cannot read", args.file.display()))?;
    let rec = read_recording(&bytes).with_context(|| format!("{}", args.file.display()))?;
    let config = config_from_info(&rec.info).with_context(|| format!("{}", args.file.display()))?;
    let session = replay(&config, rec.ticks, &rec.laps)
        .with_context(|| format!("{}: cannot replay", args.file.display()))?;
    print!("{}", record::lap_table(&session.laps));
    let agreement = MqeAgreement::of(&rec.mqe, session.monitor.points());
    println!(
        "{}: {} ticks, {} examples relearned; MQE as recorded: {} ({} points recorded, largest difference {:.1e}){}",
        args.file.display(),
        session.ticks.len(),
        session.learner.len(),
        if agreement.same { "yes" } else { "no" },
        rec.mqe.len(),
        agreement.largest_difference,
        if rec.complete { "" } else { "; the file has no summary: it was cut off, read up to its last whole chunk" },
    );
    Ok(())
}

/// Flags of `coherence recover`.
#[derive(Args)]
pub struct RecoverArgs {
    /// A `session.mcap` that `coherence serve` was recording when it died.
    pub file: PathBuf,
    /// Output folder: a complete `session.mcap`, the CSV tables and `session.json`.
    #[arg(long, default_value = "recover-out")]
    pub out: PathBuf,
}

pub fn recover_cmd(args: RecoverArgs) -> Result<()> {
    let name = args.file.display().to_string();
    let bytes = std::fs::read(&args.file).with_context(|| format!("{name}: cannot read"))?;
    let out = OutputDir::create(&args.out)?;
    let got = coherence_record::recover_into(&bytes, &SessionDir::new(out.path()))
        .with_context(|| name.clone())?;
    out.commit("recover")?;
    println!("wrote {}: {}", args.out.display(), got.describe(&name));
    Ok(())
}
