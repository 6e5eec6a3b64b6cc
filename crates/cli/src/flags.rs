//! From flags to library configurations: the usage error that names a flag, and the parsers
//! of values that several commands take.
//!
//! Each command turns its flags into its library configuration through one `TryFrom<&Args>`
//! that calls the library's own `validate()`; a setting the library refuses comes back as a
//! [`UsageError`] naming the flag that set it, and ends the program with status 2, as clap's
//! own errors do.

use std::fmt;

use coherence_learn::{Memory, Relevance};
use coherence_teach::{Behavior, TeacherKind};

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

/// The clap parser of a behaviour name ([`Behavior::from_name`]), listing the names in
/// `--help`.
pub fn behavior_parser() -> impl clap::builder::TypedValueParser<Value = Behavior> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Behavior::ALL.map(Behavior::name)).try_map(|name| {
        Behavior::from_name(&name).ok_or_else(|| format!("expected {}", Behavior::expected()))
    })
}

/// The parser of teacher kinds for `--teacher` ([`TeacherKind::from_name`]).
pub fn teacher_parser() -> impl clap::builder::TypedValueParser<Value = TeacherKind> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(TeacherKind::ALL.map(TeacherKind::name)).try_map(
        |name| {
            TeacherKind::from_name(&name)
                .ok_or_else(|| format!("expected {}", TeacherKind::expected()))
        },
    )
}

/// Parses `--relevance`: off (the paper's learner) or smoothness ([`Relevance`]).
pub fn parse_relevance(text: &str) -> Result<Relevance, String> {
    Relevance::from_name(text).ok_or_else(|| {
        let names: Vec<&str> = Relevance::ALL.iter().map(|r| r.name()).collect();
        format!("'{text}': expected {}", names.join(" or "))
    })
}

/// Parses `--memory`: off (the paper's learner), sensor, robot or peak ([`Memory`]).
pub fn parse_memory(text: &str) -> Result<Memory, String> {
    Memory::from_name(text)
        .ok_or_else(|| format!("'{text}': expected {}", Memory::NAMES.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memories_parse_by_name_or_list_the_names() {
        assert_eq!(parse_memory("robot"), Ok(Memory::robot()));
        assert_eq!(parse_memory("off"), Ok(Memory::Off));
        assert_eq!(
            parse_memory("long"),
            Err("'long': expected off, sensor, robot, peak".to_string())
        );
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
