//! `report.md`: the run, the findings as holds / does not hold with their numbers, Table II
//! beside the paper's, and the figures.

use std::fmt::Write;

use crate::analysis::censor::{Exclusion, Verdict, MIN_SESSIONS};
use crate::analysis::{table2::paper_row, Finding, Table2Row};
use crate::stats::Summary;
use crate::stopping::StrategyOutcome;
use crate::tables::StudyInfo;

fn s(x: &Summary, digits: usize) -> String {
    format!("{:.d$} [{:.d$}, {:.d$}]", x.median, x.q1, x.q3, d = digits)
}

/// Table II as markdown: ours (median [IQR] over subjects) beside the paper's.
pub fn table2_markdown(table: &[Table2Row]) -> String {
    let mut out = String::from(
        "| case | #laps (ours) | #laps (paper) | performance (ours) | (paper) | % performance lost (ours) | (paper) | % examples saved (ours) | (paper) |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for t in table {
        let p = paper_row(t.case);
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            t.case.number(),
            s(&t.stop_lap, 1),
            p.stop_lap,
            s(&t.performance, 2),
            p.performance,
            s(&t.performance_lost_pct, 1),
            p.performance_lost_pct,
            s(&t.examples_saved_pct, 1),
            p.examples_saved_pct,
        );
    }
    out
}

/// The stopping strategies as markdown: stop lap, % lost and % saved (medians over sessions,
/// savings paying for any look-ahead).
pub fn stopping_markdown(strategies: &[StrategyOutcome]) -> String {
    let mut out = String::from(
        "| strategy | stop lap | % performance lost | % examples saved |\n|---|---|---|---|\n",
    );
    for st in strategies {
        let q =
            |v: &[f64]| crate::stats::summary(v).map_or_else(|| "n/a".to_string(), |x| s(&x, 1));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            st.strategy,
            s(&st.stop_lap, 1),
            q(&st.lost_pct),
            q(&st.saved_pct)
        );
    }
    out
}

