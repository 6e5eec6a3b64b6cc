//! The interactive learner: a sensor map over the 8 IR readings (and the odometry, with
//! [`Memory::Odometry`]), an action map over the two wheel speeds, and the association X̂ → Ŷ between their nodes.
//!
//! Every example's BMUs are taken under the *current* weights; the exact MQE trackers report
//! every BMU change, so the association is kept exact at no extra search. To act, the robot
//! finds the sensor BMU of what it senses and executes the prototype of the action node the
//! [`Association`] picks for it; a sensor node no example maps to falls back to the nearest
//! node (in sensor space) that has some. Before any example the robot stands still.
//!
//! Two associations, both a map from sensor node to action node:
//! - [`Association::RecentMean`] (default): the action node nearest the mean action of the
//!   sensor node's most recent examples, so a correction given later overturns the habit
//!   taught earlier in the same situation;
//! - [`Association::Vote`]: the paper's reading — the action node most often co-occurring
//!   with the sensor node over all examples, where early habits outvote later corrections.
//!
//! - [`Association::RecentVote`]: the vote with each example's weight halving every
//!   `half_life` examples.
//! - [`Association::RecentMedoid`]: the action node nearest the medoid of the node's most
//!   recent commands ([`crate::association`]), a command that was given.
//! - [`Association::NearestMedoid`]: the same medoid of the examples nearest the percept
//!   instead ([`crate::nearest`]); a node's command is then that of its prototype.
//!
//! Chosen by measurement: `coherence study --behavior wall-following --association A` (seed
//! 1, 30 subjects, the same teachers; case 1, medians over subjects). "Next-lap error" is the
//! held-out test: the learner after lap k against the teacher's own actions in lap k + 1,
//! mean absolute difference per wheel in Khepera units (over laps 1–9).
//!
//! | association | next-lap error | eq. 4 after lap 10 | eq. 4 laps 8–10 vs 1–2 | examples lap 10 / lap 1 | teacher holds the stick in lap 10 |
//! |---|---|---|---|---|---|
//! | `RecentMean { window: 25 }` (default) | **3.79** | 2.16 | 7 % better | 0.64 | 40 % |
//! | `RecentVote { half_life: 200 }` | 4.98 | 2.14 | 6 % better | 0.88 | 46 % |
//! | `Vote` (the paper's reading) | 4.71 | 2.15 | 5 % better | 0.84 | 49 % |
//!
//! Eq. 4 does not separate them (2.14–2.16, within the spread over starts); the held-out
//! error does, by a quarter, and with the recent mean the teacher steps back most. So the
//! recent mean is the default and the others are options.
//!
//! By-sight teachers (`coherence study --behavior wall-following --teacher by-sight`, who
//! drive a line seen on the map and cut corners, with no knowledge of the sensor range) break
//! the recent mean: eq. 4 after lap 10 is 9.0 (seed 1) and 6.7 (seed 2), with only 2–3 of 5
//! evaluation laps finished, against 2.16–2.17 for band teachers. 7–27 % of their examples
//! are blind (every reading under 50), against 3–7 % for band teachers; there they turn by
//! −1 to −2 units on average (sd 5–8) where band teachers turn −6 (towards the wall). A longer
//! memory does not help (window 100: 10.1, 400: 9.2, all examples: 9.0, seed 1): the mean of
//! contradictory commands is a command nobody gave. The plurality `Vote`, which picks a
//! command that was given, does better (3.9 and 2.8; 4.5–5 of 5 laps finished), but still
//! misses eq. 4 ≤ 2.6 on seed 1, and with band teachers it holds
//! eq. 4 (2.15–2.18) but costs held-out next-lap error (4.6–4.7 against 3.8–3.9) and stick
//! time (43–49 % against 40 %), so the default stays.
//!
//! Holding the last action taken while the robot could see, for as long as it is blind, was
//! tried as well (branch `learner`, not merged): by-sight eq. 4 after lap 10 got worse (10.2–10.6
//! for holds of 10, 30 and 10 000 ticks, seed 1) and so did band teachers' (4.7). The by-sight
//! robot gets lost at the arena's notch, not in the open: the teacher turns the corner while
//! blind (a median 6.7 units there, against 2.8 in the last sighted action), so a held action
//! under-turns, and the robot then meets the central obstacle on its left, a state no teacher
//! shows. With band teachers the association's blind action already turns toward the lost
//! wall, and a hold overrides it.
//!
//! A memory of what the robot last saw ([`LearnerConfig::memory`], [`crate::memory`]) and
//! the medoid of a node's recent commands ([`Association::RecentMedoid`]) were measured on
//! both kinds of teacher (protocol fixed before measuring, in the commit that adds
//! `memory.rs`: arms chosen on seed 1, seed 2 reported): `coherence study --behavior
//! wall-following [--teacher by-sight] --subjects 30 --seed S --heldout [--memory M]
//! [--association A]`. Eq. 4 after lap 10, median [IQR] over subjects, with the paired
//! median change against the default and its sign-test p; stick: the teacher's share of lap
//! 10's ticks (median); held-out: next-lap error over laps 1–9 (median; every arm beats the
//! mean action taught so far, p < 0.001 on 30 subjects but `vote` by-sight, p = 0.016).
//!
//! | seed | learner | by-sight eq. 4 | stick | held-out | band eq. 4 | stick | held-out |
//! |---|---|---|---|---|---|---|---|
//! | 1 | default | 9.01 [3.80, 10.44] | 38 % | 3.61 | 2.16 [1.94, 2.65] | 40 % | 3.91 |
//! | 1 | `--memory sensor` | 8.08 [5.89, 10.52] (+0.90, p = 0.20) | 50 % | 5.88 | 7.13 (+4.89, p < 0.001) | 50 % | 4.78 |
//! | 1 | `--memory peak` | 9.75 [8.82, 11.06] (+1.62, p = 0.10) | 60 % | 6.07 | — | — | — |
//! | 1 | `--memory robot` | 7.85 [4.95, 10.12] (−0.06, p = 0.86) | 37 % | 3.71 | 3.34 (+0.74, p = 0.005) | 38 % | 4.05 |
//! | 1 | `--association vote` | 3.90 [2.80, 9.93] (−1.37, p = 0.016) | 38 % | 4.26 | 2.15 (the table above) | 49 % | 4.71 |
//! | 1 | `--memory robot --association vote` | 4.68 [2.94, 10.05] (−0.90, p = 0.59) | 38 % | 5.33 | — | — | — |
//! | 1 | `--association recent-medoid` | 5.23 [2.79, 9.11] (−0.63, p = 0.043) | 35 % | 3.73 | 2.26 [1.97, 2.71] (−0.04, p = 0.86) | 47 % | 4.01 (+0.18, p = 0.005) |
//! | 2 | default | 6.65 [3.97, 9.58] | 29 % | 3.34 | 2.17 [2.06, 2.29] | 40 % | 3.79 |
//! | 2 | `--memory robot` | 8.25 [4.86, 10.29] (+1.37, p = 0.20) | 35 % | 3.60 | 2.55 [2.13, 4.55] (+0.18, p = 0.36) | 36 % | 3.90 |
//! | 2 | `--association recent-medoid` | 4.20 [2.90, 6.68] (−0.79, p = 0.20) | 32 % | 3.75 | 2.10 [1.95, 2.50] (−0.06, p = 0.016) | 42 % | 3.96 (+0.09, p = 0.36) |
//! | 3 | default | 8.76 [2.82, 10.38] | 34 % | 3.47 | 2.14 [2.00, 2.53] | 39 % | 3.85 |
//! | 3 | `--association recent-medoid` | 4.79 [2.75, 9.20] (−0.07, p = 0.86) | 35 % | 3.28 | 2.09 [1.87, 2.50] (−0.08, p = 0.043) | 44 % | 3.93 (+0.14, p = 0.36) |
//!
//! No arm reaches by-sight eq. 4 ≤ 2.6 on any seed, so no default changes (for `study`,
//! `teach` or `serve`). The memory fails for the reasons in [`crate::memory`]: a by-sight
//! teacher's blind commands follow the map, which the recent readings reveal less than half
//! of. The medoid is the one arm that moves the by-sight teachers the right way on every
//! seed (pooled over the 90 subjects of seeds 1–3: 56 of 90 better, sign test p = 0.026;
//! alone only seed 1 is significant) and band teachers' eq. 4 too (59 of 90 better,
//! p = 0.004), but it costs band teachers held-out error (+0.09 to +0.18, 2–5 %; 59 of 90
//! worse, p = 0.004) and 2–7 points of stick, and leaves by-sight medians of 4.2–5.2, about
//! twice the target.
//!
//! Odometry since a sensor last saw ([`Memory::Odometry`], [`crate::odometry`]) carries most
//! of what the map tells a by-sight teacher, but alone it misses too (7.8 and 4.9 on seeds 2
//! and 3); with the medoid it was the best by-sight learner measured (3.6–4.0), still no
//! default. Its table is in [`crate::odometry`]; acting on the examples nearest the percept
//! instead of a node's most recent ones, in [`crate::nearest`], does not change that.
//! Teaching, at each takeover, the robot's own percepts of the 5 ticks before it the first
//! corrective command ([`LearnerConfig::takeover`], [`crate::takeover`]), with odometry and the
//! nearest medoid gives by-sight eq. 4 of 3.25, 2.89, 3.05 on seeds 1–3 with the 25 nearest, 2.95,
//! 2.90, 2.88 with the 5 nearest as now ([`crate::nearest`]): still over 2.6, so no default.
//!
//! The relevance weights ([`LearnerConfig::relevance`]) and what they measured are in
//! [`crate::relevance`].

