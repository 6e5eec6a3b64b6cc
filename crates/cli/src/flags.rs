//! From flags to library configurations: the usage error that names a flag, and the parsers
//! of values that several commands take.
//!
//! Each command turns its flags into its library configuration through one `TryFrom<&Args>`
//! that calls the library's own `validate()`; a setting the library refuses comes back as a
//! [`UsageError`] naming the flag that set it, and ends the program with status 2, as clap's
//! own errors do.

use std::fmt;

use coherence_learn::{Association, LearnerConfig, Memory, Relevance, Takeover};
use coherence_teach::TeacherKind;

/// A flag value that parses but that the library refuses: range, finiteness, products.
#[derive(Debug, Clone, PartialEq)]
pub struct UsageError {
    /// The flag, e.g. `--map`.
    pub flag: &'static str,
    /// The value given.
    pub value: String,
    /// What is wrong and what the flag expects.
    pub message: String,
}

impl UsageError {
    /// `flag` given `value` is refused because of `message`.
    pub fn new(flag: &'static str, value: impl ToString, message: impl ToString) -> Self {
        Self {
            flag,
            value: value.to_string(),
            message: message.to_string(),
        }
    }
}

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}: {}", self.flag, self.value, self.message)
    }
}

impl std::error::Error for UsageError {}

/// The usage error for a setting `field` that a library refused as `value` (it expected
/// `expected`), when `flags` (setting, flag) names the flag that set it.
pub fn refused_flag(
    flags: &[(&str, &'static str)],
    field: &str,
    value: &str,
    expected: &str,
) -> Option<UsageError> {
    let (_, flag) = flags.iter().find(|(f, _)| *f == field)?;
    Some(UsageError::new(flag, value, format!("expected {expected}")))
}

/// Whether `e` (or one of its causes) is a [`UsageError`].
pub fn is_usage(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.is::<UsageError>())
}

/// Parses a map size `WIDTHxHEIGHT` such as `10x10` (each side at least 1; their product is
/// the map's to check).
pub fn parse_map_size(flag: &'static str, text: &str) -> Result<(usize, usize), UsageError> {
    let parse = |t: &str| t.trim().parse::<usize>().ok().filter(|v| *v > 0);
    match text.split_once(['x', 'X']) {
        Some((w, h)) => match (parse(w), parse(h)) {
            (Some(w), Some(h)) => Ok((w, h)),
            _ => Err(UsageError::new(
                flag,
                text,
                "expected WIDTHxHEIGHT with positive numbers, e.g. 10x10",
            )),
        },
        None => Err(UsageError::new(
            flag,
            text,
            "expected WIDTHxHEIGHT, e.g. 10x10",
        )),
    }
}

/// The clap parser of a value chosen by name: exactly `names` are accepted (listed in
/// `--help` and in clap's error for any other), each mapped to its value by `from_name`.
pub fn named<T: Clone + Send + Sync + 'static>(
    names: &[&'static str],
    from_name: fn(&str) -> Option<T>,
) -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser;
    // Other names are refused first; this error is only for `names` that `from_name` lacks.
    let expected = names.join(", ");
    clap::builder::PossibleValuesParser::new(names.to_vec())
        .try_map(move |name| from_name(&name).ok_or_else(|| format!("expected {expected}")))
}

/// The clap parser of `--teacher`, which `study` and `teach` both take.
pub fn teacher_parser() -> impl clap::builder::TypedValueParser<Value = TeacherKind> {
    named(
        &TeacherKind::ALL.map(TeacherKind::name),
        TeacherKind::from_name,
    )
}