/// The whole report; `allows` is the markdown of what cases 2 and 4 allow
/// ([`crate::allows`]).
pub fn report(
    info: &StudyInfo,
    table: &[Table2Row],
    findings: &[Finding],
    (strategies, excluded): (&[StrategyOutcome], &Exclusion),
    robustness: Option<&str>,
    figures: &[String],
    allows: &str,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Quantifying coherence: the study\n");
    let _ = writeln!(
        out,
        "Reproduction of Remy & Howard, *Quantifying Coherence when Learning Behaviors via Teleoperation*, with synthetic teachers.\n"
    );
    let _ = writeln!(out, "## Run\n");
    let _ = writeln!(
        out,
        "- subjects: {} synthetic teachers, expertise ~ U({}, {}), each teaching cases 1–4",
        info.subjects, info.expertise.0, info.expertise.1
    );
    let _ = writeln!(
        out,
        "- behaviours: {}; one teleoperation lap, then {} interactive laps; arena `{}`",
        info.behaviors.join(", "),
        info.laps,
        info.arena
    );
    let _ = writeln!(
        out,
        "- performance (eq. 4): mean over {} evaluation laps from fixed starts; reference: {}",
        info.starts, info.reference
    );
    if let Some(n) = info.period_examples {
        let _ = writeln!(
            out,
            "- profile `learning-curve`: each interactive \"lap\" below is a period of {n} examples (eq. 4 after every {n} examples), not a lap of the arena"
        );
    }
    if let Some(law) = info.practice {
        let _ = writeln!(
            out,
            "- teachers who change: every odd-numbered subject's reaction time and tremor improve lap after lap by the power law of practice (Newell & Rosenbloom 1981; α = {}, Card, Moran & Newell 1983), towards the expert's values; `practising` in `sessions.csv`",
            law.exponent
        );
    }
    if let Some(lap) = info.control_switch_lap {
        let _ = writeln!(
            out,
            "- positive control: each subject also teaches case 1 switching to case 2 at lap {lap}, and case 2 switching to case 1 (`control.csv`)"
        );
    }
    if !info.relevance.is_off() {
        let _ = writeln!(
            out,
            "- learner: relevance `{}` — each sensor scaled by the lag-1 autocorrelation of its teleoperation-lap readings, clamped to [0, 1], before the sensor map (not the paper's learner)",
            info.relevance.name()
        );
    }
    if let coherence_learn::Memory::Trace {
        half_life_ticks,
        sees_from,
        reset,
    } = info.memory
    {
        let blind = match reset {
            coherence_learn::memory::Reset::Sensor => "each sensor reading",
            coherence_learn::memory::Reset::Robot => "while every reading is",
        };
        let _ = writeln!(
            out,
            "- learner: memory `{}` — {blind} under {sees_from}: the larger of the reading and its memory, halving every {half_life_ticks} ticks, before the sensor map (not the paper's learner)",
            info.memory.name().unwrap_or("trace")
        );
    }
    if info.memory == coherence_learn::Memory::Odometry {
        let _ = writeln!(
            out,
            "- learner: memory `odometry` — the distance travelled, the turn made and the side a wall was last seen on since a sensor last saw, from the wheel commands, appended to the sensor map's input (not the paper's learner)"
        );
    }
    if !info.association.is_default() {
        let _ = writeln!(
            out,
            "- learner: association `{}` (not the default recent mean)",
            info.association.name().unwrap_or("from a settings file")
        );
    }
    if let coherence_learn::Takeover::Backfill { ticks } = info.takeover {
        let _ = writeln!(
            out,
            "- learner: takeover `backfill` — at each takeover the robot's own percepts of the {ticks} ticks it drove before it are also taught the teacher's first corrective command (not the paper's learner); `examples`, the stick share and the learning curve's periods count the ticks held, not the extra examples"
        );
    }
    if !info.teacher.is_band() {
        let _ = writeln!(
            out,
            "- teachers: {} (not the study's band teachers)",
            info.teacher.name()
        );
    }
    let _ = writeln!(out, "- seed: {}", info.seed);
    if info.seconds > 0.0 {
        let _ = writeln!(out, "- wall-clock time: {:.1} s", info.seconds);
    }
    let _ = writeln!(out, "\n## Findings of the paper\n");
    let _ = writeln!(
        out,
        "Each claim is judged by a test across subjects or sessions (paired where the data are: per subject, case against case), two-sided at α = {}, with a 95 % bootstrap interval of the median difference. Thresholds are fixed in the code with their reasons.\n",
        crate::analysis::ALPHA
    );
    let _ = writeln!(
        out,
        "Censoring: an evaluation run scored at eq. 4's cap (less than half a lap in the time limit) only says \"failed\"; a lap is censored when most of its runs are, a session when most of its laps are. Tests that rank laps leave censored sessions out and say how many; with fewer than {MIN_SESSIONS} sessions left a verdict is **untestable**. Verdicts resting on censored laps say so.\n"
    );
    for f in findings {
        let _ = writeln!(
            out,
            "- **{}** — {}. {}\n  *Censoring:* {}\n  *Reading:* {}",
            f.verdict.text(),
            f.claim,
            f.evidence,
            if f.censoring.is_empty() {
                "does not rest on eq. 4"
            } else {
                &f.censoring
            },
            f.reading
        );
    }
    let untestable: Vec<&str> = findings
        .iter()
        .filter(|f| f.verdict == Verdict::Untestable)
        .map(|f| f.claim.as_str())
        .collect();
    let partly: Vec<&str> = findings
        .iter()
        .filter(|f| f.verdict != Verdict::Untestable && f.censoring.contains("untestable"))
        .map(|f| f.claim.as_str())
        .collect();
    let list = |v: &[&str]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join("; ")
        }
    };
    let _ = writeln!(
        out,
        "\nUntestable verdicts: {}. Verdicts judged on the testable cases only: {}.",
        list(&untestable),
        list(&partly)
    );
    let _ = writeln!(out, "\n## Stopping rule against baselines\n");
    let _ = writeln!(
        out,
        "Median [IQR] over sessions. Savings count every lap a strategy must see: the paper's rule decides at lap j only after lap j + 1. `oracle` stops at the best measured lap (unknowable while teaching); `settled coherence` is ours: the first lap j ≥ 2 whose prediction is under half of lap 1's; `paper rule per example` applies the paper's rule to eq. 3 divided by the lap's examples. Sessions: {}.\n",
        excluded.text()
    );
    out.push_str(&stopping_markdown(strategies));
    if let Some(table) = robustness {
        let _ = writeln!(out, "\n## Robustness over settings\n");
        let _ = writeln!(
            out,
            "Wall following only, the same subjects and seed; each column changes one thing from the base (`coherence study --sweep`). ✓: the finding holds by the same test as above; ?: untestable there (too few uncensored sessions).\n"
        );
        out.push_str(table);
    }
    out.push_str(allows);
    let _ = writeln!(
        out,
        "\n## Table II — effect of applying the stopping rule\n"
    );
    let _ = writeln!(
        out,
        "Stop at lap j > 1 if prediction_j − prediction_{{j+1}} < 0 (both maps' eq. 3). Ours: median [interquartile range] over subjects.\n"
    );
    out.push_str(&table2_markdown(table));
    let _ = writeln!(out, "\n## Figures\n");
    for f in figures {
        let _ = writeln!(out, "![{f}]({f}.png)\n");
    }
    out
}
