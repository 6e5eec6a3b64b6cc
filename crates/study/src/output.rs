//! The study's output folder: which files a study writes into it, and reading a shard's raw
//! tables back so that `coherence merge` joins shards through the same layout.
//!
//! Every file is written whole or not at all; the folder itself (staging, replacing an
//! earlier output) is the caller's.

use std::path::Path;

use coherence_files::write_atomic;
use coherence_sim::Arena;

use crate::error::StudyError;
use crate::protocol::StudyResults;
use crate::tables::{self, StudyInfo};
use crate::{allows, analysis, figures, report, stopping};

/// Writes `results` into `dir`: the study's description and raw tables, and for a whole
/// study (`shard: None` in `info`) Table II, the findings, the figures and the report, with
/// the robustness table of a sweep if one ran.
pub fn write_dir(
    dir: &Path,
    info: &StudyInfo,
    results: &StudyResults,
    arena: &Arena,
    robustness: Option<&str>,
) -> Result<(), StudyError> {
    write_atomic(&dir.join("study.json"), |w| {
        serde_json::to_writer_pretty(w, info)
    })?;
    tables::write_table(dir, "sessions.csv", &results.laps)?;
    if info.control_switch_lap.is_some() {
        tables::write_table(dir, "control.csv", &results.control)?;
    }
    if info.heldout {
        tables::write_table(dir, "heldout.csv", &results.heldout)?;
        tables::write_table(dir, "teacher.csv", &results.teacher)?;
    }
    tables::write_table(dir, "mqe.csv", &results.mqe)?;
    tables::write_table(dir, "paths.csv", &results.paths)?;
    if info.shard.is_some() {
        return Ok(());
    }
    let table = analysis::table2(&analysis::stop_outcomes(results));
    let mut findings = analysis::findings(results);
    if let Some(lap) = info.control_switch_lap {
        findings.extend(analysis::positive_control(results, lap));
    }
    let (strategies, excluded) = stopping::compare(results, info.seed);
    write_atomic(&dir.join("table2.csv"), |w| {
        analysis::write_table2_csv(&table, w)
    })?;
    write_atomic(&dir.join("table2.md"), |w| {
        w.write_all(report::table2_markdown(&table).as_bytes())
    })?;
    write_atomic(&dir.join("findings.json"), |w| {
        serde_json::to_writer_pretty(w, &findings)
    })?;
    let figs = figures::all(results, arena);
    for (name, fig) in &figs {
        for ext in ["png", "svg"] {
            coherence_plot::save(fig, &dir.join(format!("{name}.{ext}")))?;
        }
    }
    let names: Vec<String> = figs.iter().map(|(n, _)| n.clone()).collect();
    write_atomic(&dir.join("report.md"), |w| {
        w.write_all(
            report::report(
                info,
                &table,
                &findings,
                (&strategies, &excluded),
                robustness,
                &names,
                &allows::markdown(info, results),
            )
            .as_bytes(),
        )
    })?;
    Ok(())
}

/// Reads back what [`write_dir`] wrote into `dir`: the description and the raw tables.
pub fn read_dir(dir: &Path) -> Result<(StudyInfo, StudyResults), StudyError> {
    let info: StudyInfo =
        serde_json::from_reader(tables::open(dir, "study.json")?).map_err(|e| {
            StudyError::Table {
                file: dir.join("study.json").display().to_string(),
                message: format!("not a study description: {e}"),
            }
        })?;
    let results = StudyResults {
        laps: tables::read_table(dir, "sessions.csv", true)?,
        control: tables::read_table(dir, "control.csv", info.control_switch_lap.is_some())?,
        mqe: tables::read_table(dir, "mqe.csv", true)?,
        paths: tables::read_table(dir, "paths.csv", true)?,
        heldout: tables::read_table(dir, "heldout.csv", info.heldout)?,
        teacher: tables::read_table(dir, "teacher.csv", info.heldout)?,
    };
    Ok((info, results))
}
