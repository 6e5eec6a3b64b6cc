//! A person who drives by sight teaches in a real browser: a scripted person
//! (`by_sight_person.js`) at the teaching page in headless Chromium, with a game controller,
//! who keeps a line seen on the map, reacts 200 ms late, drives the teleoperation lap, then
//! takes over only when the robot is off their line. After five interactive laps the robot
//! drives a lap alone and the page shows its eq. 4.
//!
//! The server runs the by-sight learner of [`LEARNER`] (issue 19; protocols in
//! `crates/learn/src/nearest.md` and `takeover.md`), not the paper's. Issue 19's target is
//! eq. 4 ≤ 2.8 here. The test checks that the teaching happened as a person's would (the robot
//! drove part of the last lap itself, the person stepped in and out), that the robot finishes
//! its lap alone and the page scores it, and prints each lap's eq. 4 as driven (the teleoperation lap is the person
//! alone: 2.17, 25.6 s at 20.1 mm from the wall) and the solo lap's.
//!
//! Measured with [`LEARNER`] on 2026-12-25, eight runs, the teaching laps the same in all (the
//! person holding 55–64 % of laps 1–5), the robot finishing alone in all. While the test
//! polled for the end of lap 5 once a second, the robot learned up to a second of lap 6 before
//! it was let go, and the load moved that moment: eq. 4 **2.51** (22.7 s, 29.1 mm, 3 contacts)
//! twice on a quiet machine, 3.46 (47.0 s, 10 contacts) three times beside two processes that
//! kept both cores busy. Polled every tick, as now: 3.09 (31.5 s, 5 contacts) twice quiet and
//! 2.97 once under load. Issue 19's ≤ 2.8 is met in two of the eight, and not in the three of
//! the repeatable protocol; finishing, in all eight, is what the test asserts.
//!
//! Earlier learners, one or two runs each, all unfinished in 120 s, looping from the notch's
//! east corner round the north-east room: the paper's 11.32; `--memory odometry` with
//! `--association recent-medoid` 11.46 and 11.49; with the nearest medoid of 25 (its value
//! then) 11.26, and with the backfill added 11.44 and 11.43. What the 5 nearest change is in
//! `crates/learn/src/nearest.rs`.

use std::time::Instant;

use crate::serve::page_with;

/// Interactive laps taught before the solo lap.
const LAPS: u64 = 5;

/// The learner `serve` runs: odometry since the wall was lost, the medoid of the 5 examples
/// nearest the percept, and at each takeover the robot's own last 5 percepts taught the first
/// corrective command.
const LEARNER: [&str; 6] = [
    "--memory",
    "odometry",
    "--association",
    "nearest-medoid",
    "--takeover",
    "backfill",
];

#[test]
fn a_person_who_drives_by_sight_teaches_five_laps_and_the_robot_drives_alone() {
    crate::common::runtime().block_on(teach_by_sight());
}

async fn teach_by_sight() {
    let (_dir, served, mut b) = page_with("by-sight", &LEARNER).await;
    assert_eq!(
        b.eval(include_str!("by_sight_person.js")).await,
        serde_json::json!(true)
    );
    let started = Instant::now();
    b.click("b-teleop").await;
    // A lap takes about half a minute at 10 Hz; one that is not done in three minutes has
    // hit the session's time limit per lap (120 s) anyway.
    let done = format!("(window.coherence.lastLap?.lap ?? -1) >= {LAPS}");
    // Polled every tick (0.1 s), so that the robot is let drive alone at most a tick or two
    // after lap 5 ends, before it learns more of lap 6; what the person sees printed every 5 s.
    let mut taught = false;
    for poll in 0..1800 * (LAPS + 1) {
        if b.eval(&done).await == serde_json::json!(true) {
            taught = true;
            break;
        }
        if poll % 50 == 0 {
            let seen = b
                .eval(
                    "JSON.stringify({lap: window.coherence.lastTick?.lap, pose: \
                     window.coherence.lastTick?.pose.map(v => Math.round(v)), \
                     off_line_mm: Math.round(window.person.error_mm), \
                     holding: window.person.holding})",
                )
                .await;
            println!("{}", seen.as_str().unwrap_or_default());
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    assert!(
        taught,
        "the teleoperation lap and {LAPS} interactive laps are taught: {}",
        b.eval("JSON.stringify(window.person)").await
    );
    let taught_s = started.elapsed().as_secs_f64();
    b.click("b-solo").await;
    assert!(b.wait_until("window.coherence.solo !== null", 60).await);
    let solo = b.eval("window.coherence.solo").await;
    let laps = b.eval("window.person.laps").await;
    let takeovers = b.eval("window.person.takeovers").await;
    let tick_s = b.eval("window.coherence.hello.tick_s").await.as_f64();
    let laps = laps.as_array().cloned().unwrap_or_default();
    let share = |lap: &serde_json::Value| {
        lap["examples"].as_f64().unwrap_or(f64::NAN) * tick_s.unwrap_or(f64::NAN)
            / lap["lap_time_s"].as_f64().unwrap_or(f64::NAN)
    };
    // Each lap as driven, scored by eq. 4's weights: the teleoperation lap is the person
    // alone, the yardstick of what imitating them can reach (one lap from one start, where
    // the solo score is a lap from the same start).
    let weights = coherence_eval::Reference::builtin()
        .expect("the built-in reference loads")
        .weights;
    for lap in &laps {
        let (t, d) = (
            lap["lap_time_s"].as_f64().unwrap_or(f64::NAN),
            lap["mean_wall_distance_mm"].as_f64().unwrap_or(f64::NAN),
        );
        println!(
            "lap {}: {t:.1} s, {d:.1} mm from the wall (eq. 4 as driven {:.2}), {} examples ({:.0} % held), {} interventions, {} contacts",
            lap["lap"],
            weights.score(d, t),
            lap["examples"],
            100.0 * share(lap),
            lap["interventions"],
            lap["collisions"]
        );
    }
    // The solo lap without its path (1 200 points when it loops until the time limit).
    let mut summary = solo.clone();
    if let Some(o) = summary.as_object_mut() {
        o.remove("path");
    }
    println!(
        "taught in {taught_s:.0} s; {takeovers} take-overs after the teleoperation lap; alone: \
         {summary}"
    );
    let last = laps
        .iter()
        .find(|l| l["lap"] == LAPS)
        .expect("the last taught lap was seen");
    assert!(
        takeovers.as_u64().unwrap_or(0) >= 1,
        "the person stepped in"
    );
    assert!(
        share(last) < 1.0,
        "the robot drove part of lap {LAPS} itself: {last}"
    );
    assert!(
        solo["performance"].as_f64().is_some_and(|p| p > 0.0),
        "the solo lap is scored: {solo}"
    );
    assert_eq!(
        solo["finished"],
        serde_json::json!(true),
        "taught five laps by a person who drives by sight, the robot finishes its lap alone: {summary}"
    );
    assert_eq!(b.eval("window.coherence.errors.length").await, 0);
    drop(b);
    drop(served);
}
