//! The raw results as CSV (`sessions.csv`, `mqe.csv`, `paths.csv`, …) and the study's own
//! description (`study.json`), written into a study folder and read back from any reader, so
//! that shards can be merged.

use std::fs::File;
use std::io::{Read, Write};
use std::path::Path;

use coherence_files::write_atomic;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;
use crate::protocol::{StudyConfig, StudyResults};

/// What a results folder is: enough to check that shards belong together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyInfo {
    /// Study seed.
    pub seed: u64,
    /// Subjects in the whole study.
    pub subjects: usize,
    /// Interactive laps.
    pub laps: u32,
    /// Behaviours.
    pub behaviors: Vec<String>,
    /// Expertise distribution, U(low, high).
    pub expertise: (f64, f64),
    /// Evaluation starts.
    pub starts: usize,
    /// `(k, n)` if this is a shard.
    pub shard: Option<(usize, usize)>,
    /// Reference controller: `seed`, `d_ref`, `t_ref`.
    pub reference: String,
    /// Arena.
    pub arena: String,
    /// Wall-clock seconds of the run (0 for a merge).
    pub seconds: f64,
    /// The positive control's switch lap (`control.csv`), if it ran.
    #[serde(default)]
    pub control_switch_lap: Option<u32>,
    /// Examples per interactive period, if periods are not laps.
    #[serde(default)]
    pub period_examples: Option<u32>,
    /// The power law of practice of the odd-numbered subjects, if they practise.
    #[serde(default)]
    pub practice: Option<coherence_teach::PracticeLaw>,
    /// What a controller evolved on a noise case's readings reaches (`study --bound`).
    #[serde(default)]
    pub bound: Option<Bound>,
    /// The learner's sensor weights (left out when off, the paper's learner).
    #[serde(default, skip_serializing_if = "coherence_learn::Relevance::is_off")]
    pub relevance: coherence_learn::Relevance,
    /// The learner's memory (left out when off, the paper's learner).
    #[serde(default, skip_serializing_if = "coherence_learn::Memory::is_off")]
    pub memory: coherence_learn::Memory,
    /// Whether `heldout.csv` was written (`study --heldout`; left out when not).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub heldout: bool,
    /// The learner's association (left out when it is the default).
    #[serde(
        default,
        skip_serializing_if = "coherence_learn::Association::is_default"
    )]
    pub association: coherence_learn::Association,
    /// The kind of synthetic teacher (left out for the study's band teachers).
    #[serde(default, skip_serializing_if = "coherence_teach::TeacherKind::is_band")]
    pub teacher: coherence_teach::TeacherKind,
    /// What a takeover teaches besides the ticks held (left out when off, the paper's learner).
    #[serde(default, skip_serializing_if = "coherence_learn::Takeover::is_off")]
    pub takeover: coherence_learn::Takeover,
}

/// The best eq. 4 the search found for a controller driving through a noise case's sensors
/// (`coherence evolve --case N`), scored with the study's weights: what the case's view
/// allows a linear reactive controller in this arena.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// The noise case it drove through.
    pub case: u8,
    /// Its eq. 4 under the study's reference weights.
    pub performance: f64,
    /// Its mean body-to-wall distance, mm.
    pub distance_mm: f64,
    /// Its mean lap time, s.
    pub time_s: f64,
    /// Evaluation laps it finished, of those started.
    pub finished: (usize, usize),
}

impl Bound {
    /// The bound `evolved` (a reference from `coherence evolve --case case`) sets under
    /// `config`'s weights.
    pub fn of(case: u8, evolved: &coherence_eval::Reference, config: &StudyConfig) -> Self {
        Self::scored(case, evolved, &config.reference.weights)
    }

    fn scored(
        case: u8,
        evolved: &coherence_eval::Reference,
        weights: &coherence_eval::Eq4Weights,
    ) -> Self {
        Self {
            case,
            performance: weights.score(evolved.d_ref_mm, evolved.t_ref_s),
            distance_mm: evolved.d_ref_mm,
            time_s: evolved.t_ref_s,
            finished: (evolved.laps_finished, evolved.laps_started),
        }
    }

    /// The bound a study's report sets the learner against: `info`'s (`study --bound`), or
    /// else the built-in case-2 bound ([`coherence_eval::CASE2_BOUND`]) when the study's
    /// eq. 4 has the built-in reference's weights (its `reference` description is the
    /// built-in's); `None` for a study weighted by another reference.
    pub fn for_study(info: &StudyInfo) -> Option<Self> {
        if info.bound.is_some() {
            return info.bound.clone();
        }
        let reference = coherence_eval::Reference::builtin().ok()?;
        let evolved = coherence_eval::Reference::case2_bound().ok()?;
        (info.reference == reference_text(&reference))
            .then(|| Self::scored(2, &evolved, &reference.weights))
    }
}

/// How `study.json` and `report.md` describe the reference of eq. 4.
fn reference_text(r: &coherence_eval::Reference) -> String {
    format!(
        "evolved linear controller (seed {}, {} generations × {}): d_ref = {:.2} mm, t_ref = {:.2} s",
        r.seed, r.generations, r.population, r.d_ref_mm, r.t_ref_s
    )
}