use std::collections::BTreeSet;

use coherence_som::{MqeTracker, SomParams};
use serde::{Deserialize, Serialize};

use crate::association::{medoid, Association};
use crate::error::{check, LearnError};
use crate::memory::Memory;
use crate::percept::{Percept, Policy};
use crate::relevance::{Relevance, Smoothness};
use crate::scale;
use crate::takeover::Takeover;
use crate::{nearest, odometry};

/// A wheel command in Khepera units (the action space Y: the joystick's two values).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Action {
    /// Left wheel, units.
    pub left: f64,
    /// Right wheel, units.
    pub right: f64,
}

/// One teaching example: what the learner sensed and what the teacher did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Example {
    /// The 8 IR readings as the learner saw them, 0..1023.
    pub sensors: [f64; 8],
    /// The command, Khepera units.
    pub action: Action,
}

/// Map sizes and schedules of the learner. `Default`: a 10×10 sensor map and a 6×6 action map
/// with the SOM crate's default schedules; the two maps start from different seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LearnerConfig {
    /// The sensor map.
    pub sensor_map: SomParams,
    /// The action map.
    pub action_map: SomParams,
    /// The association X̂ → Ŷ.
    pub association: Association,
    /// Per-dimension weights of the sensor readings (default off; left out of settings files
    /// when off, so they read as before).
    #[serde(skip_serializing_if = "Relevance::is_off")]
    pub relevance: Relevance,
    /// What the learner remembers of its readings ([`crate::memory`]; default none, left out
    /// of settings files then).
    #[serde(skip_serializing_if = "Memory::is_off")]
    pub memory: Memory,
    /// What a takeover teaches besides the ticks held ([`crate::takeover`]; default nothing,
    /// left out of settings files then). The session applies it: it decides which percepts
    /// are examples.
    #[serde(skip_serializing_if = "Takeover::is_off")]
    pub takeover: Takeover,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        Self {
            sensor_map: SomParams::with_grid(10, 10).with_seed(1),
            action_map: SomParams::with_grid(6, 6).with_seed(2),
            association: Association::default(),
            relevance: Relevance::Off,
            memory: Memory::Off,
            takeover: Takeover::Off,
        }
    }
}

