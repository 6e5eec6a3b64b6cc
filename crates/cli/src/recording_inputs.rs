//! `coherence analyze FILE.mcap`: a recording of `coherence serve` reads as the session folder
//! it belongs to, rebuilt in a scratch folder from the recording alone.

use std::path::PathBuf;

use anyhow::{Context, Result};
use coherence_teach::mcap_record::{config_from_info, read_recording};
use coherence_teach::record;

use crate::io::ScratchDir;

/// The inputs of `coherence analyze` with each `session.mcap` replaced by a session folder
/// (its ticks as `examples.csv`, and `session.json`) inside one scratch folder, which goes
/// when this is dropped or the program is interrupted.
pub struct Inputs {
    /// The inputs to read.
    pub paths: Vec<PathBuf>,
    /// Each stand-in session folder and the recording it came from.
    pub replaced: Vec<(PathBuf, PathBuf)>,
    _scratch: Option<ScratchDir>,
}

impl Inputs {
    /// The name a user knows for `file`: a file of a stand-in folder is named by the
    /// recording it came from.
    pub fn original(&self, file: &str) -> String {
        self.replaced
            .iter()
            .find(|(dir, _)| std::path::Path::new(file).starts_with(dir))
            .map(|(_, mcap)| mcap.display().to_string())
            .unwrap_or_else(|| file.to_string())
    }
}

/// See [`Inputs`].
pub fn replace_recordings(inputs: &[PathBuf]) -> Result<Inputs> {
    let mut out = Inputs {
        paths: Vec::with_capacity(inputs.len()),
        replaced: Vec::new(),
        _scratch: None,
    };
    for (i, file) in inputs.iter().enumerate() {
        if file.extension().is_none_or(|e| e != "mcap") {
            out.paths.push(file.clone());
            continue;
        }
        let bytes =
            std::fs::read(file).with_context(|| format!("{}: cannot read", file.display()))?;
        let rec = read_recording(&bytes).with_context(|| format!("{}", file.display()))?;
        let config = config_from_info(&rec.info).with_context(|| format!("{}", file.display()))?;
        let scratch = match &out._scratch {
            Some(s) => s,
            None => out
                ._scratch
                .insert(ScratchDir::new("coherence-recordings")?),
        };
        let dir = scratch.path().join(format!("recording-{i}"));
        std::fs::create_dir(&dir)
            .with_context(|| format!("{}: cannot create folder", dir.display()))?;
        record::write_atomic(&dir.join("examples.csv"), |w| {
            record::write_ticks(&rec.ticks, w)
        })?;
        let teacher = rec.info.get("teacher").map_or("", String::as_str);
        record::write_session_json(&dir, &config, record::TaughtBy::Person { name: teacher })?;
        out.replaced.push((dir.clone(), file.clone()));
        out.paths.push(dir);
    }
    Ok(out)
}
