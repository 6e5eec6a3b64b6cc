//! Recovering a recording cut off before its summary (a crash, a kill, a power cut): every
//! whole tick it holds is written again into a complete file, with summary and indexes, as
//! `mcap recover` would, so that every MCAP reader and tool takes it.

use std::io::Write;

use coherence_learn::guard::catch_quietly;
use serde::Deserialize;

use crate::about::RecordStatus;
use crate::channel::Channel;
use crate::error::RecordError;
use crate::layout::SessionDir;
use crate::read::read_recording;
use crate::tables;
use crate::write::mcap_err;

/// What [`recover`] found and wrote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovered {
    /// Whether the input already ended with its summary and footer.
    pub was_complete: bool,
    /// Whole ticks written (a tick cut in the middle is left out).
    pub ticks: usize,
    /// Messages written.
    pub messages: usize,
    /// The control tick its settings give, seconds (`None` when its settings do not read).
    pub tick_s: Option<f64>,
}

impl Recovered {
    /// What `coherence recover` says of it: the ticks, their duration and messages written
    /// from `source`, and whether it was cut off.
    pub fn describe(&self, source: &str) -> String {
        format!(
            "{} whole ticks ({:.1} s), {} messages from {source}{}",
            self.ticks,
            self.ticks as f64 * self.tick_s.unwrap_or(f64::NAN),
            self.messages,
            if self.was_complete {
                " (it was already complete)"
            } else {
                ", which was cut off before its summary"
            }
        )
    }
}

/// The tick of a per-tick message (the other channels are written whole).
#[derive(Deserialize)]
struct TickOf {
    tick: u64,
}

/// Messages per written chunk: a second of ticks at 10 Hz, as the recorder writes them.
const CHUNK_MESSAGES: usize = 60;

/// Writes the readable part of the recording `bytes` into `out` as a complete MCAP file.
pub fn recover<W: Write>(bytes: &[u8], out: W) -> Result<Recovered, RecordError> {
    // The typed read says which ticks are whole, and refuses what is not a recording.
    let recording = read_recording(bytes)?;
    let last_whole = recording.ticks.last().map(|t| t.tick);
    let damaged = || RecordError::Recording {
        message: "the recording is damaged: the MCAP reader could not make sense of it".into(),
    };
    let mut writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .chunk_size(None)
        .disable_seeking(true)
        .create(mcap::write::NoSeek::new(out))
        .map_err(mcap_err("starting the recovered recording"))?;
    let records = catch_quietly(|| mcap::read::LinearReader::new(bytes))
        .ok_or_else(damaged)?
        .map_err(mcap_err("reading the recording"))?;
    for record in records {
        match record {
            Ok(mcap::records::Record::Metadata(m)) => writer
                .write_metadata(&m)
                .map_err(mcap_err("writing metadata"))?,
            Ok(_) => {}
            // The cut: everything before it stands.
            Err(_) => break,
        }
    }
    let stream = catch_quietly(|| mcap::MessageStream::new(bytes))
        .ok_or_else(damaged)?
        .map_err(mcap_err("reading the recording"))?;
    let mut messages = 0;
    for message in stream {
        let Ok(m) = message else { break };
        let per_tick = matches!(
            Channel::of_topic(&m.channel.topic),
            Some(Channel::Pose | Channel::Ir | Channel::Stick | Channel::Control)
        );
        if per_tick {
            let tick = serde_json::from_slice::<TickOf>(&m.data)
                .map(|t| t.tick)
                .ok();
            if tick.is_none() || tick > last_whole {
                continue;
            }
        }
        writer.write(&m).map_err(mcap_err("writing a message"))?;
        messages += 1;
        if messages % CHUNK_MESSAGES == 0 {
            writer.flush().map_err(mcap_err("writing a chunk"))?;
        }
    }
    writer
        .finish()
        .map_err(mcap_err("finishing the recovered recording"))?;
    Ok(Recovered {
        was_complete: recording.complete,
        ticks: recording.ticks.len(),
        messages,
        tick_s: recording.session().ok().map(|s| s.tick_s),
    })
}

/// Recovers the recording `bytes` into the session folder `out`: a complete `session.mcap`,
/// the three CSV tables and a `session.json` whose status says it was recovered, so that
/// `coherence analyze`, `export` and `replay` read the folder as any other.
pub fn recover_into(bytes: &[u8], out: &SessionDir) -> Result<Recovered, RecordError> {
    let mut whole = Vec::new();
    let got = recover(bytes, &mut whole)?;
    let recording = read_recording(&whole)?;
    tables::write_atomic(&out.mcap(), |w| w.write_all(&whole))?;
    tables::write_all(
        out,
        recording.ticks.iter().cloned(),
        &recording.mqe,
        &recording.laps,
    )?;
    let mut about = recording.session()?.about();
    about.status = Some(RecordStatus::Recovered);
    about.write(out)?;
    Ok(got)
}