impl StudyInfo {
    /// The description of `config`'s run that took `seconds`.
    pub fn of(config: &StudyConfig, seconds: f64) -> Self {
        Self {
            seed: config.seed,
            subjects: config.subjects,
            laps: config.laps,
            behaviors: config
                .behaviors
                .iter()
                .map(|b| b.name().to_string())
                .collect(),
            expertise: (config.expertise_low, config.expertise_high),
            starts: config.eval.starts,
            shard: config.shard,
            reference: reference_text(&config.reference),
            arena: config.arena.name().to_string(),
            seconds,
            control_switch_lap: config.control_arms().first().map(|&(_, _, lap)| lap),
            period_examples: config.period_examples,
            practice: config.practice,
            bound: None,
            relevance: config.learner.relevance,
            memory: config.learner.memory,
            heldout: config.heldout,
            association: config.learner.association,
            teacher: config.teacher_kind,
            takeover: config.learner.takeover,
        }
    }

    /// What a shard must share with the others to merge with them, by name, as text.
    fn merge_key(&self) -> [(&'static str, String); 8] {
        [
            ("seed", self.seed.to_string()),
            ("subjects", self.subjects.to_string()),
            ("laps", self.laps.to_string()),
            ("behaviors", self.behaviors.join(", ")),
            (
                "setting",
                format!(
                    "control {:?}, periods {:?}, practice {:?}",
                    self.control_switch_lap, self.period_examples, self.practice
                ),
            ),
            (
                "learner",
                format!(
                    "{:?}, relevance {:?}, memory {:?}, takeover {:?}",
                    self.association, self.relevance, self.memory, self.takeover
                ),
            ),
            ("teacher", self.teacher.name().to_string()),
            ("heldout", self.heldout.to_string()),
        ]
    }
}

fn write_rows<W: Write, T: Serialize>(out: W, rows: &[T], file: &str) -> Result<(), StudyError> {
    let err = |e: csv::Error| StudyError::Table {
        file: file.to_string(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_writer(out);
    for r in rows {
        w.serialize(r).map_err(err)?;
    }
    w.flush().map_err(|e| err(e.into()))
}

fn read_rows<R: Read, T: DeserializeOwned>(input: R, file: &str) -> Result<Vec<T>, StudyError> {
    let mut r = csv::Reader::from_reader(input);
    r.deserialize()
        .map(|row| {
            row.map_err(|e| {
                let line = e
                    .position()
                    .map(|p| format!("line {}: ", p.line()))
                    .unwrap_or_default();
                StudyError::Table {
                    file: file.to_string(),
                    message: format!("{line}{e}"),
                }
            })
        })
        .collect()
}

/// Writes `rows` as the table `file` of `dir` (`sessions.csv`, `mqe.csv`, …), whole or not at
/// all.
pub(crate) fn write_table<T: Serialize>(
    dir: &Path,
    file: &str,
    rows: &[T],
) -> Result<(), StudyError> {
    write_atomic(&dir.join(file), |w| write_rows(w, rows, file))?;
    Ok(())
}

/// Opens `file` of `dir`, naming it if it cannot.
pub(crate) fn open(dir: &Path, file: &str) -> Result<File, StudyError> {
    let path = dir.join(file);
    File::open(&path).map_err(|e| StudyError::Table {
        file: path.display().to_string(),
        message: format!("cannot open: {e}"),
    })
}

/// Reads back the table `file` of `dir` that [`write_table`] wrote; none when the study did not
/// write it (`written` false: a study without the positive control, or without `--heldout`).
pub(crate) fn read_table<T: DeserializeOwned>(
    dir: &Path,
    file: &str,
    written: bool,
) -> Result<Vec<T>, StudyError> {
    if !written {
        return Ok(Vec::new());
    }
    read_rows(open(dir, file)?, &dir.join(file).display().to_string())
}

/// Joins shards: they must share seed, subjects and laps, cover every shard `0..n` once.
pub fn merge(
    parts: Vec<(StudyInfo, StudyResults)>,
) -> Result<(StudyInfo, StudyResults), StudyError> {
    let Some(first) = parts.first().map(|p| p.0.clone()) else {
        return Err(StudyError::Merge("no shards given".into()));
    };
    let n = first.shard.map_or(1, |s| s.1);
    let mut seen = vec![false; n];
    for (info, _) in &parts {
        let differs = info
            .merge_key()
            .into_iter()
            .zip(first.merge_key())
            .find(|(mine, theirs)| mine != theirs);
        if let Some(((name, mine), (_, theirs))) = differs {
            return Err(StudyError::Merge(format!(
                "shard {:?} has {name} {mine}, the first has {theirs}",
                info.shard
            )));
        }
        let (k, m) = info.shard.unwrap_or((0, 1));
        if m != n || k >= n || seen[k] {
            return Err(StudyError::Merge(format!(
                "shard {k}/{m} is repeated or does not belong to a split into {n}"
            )));
        }
        seen[k] = true;
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(StudyError::Merge(format!("shard {k}/{n} is missing")));
    }
    let all = StudyResults::combined(parts.into_iter().map(|(_, r)| r));
    let info = StudyInfo {
        shard: None,
        seconds: 0.0,
        ..first
    };
    Ok((info, all))
}
