//! The two behaviours taught, and how their periods are counted.

use serde::{Deserialize, Serialize};

/// What the teacher teaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Behavior {
    /// Keep the wall on the right at a steady distance; periods are laps (winding angle).
    WallFollowing,
    /// Roam and keep clear of walls (the paper's Fig. 10 "wall avoidance"); periods are fixed
    /// stretches of [`WANDER_PERIOD_TICKS`] ticks.
    Wandering,
}

/// Length of a wandering period: 600 ticks = 60 s, about the time an expert takes for a lap
/// of the `paper` arena, so both behaviours give periods of similar size.
pub const WANDER_PERIOD_TICKS: u32 = 600;

impl Behavior {
    /// Every behaviour, in the order they are offered.
    pub const ALL: [Behavior; 2] = [Behavior::WallFollowing, Behavior::Wandering];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Behavior::WallFollowing => "wall-following",
            Behavior::Wandering => "wandering",
        }
    }

    /// The behaviour called `name` ([`Behavior::name`]): the one parser of behaviour names
    /// for flags, recordings and the browser UI's messages.
    pub fn from_name(name: &str) -> Option<Behavior> {
        Behavior::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The names [`Behavior::from_name`] accepts, for error messages: "wall-following or
    /// wandering".
    pub fn expected() -> String {
        let names: Vec<&str> = Behavior::ALL.iter().map(|b| b.name()).collect();
        names.join(" or ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back() {
        for b in Behavior::ALL {
            assert_eq!(Behavior::from_name(b.name()), Some(b));
        }
        assert_eq!(Behavior::from_name("Wandering"), None);
        assert_eq!(Behavior::from_name("both"), None);
        assert_eq!(Behavior::expected(), "wall-following or wandering");
    }

    #[test]
    fn names_are_the_serde_names() {
        for b in Behavior::ALL {
            assert_eq!(
                serde_json::to_string(&b).ok(),
                Some(format!("\"{}\"", b.name()))
            );
        }
    }
}