/// The learner's options that `study`, `teach` and `serve` take; each applies them with
/// [`LearnerFlags::apply`].
#[derive(Debug, clap::Args)]
pub struct LearnerFlags {
    /// The learner's association X̂→Ŷ: recent-mean (the mean action of the node's last 25
    /// examples), recent-vote (votes halve every 200), vote (the plurality of all), recent-medoid
    /// (the medoid of the last 25 commands) or nearest-medoid (of the 5 examples nearest).
    #[arg(long, default_value = "recent-mean",
          value_parser = named(&Association::NAMES, Association::from_name))]
    pub association: Association,
    /// The learner's sensor weights: off (the paper's learner) or smoothness (each sensor
    /// scaled by the lag-1 autocorrelation of its teleoperation-lap readings).
    #[arg(long, default_value = "off",
          value_parser = named(&Relevance::ALL.map(Relevance::name), Relevance::from_name))]
    pub relevance: Relevance,
    /// The learner's memory, of its readings halving every 16 ticks: off (the paper's
    /// learner), sensor (each blind sensor keeps what it last saw), robot (the blind robot
    /// keeps the last readings it saw) or peak (every sensor keeps its peak); or odometry
    /// (the distance and turn its wheels made since a sensor last saw, and on which side).
    #[arg(long, default_value = "off", value_parser = named(&Memory::NAMES, Memory::from_name))]
    pub memory: Memory,
    /// What a takeover teaches besides the ticks held: off (the paper's learner) or backfill
    /// (the robot's own percepts of the 5 ticks it drove before it, each taught the first
    /// corrective command).
    #[arg(long, default_value = "off", value_parser = named(&Takeover::NAMES, Takeover::from_name))]
    pub takeover: Takeover,
}

impl LearnerFlags {
    /// Sets the options on `learner`, whose `validate()` then checks them.
    pub fn apply(&self, learner: &mut LearnerConfig) {
        learner.association = self.association;
        learner.relevance = self.relevance;
        learner.memory = self.memory;
        learner.takeover = self.takeover;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, clap::Parser)]
    struct WithLearner {
        #[command(flatten)]
        learner: LearnerFlags,
    }

    #[test]
    fn learner_flags_parse_by_name_or_list_the_names() {
        use clap::Parser;
        let given = WithLearner::try_parse_from(["t", "--memory", "robot"]).unwrap();
        assert_eq!(given.learner.memory, Memory::robot());
        assert_eq!(given.learner.relevance, Relevance::Off);
        let mut learner = LearnerConfig::default();
        given.learner.apply(&mut learner);
        assert_eq!(learner.memory, Memory::robot());
        let e = WithLearner::try_parse_from(["t", "--memory", "long"]).unwrap_err();
        assert!(
            e.to_string().contains("off, sensor, robot, peak, odometry"),
            "{e}"
        );
        for name in Association::NAMES {
            let given = WithLearner::try_parse_from(["t", "--association", name]).unwrap();
            assert_eq!(
                Some(given.learner.association),
                Association::from_name(name)
            );
        }
        let e = WithLearner::try_parse_from(["t", "--relevance", "x"]).unwrap_err();
        assert!(e.to_string().contains("off, smoothness"), "{e}");
        let given = WithLearner::try_parse_from(["t", "--takeover", "backfill"]).unwrap();
        given.learner.apply(&mut learner);
        assert_eq!(Some(learner.takeover), Takeover::from_name("backfill"));
        assert!(!learner.takeover.is_off());
        let e = WithLearner::try_parse_from(["t", "--takeover", "x"]).unwrap_err();
        assert!(e.to_string().contains("off, backfill"), "{e}");
    }

    #[test]
    fn map_sizes_parse_or_name_the_flag() {
        assert_eq!(parse_map_size("--map", "10x12"), Ok((10, 12)));
        assert_eq!(parse_map_size("--map", " 3 X 4 "), Ok((3, 4)));
        for bad in ["10", "0x5", "ax5", "-1x5", "10x"] {
            let e = parse_map_size("--map", bad).unwrap_err();
            assert_eq!(e.flag, "--map");
            assert!(e.to_string().starts_with(&format!("--map {bad}: expected")));
        }
    }

    #[test]
    fn a_usage_error_is_found_under_context() {
        let e =
            anyhow::Error::new(UsageError::new("--laps", 0, "expected 1 to 1000")).context("teach");
        assert!(is_usage(&e));
        assert!(!is_usage(&anyhow::anyhow!("missing.csv: no such file")));
    }
}
