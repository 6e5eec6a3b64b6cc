//! Writing data sets: a recorded teaching session, or any frames, as a LeRobot v3.0 data
//! set ([`lerobot`]) that LeRobot's own `LeRobotDataset` loads.
//!
//! **Time is real.** Every tick of a lap is a frame, in order, so `timestamp` is the time
//! since the lap began and grows by exactly one tick (1/fps) from frame to frame; the
//! `under_control` flag says whether the teacher held the stick (the frame is an example)
//! or the robot drove itself. One episode per lap, not per intervention: an intervention
//! lasts a few ticks, too short for the action chunks and history windows LeRobot policies
//! train on, and what the robot did between interventions is the context that explains
//! why the teacher took over. The paper's eq. 3 is also per lap. Whether the teleoperation
//! lap is exported follows the session's learner (`feed_teleop` in `session.json`) unless
//! asked otherwise, so `teach`, `export` and `analyze` count the same examples (the ticks held;
//! see [`crate::input::session`] for `--takeover backfill`).

pub mod lerobot;
pub mod stats;
pub mod synthetic;

use std::path::Path;

use coherence_record::{columns, SessionDir};

use crate::error::AnalyzeError;
use crate::input::{self, session, Request};

/// Frames to write: episodes one after another.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frames {
    /// Frames per second.
    pub fps: u32,
    /// LeRobot's `robot_type`.
    pub robot_type: Option<String>,
    /// Names of the state elements.
    pub state_names: Vec<String>,
    /// Names of the action elements.
    pub action_names: Vec<String>,
    /// Row-major states.
    pub state: Vec<f32>,
    /// Row-major actions.
    pub action: Vec<f32>,
    /// Whether the teacher was in control at each frame (written as `under_control`).
    pub under_control: Option<Vec<bool>>,
    /// Frames of each episode, in order.
    pub episode_len: Vec<usize>,
    /// Task of each episode (into `tasks`).
    pub episode_task: Vec<usize>,
    /// Task sentences.
    pub tasks: Vec<String>,
}

impl Frames {
    /// Frames in all.
    pub fn len(&self) -> usize {
        self.episode_len.iter().sum()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Frames under teacher control (all frames without the flag).
    pub fn examples(&self) -> usize {
        self.under_control
            .as_ref()
            .map_or(self.len(), |u| u.iter().filter(|&&b| b).count())
    }

    /// Seconds from the episode start of frame `r` of an episode, as LeRobot computes it
    /// (`frame_index / fps` in float32).
    pub fn timestamp(&self, r: usize) -> f32 {
        (r as f64 / f64::from(self.fps)) as f32
    }

    /// Checks that the parts agree.
    pub fn check(&self) -> Result<(), AnalyzeError> {
        let n = self.len();
        let bad = |m: String| Err(AnalyzeError::Usage(format!("frames to export: {m}")));
        if self.fps == 0 {
            return bad("fps must be positive".into());
        }
        if n == 0 || self.episode_len.contains(&0) {
            return bad("every episode needs at least one frame".into());
        }
        if self.state.len() != n * self.state_names.len()
            || self.action.len() != n * self.action_names.len()
            || self.under_control.as_ref().is_some_and(|u| u.len() != n)
        {
            return bad("state, action and flag lengths disagree with the frame count".into());
        }
        if self.episode_task.len() != self.episode_len.len()
            || self.episode_task.iter().any(|&t| t >= self.tasks.len())
        {
            return bad("every episode needs a task".into());
        }
        Ok(())
    }
}

/// The frames of the session in `dir`: every tick of each lap (the teleoperation lap as
/// [`session::teleop_included`] says), with the `under_control` flag.
pub fn session_frames(dir: &Path, request: &Request) -> Result<Frames, AnalyzeError> {
    let about = session::about(dir)?;
    let teleop = session::teleop_included(&about, request);
    // The flag is read as a third action column so that it goes through the same checked
    // per-row path as every other value, then split off.
    let mut spec = session::spec(false, teleop);
    spec.actions.push(columns::UNDER_CONTROL.into());
    let examples = SessionDir::new(dir).examples();
    let t = input::read(&examples, &spec)?;
    let da = t.action_dim();
    let mut episode_len = vec![0usize; t.episode_names.len()];
    for w in t.episode.windows(2) {
        if w[1] < w[0] {
            return Err(AnalyzeError::Layout {
                file: examples.display().to_string(),
                message: "laps are not in order".into(),
            });
        }
    }
    for &e in &t.episode {
        episode_len[e as usize] += 1;
    }
    let rows = t.len();
    Ok(Frames {
        fps: session::fps(&about, &SessionDir::new(dir).about())?,
        robot_type: Some("khepera".into()),
        state_names: t.sensor_names.clone(),
        action_names: t.action_names[..da - 1].to_vec(),
        state: t.sensors.iter().map(|&v| v as f32).collect(),
        action: (0..rows)
            .flat_map(|r| t.actions[r * da..r * da + da - 1].iter().map(|&v| v as f32))
            .collect(),
        under_control: Some(
            (0..rows)
                .map(|r| t.actions[r * da + da - 1] == 1.0)
                .collect(),
        ),
        episode_task: vec![0; episode_len.len()],
        episode_len,
        tasks: vec![session::task(&about)],
    })
}