/// What one example did to the learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnStep {
    /// Sensor-map MQE after the example.
    pub mqe_sensor: f64,
    /// Action-map MQE after the example.
    pub mqe_action: f64,
    /// The example's sensor BMU.
    pub sensor_bmu: usize,
    /// The example's action BMU.
    pub action_bmu: usize,
}

/// The learner.
#[derive(Debug, Clone)]
pub struct Learner {
    sensor: MqeTracker,
    action: MqeTracker,
    /// `sensor nodes × action nodes` co-occurrence counts.
    counts: Vec<u32>,
    /// Examples per sensor node (row sums of `counts`).
    row_total: Vec<u32>,
    /// The examples each sensor node is the BMU of, by index (so the most recent are last).
    members: Vec<BTreeSet<usize>>,
    pub(crate) association: Association,
    actions: Vec<Action>,
    /// Each sensor dimension's weight (all 1 unless [`LearnerConfig::relevance`] says).
    weights: [f64; 8],
    /// The readings observed so far, while the weights are still open (relevance on, no
    /// example yet).
    observed: Option<Smoothness>,
    /// The memory its percepts come through.
    memory: Memory,
}

/// Most cells of the sensor × action count table (16 MiB of counts): each map alone may be as
/// large as the SOM crate allows, but both at that size would ask for 17 GB, so a settings
/// file (e.g. an MCAP recording's metadata) could make a replay abort in the allocator.
pub const MAX_ASSOCIATION_CELLS: usize = 1 << 22;

