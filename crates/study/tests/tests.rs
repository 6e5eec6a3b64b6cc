//! Table II and merging on hand-made results whose answers are known.

mod findings;
use coherence_learn::NoiseCase;
use coherence_study::protocol::LapRow;
use coherence_study::tables::{merge, StudyInfo};
use coherence_study::{analysis, StudyResults};
use coherence_teach::Behavior;

/// A finished wall-following lap of an expertise-0.5 subject, 10 interventions, 60 s at
/// 20 mm from the wall, no predictions or performance yet.
fn lap_row(subject: usize, case: NoiseCase, lap: u32) -> LapRow {
    LapRow {
        behavior: Behavior::WallFollowing,
        subject,
        expertise: 0.5,
        practising: false,
        case,
        lap,
        interventions: 10,
        examples: 0,
        prediction_sensor: 0.0,
        prediction_action: 0.0,
        lap_time_s: 60.0,
        mean_wall_distance_mm: 20.0,
        collisions: 0,
        finished: true,
        performance: None,
        performance_sd: None,
        solo_finished: (lap > 0).then_some(5),
        solo_finish_share: (lap > 0).then_some(1.0),
        solo_progress: (lap > 0).then_some(1.0),
        solo_capped: (lap > 0).then_some(0),
        censored: (lap > 0).then_some(false),
        next_lap_action_error: None,
    }
}

fn row(
    subject: usize,
    case: NoiseCase,
    lap: u32,
    examples: u32,
    prediction: f64,
    performance: f64,
) -> LapRow {
    LapRow {
        examples,
        prediction_sensor: prediction,
        performance: (lap > 0).then_some(performance),
        performance_sd: (lap > 0).then_some(0.0),
        ..lap_row(subject, case, lap)
    }
}

/// Predictions 5, 3, 2, 4, 1: the rule stops at lap 3 (2 − 4 < 0).
fn results() -> StudyResults {
    let mut laps = Vec::new();
    for case in NoiseCase::ALL {
        laps.push(row(0, case, 0, 100, 0.0, 0.0));
        for (lap, pred) in [(1, 5.0), (2, 3.0), (3, 2.0), (4, 4.0), (5, 1.0)] {
            laps.push(row(
                0,
                case,
                lap,
                100,
                pred,
                if lap == 3 { 2.2 } else { 2.0 },
            ));
        }
    }
    StudyResults {
        laps,
        ..StudyResults::default()
    }
}

#[test]
fn table_2_follows_the_stopping_rule() {
    let outcomes = analysis::stop_outcomes(&results());
    assert_eq!(outcomes.len(), 4);
    assert!(outcomes
        .iter()
        .all(|o| o.stop_lap == 3 && o.examples_at_stop == 300 && o.examples_total == 500));
    let table = analysis::table2(&outcomes);
    let t = &table[0];
    assert_eq!(t.stop_lap.median, 3.0);
    assert!((t.performance.median - 2.2).abs() < 1e-12);
    // (2.2 − 2.0) / 2.0 = 10 % lost; (500 − 300) / 300 = 66.7 % saved.
    assert!((t.performance_lost_pct.median - 10.0).abs() < 1e-9);
    assert!((t.examples_saved_pct.median - 200.0 / 3.0).abs() < 1e-9);
}

fn info(shard: Option<(usize, usize)>) -> StudyInfo {
    StudyInfo {
        seed: 1,
        subjects: 2,
        laps: 5,
        behaviors: vec!["wall-following".into()],
        expertise: (0.2, 1.0),
        starts: 5,
        shard,
        reference: String::new(),
        arena: "paper".into(),
        seconds: 1.0,
        control_switch_lap: None,
        period_examples: None,
        practice: None,
        bound: None,
        relevance: coherence_learn::Relevance::Off,
        memory: coherence_learn::Memory::Off,
        heldout: false,
        association: coherence_learn::Association::default(),
        teacher: coherence_teach::TeacherKind::Band,
        takeover: coherence_learn::Takeover::Off,
    }
}

#[test]
fn shards_of_different_learners_or_teachers_do_not_merge_and_the_error_names_what_differs() {
    type Change = fn(&mut StudyInfo);
    let differing: [(Change, &str); 5] = [
        (
            |i| i.relevance = coherence_learn::Relevance::Smoothness,
            "learner",
        ),
        (|i| i.memory = coherence_learn::Memory::robot(), "learner"),
        (
            |i| i.association = coherence_learn::Association::Vote,
            "learner",
        ),
        (
            |i| i.teacher = coherence_teach::TeacherKind::BySight,
            "teacher by-sight",
        ),
        (
            |i| i.takeover = coherence_learn::Takeover::Backfill { ticks: 5 },
            "takeover Backfill",
        ),
    ];
    for (change, named) in differing {
        let mut other = info(Some((1, 2)));
        change(&mut other);
        let e = merge(vec![(info(Some((0, 2))), results()), (other, results())]);
        let message = e.map(|_| ()).unwrap_err().to_string();
        assert!(message.contains(named), "{message}");
    }
}

#[test]
fn the_report_bound_is_the_built_in_case_2_one_under_the_built_in_weights() {
    let mut i = info(None);
    assert_eq!(
        coherence_study::tables::Bound::for_study(&i),
        None,
        "another reference's weights: no built-in bound"
    );
    let reference = coherence_eval::Reference::builtin().unwrap();
    i.reference = StudyInfo::of(&coherence_study::StudyConfig::quick(reference, 1), 0.0).reference;
    let b = coherence_study::tables::Bound::for_study(&i).unwrap();
    assert_eq!((b.case, b.finished), (2, (5, 5)));
    // What `coherence evolve --case 2` prints for it.
    assert!((b.performance - 1.12).abs() < 0.005, "{}", b.performance);
}

#[test]
fn merge_checks_that_shards_belong_together() {
    let ok = merge(vec![
        (info(Some((1, 2))), results()),
        (info(Some((0, 2))), results()),
    ]);
    assert!(ok.is_ok());
    let e = merge(vec![
        (info(Some((0, 2))), results()),
        (info(Some((0, 2))), results()),
    ])
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert!(e.contains("repeated"), "{e}");
    let mut other = info(Some((1, 2)));
    other.seed = 9;
    let e = merge(vec![(info(Some((0, 2))), results()), (other, results())])
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("seed 9"), "{e}");
    let mut controlled = info(Some((1, 2)));
    controlled.control_switch_lap = Some(3);
    assert!(merge(vec![
        (info(Some((0, 2))), results()),
        (controlled, results())
    ])
    .is_err());
    assert!(merge(Vec::new()).is_err());
}
