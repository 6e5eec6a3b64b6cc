//! A session's settings: the defaults, the check of a tab's choice against what the server
//! offers, the seed of each session, and the folder name a teacher's name gives.

use coherence_learn::NoiseCase;
use coherence_sim::Arena;
use coherence_teach::{Behavior, SessionConfig, SessionRun};

use crate::config::ServerConfig;
use crate::protocol::{Choice, Settings};

/// Longest teacher name kept in a folder name.
const NAME_CHARS: usize = 40;
/// Longest teacher name a session takes (the page's name field says the same).
pub const TEACHER_NAME_MAX: usize = 200;

pub(crate) fn default_settings(config: &ServerConfig) -> Settings {
    Settings {
        behavior: Behavior::WallFollowing.name().into(),
        case: 1,
        arena: config
            .arenas
            .first()
            .map_or_else(|| "paper".into(), |a| a.name().to_string()),
        teacher: "anonymous".into(),
    }
}

pub(crate) fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_')
        .take(NAME_CHARS)
        .collect();
    if s.is_empty() {
        "anonymous".into()
    } else {
        s
    }
}

pub(crate) fn fresh_run(config: &SessionConfig) -> SessionRun {
    // The server's arenas all have start poses and the default learner is valid; should that
    // ever fail, the first built-in session stands in.
    SessionRun::new(config).unwrap_or_else(|_| {
        SessionRun::new(&SessionConfig::new(
            Behavior::WallFollowing,
            NoiseCase::Case1,
            config.seed,
        ))
        .unwrap_or_else(|_| unreachable!("the default session is valid"))
    })
}

/// The seed of a connection's `reset`-th session: distinct for every pair, so a server's
/// sessions are reproducible from the order they were opened and reset in and no two share
/// their noise.
pub(crate) fn session_seed(connection: u64, reset: u64) -> u64 {
    (connection << 32) | (reset & 0xFFFF_FFFF)
}

/// The session configuration for `settings`, checked against what the server offers.
pub fn session_config(
    server: &ServerConfig,
    settings: &Settings,
    seed: u64,
) -> Result<SessionConfig, String> {
    let behavior = Behavior::from_name(&settings.behavior).ok_or_else(|| {
        format!(
            "behavior '{}': expected {}",
            settings.behavior,
            Behavior::expected()
        )
    })?;
    let case = NoiseCase::from_number(settings.case)
        .ok_or_else(|| format!("case {}: expected 1, 2, 3 or 4", settings.case))?;
    let arena: &Arena = server
        .arenas
        .iter()
        .find(|a| a.name() == settings.arena)
        .ok_or_else(|| {
            let names: Vec<&str> = server.arenas.iter().map(Arena::name).collect();
            format!(
                "arena '{}': expected one of {}",
                settings.arena,
                names.join(", ")
            )
        })?;
    if arena.starts().is_empty() {
        return Err(format!("arena '{}' has no start pose", arena.name()));
    }
    if settings.teacher.chars().count() > TEACHER_NAME_MAX {
        return Err(format!(
            "teacher name: at most {TEACHER_NAME_MAX} characters"
        ));
    }
    let mut config = SessionConfig::new(behavior, case, seed);
    config.arena = arena.clone();
    config.learner = server.learner.clone();
    Ok(config)
}

/// The behaviours a tab may choose, by the names [`session_config`] takes.
pub(crate) fn behavior_choices() -> Vec<Choice> {
    Behavior::ALL
        .iter()
        .map(|b| Choice {
            value: b.name().into(),
            label: b.name().replace('-', " "),
        })
        .collect()
}

/// The noise cases a tab may choose (Table I), by number.
pub(crate) fn case_choices() -> Vec<Choice> {
    NoiseCase::ALL
        .iter()
        .map(|c| {
            let noise = match (c.sensor_noise(), c.actuator_noise()) {
                (false, false) => "none",
                (true, false) => "sensors",
                (false, true) => "actuators",
                (true, true) => "both",
            };
            Choice {
                value: c.number().into(),
                label: format!("case {}: {noise}", c.number()),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ServerParams;
    use coherence_learn::{Memory, Policy};

    #[test]
    fn sessions_start_with_the_servers_learner() {
        let mut params = ServerParams::new(0, "recordings".into());
        params.learner.memory = Memory::Odometry;
        let server = params.validate().expect("valid");
        let config = session_config(&server, &default_settings(&server), 1).expect("offered");
        assert_eq!(config.learner.memory, Memory::Odometry);
        assert_eq!(fresh_run(&config).learner().memory(), Memory::Odometry);
    }
}