impl Learner {
    /// A learner with zero knowledge.
    pub fn new(config: &LearnerConfig) -> Result<Self, LearnError> {
        config.memory.validate()?;
        let make = |params: &SomParams, dim, map| {
            params
                .clone()
                .validate()
                .and_then(|c| MqeTracker::new(c, dim))
                .map_err(|source| LearnError::Map { map, source })
        };
        let sensor = make(&config.sensor_map, config.memory.dims(), "sensor")?;
        let action = make(&config.action_map, 2, "action")?;
        let (us, ua) = (sensor.som().nodes(), action.som().nodes());
        if us.saturating_mul(ua) > MAX_ASSOCIATION_CELLS {
            return Err(LearnError::TooLarge {
                sensor_nodes: us,
                action_nodes: ua,
                max: MAX_ASSOCIATION_CELLS,
            });
        }
        Ok(Self {
            sensor,
            action,
            counts: vec![0; us * ua],
            row_total: vec![0; us],
            members: vec![BTreeSet::new(); us],
            association: config.association,
            actions: Vec::new(),
            weights: [1.0; 8],
            observed: match config.relevance {
                Relevance::Off => None,
                Relevance::Smoothness => Some(Smoothness::new()),
            },
            memory: config.memory,
        })
    }

    /// A learner trained in order on `examples`; the same as learning them online one by one.
    pub fn batch(config: &LearnerConfig, examples: &[Example]) -> Result<Self, LearnError> {
        let mut l = Self::new(config)?;
        for e in examples {
            l.learn(e)?;
        }
        Ok(l)
    }

    /// Examples learned.
    pub fn len(&self) -> usize {
        self.actions.len()
    }
    /// Whether nothing was learned yet.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
    /// The sensor map's tracker.
    pub fn sensor_map(&self) -> &MqeTracker {
        &self.sensor
    }
    /// The action map's tracker.
    pub fn action_map(&self) -> &MqeTracker {
        &self.action
    }
    /// Example `k`'s action in Khepera units.
    pub fn action_of(&self, k: usize) -> Action {
        self.actions[k]
    }
    /// The weight of each sensor dimension: all 1 for the paper's learner, and with
    /// relevance until the first example.
    pub fn sensor_weights(&self) -> [f64; 8] {
        self.weights
    }

    /// Hands the learner readings it sees without an example (in a session, the
    /// teleoperation lap's), in tick order. With [`Relevance::Smoothness`] they set the sensor
    /// weights when the first example comes; otherwise, or once the learner has an example,
    /// they change nothing.
    pub fn observe(&mut self, sensors: &[f64; 8]) {
        if let Some(s) = &mut self.observed {
            s.observe(sensors);
        }
    }

    /// A percept as the sensor map sees it: the readings scaled to [0, 1], then weighted,
    /// then the odometry; a map without odometry takes the first 8 ([`Learner::at`]).
    pub(crate) fn input(&self, p: &Percept) -> [f64; 8 + odometry::DIMS] {
        std::array::from_fn(|i| match i {
            0..8 => scale::sensor(p.readings[i]) * self.weights[i],
            _ => p.odometry[i - 8],
        })
    }

    /// The part of an [`Learner::input`] the sensor map has dimensions for.
    pub(crate) fn at<'a>(&self, x: &'a [f64; 8 + odometry::DIMS]) -> &'a [f64] {
        &x[..self.memory.dims()]
    }

    /// Co-occurrence count of sensor node `s` with action node `a`.
    pub fn association(&self, s: usize, a: usize) -> u32 {
        self.counts[s * self.action.som().nodes() + a]
    }

    /// Learns one example (a sighted one, for a learner with odometry: [`Learner::learn_percept`]
    /// takes the odometry too).
    pub fn learn(&mut self, example: &Example) -> Result<LearnStep, LearnError> {
        self.learn_percept(&example.sensors.into(), example.action)
    }

    /// Learns `action` taught where the learner perceived `percept`.
    pub fn learn_percept(
        &mut self,
        percept: &Percept,
        action: Action,
    ) -> Result<LearnStep, LearnError> {
        check(percept, action)?;
        if let Some(s) = self.observed.take() {
            self.weights = s.weights();
        }
        let ua = self.action.som().nodes();
        let xs = self.input(percept);
        let xa = [scale::speed(action.left), scale::speed(action.right)];
        let s_step = self
            .sensor
            .train_one(self.at(&xs))
            .map_err(|source| LearnError::Map {
                map: "sensor",
                source,
            })?;
        for c in self.sensor.changes() {
            let a = self.action.bmu_of(c.example);
            self.counts[c.from * ua + a] -= 1;
            self.counts[c.to * ua + a] += 1;
            self.row_total[c.from] -= 1;
            self.row_total[c.to] += 1;
            self.members[c.from].remove(&c.example);
            self.members[c.to].insert(c.example);
        }
        let a_step = self
            .action
            .train_one(&xa)
            .map_err(|source| LearnError::Map {
                map: "action",
                source,
            })?;
        for c in self.action.changes() {
            let s = self.sensor.bmu_of(c.example);
            self.counts[s * ua + c.from] -= 1;
            self.counts[s * ua + c.to] += 1;
        }
        self.counts[s_step.bmu * ua + a_step.bmu] += 1;
        self.row_total[s_step.bmu] += 1;
        self.members[s_step.bmu].insert(self.actions.len());
        self.actions.push(action);
        Ok(LearnStep {
            mqe_sensor: s_step.mqe,
            mqe_action: a_step.mqe,
            sensor_bmu: s_step.bmu,
            action_bmu: a_step.bmu,
        })
    }

    /// The sensor node the robot acts from for `percept`: the BMU, or if no example maps to
    /// it, the nearest node that has examples. `None` before any example.
    pub fn acting_node(&self, percept: &Percept) -> Option<usize> {
        if self.is_empty() {
            return None;
        }
        let xs = self.input(percept);
        let x = self.at(&xs);
        let som = self.sensor.som();
        let (bmu, _) = som.bmu(x);
        if self.row_total[bmu] > 0 {
            return Some(bmu);
        }
        (0..som.nodes())
            .filter(|&i| self.row_total[i] > 0)
            .map(|i| (i, coherence_som::distance(som.node(i), x)))
            .fold(None, |best: Option<(usize, f64)>, (i, d)| match best {
                Some((_, bd)) if bd <= d => best,
                _ => Some((i, d)),
            })
            .map(|(i, _)| i)
    }

    /// The action node sensor node `s` (which has examples) acts with.
    fn action_node(&self, s: usize) -> usize {
        match self.association {
            Association::Vote => {
                let ua = self.action.som().nodes();
                let row = &self.counts[s * ua..(s + 1) * ua];
                row.iter()
                    .enumerate()
                    .fold(0, |b, (i, &c)| if c > row[b] { i } else { b })
            }
            Association::RecentVote { half_life } => {
                let ua = self.action.som().nodes();
                let now = self.actions.len() as f64;
                let mut votes = vec![0.0f64; ua];
                for &k in &self.members[s] {
                    votes[self.action.bmu_of(k)] +=
                        (-(now - k as f64) / half_life.max(1e-9)).exp2();
                }
                votes
                    .iter()
                    .enumerate()
                    .fold(0, |b, (i, &v)| if v > votes[b] { i } else { b })
            }
            Association::RecentMean { window } => {
                let (l, r, n) = self.members[s]
                    .iter()
                    .rev()
                    .take(window.max(1))
                    .fold((0.0, 0.0, 0usize), |(l, r, n), &k| {
                        (l + self.actions[k].left, r + self.actions[k].right, n + 1)
                    });
                let n = n.max(1) as f64;
                let mean = [scale::speed(l / n), scale::speed(r / n)];
                self.action.som().bmu(&mean).0
            }
            Association::RecentMedoid { window } => {
                let recent = self.members[s].iter().rev().take(window.max(1));
                self.action_node_of(medoid(recent.map(|&k| self.actions[k]).collect()))
            }
            Association::NearestMedoid { k } => {
                self.action_node_of(nearest::medoid_near(self, self.sensor.som().node(s), k))
            }
        }
    }

    /// The action node nearest command `a`.
    fn action_node_of(&self, a: Action) -> usize {
        let x = [scale::speed(a.left), scale::speed(a.right)];
        self.action.som().bmu(&x).0
    }

    /// What the robot does when it senses `sensors` and its odometry reads zero (invalid
    /// readings make it stand still).
    pub fn act(&self, sensors: &[f64; 8]) -> Action {
        self.act_percept(&(*sensors).into())
    }

    /// What the robot does when it perceives `percept` (invalid readings make it stand
    /// still).
    pub fn act_percept(&self, percept: &Percept) -> Action {
        if !percept.is_finite() {
            return Action::default();
        }
        if let (Association::NearestMedoid { k }, false) = (self.association, self.is_empty()) {
            let xs = self.input(percept);
            let a = nearest::medoid_near(self, self.at(&xs), k);
            return self.command(self.action_node_of(a));
        }
        self.acting_node(percept)
            .map_or_else(Action::default, |s| self.node_action(s))
    }

    /// The command sensor node `s` (which has examples) gives.
    pub(crate) fn node_action(&self, s: usize) -> Action {
        self.command(self.action_node(s))
    }

    /// The command of action node `a`, in Khepera units.
    fn command(&self, a: usize) -> Action {
        let w = self.action.som().node(a);
        Action {
            left: scale::unscale_speed(w[0]),
            right: scale::unscale_speed(w[1]),
        }
    }
}

/// A learner drives through the memory it was configured with: whoever runs it keeps a
/// [`crate::Trace`] of that kind and hands it the percepts.
impl Policy for Learner {
    fn act(&self, percept: &Percept) -> Action {
        self.act_percept(percept)
    }
    fn memory(&self) -> Memory {
        self.memory
    }
}
