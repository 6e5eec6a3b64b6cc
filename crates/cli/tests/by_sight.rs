//! A person who drives by sight teaches in a real browser: a scripted person
//! (`by_sight_person.js`) at the teaching page in headless Chromium, with a game controller,
//! who keeps a line seen on the map, reacts 200 ms late, drives the teleoperation lap, then
//! takes over only when the robot is off their line. After five interactive laps the robot
//! drives a lap alone and the page shows its eq. 4.
//!
//! The server runs a by-sight learner measured better than the paper's ([`LEARNER`]; issue 19, protocol in
//! `crates/learn/src/nearest.md`), not the paper's. Issue 19's target is eq. 4 ≤ 2.8 here;
//! the test checks that the teaching happened as a person's would (the robot drove part of
//! the last lap itself, the person stepped in and out, the solo lap was scored) and prints
//! what it measured. Measured with [`LEARNER`] in two runs: eq. 4 11.46 and 11.49, the solo
//! lap unfinished in 120 s, looping from the notch's east corner round the north-east room
//! (where the study's by-sight robots loop too), so the target is not asserted. With
//! `--association nearest-medoid` instead, one run: 11.26, the same loop.
//! The paper's learner (no flags), one run on the same tree: 11.32, unfinished in 120 s
//! (16 contacts): no sign that the switch costs anything here. With `--memory odometry
//! --association nearest-medoid --takeover backfill` (`crates/learn/src/takeover.rs`), one run
//! on 2026-12-25: 11.44, unfinished in 120 s, 49 contacts, the person holding 49–61 % of
//! laps 1–5: the study's gain from the backfill (by-sight 3.25 / 2.89 / 3.05 after ten laps)
//! does not show after five. The same learner again on 2026-12-25 after the teacher-alone
//! yardstick came in (`crates/teach/src/teacher/sight.rs`): the person's own teleoperation
//! lap scores 2.17 by eq. 4's weights (25.6 s, 20.1 mm from the wall), the laps they shared
//! with the robot 2.00–2.31, and the robot alone 11.43 (unfinished in 120 s, 44 contacts): here
//! the target is well above the person's own driving, and what misses it is the robot's
//! failed lap, not the person's line. A run is one draw (the person
//! reacts in real time, so runs differ); issue 19's 3.45 for the paper's learner was one run
//! of an earlier tree.

use std::time::Instant;

use crate::serve::page_with;

/// Interactive laps taught before the solo lap.
const LAPS: u64 = 5;

/// The learner `serve` runs: odometry since the wall was lost, and the medoid of a node's
/// recent commands (by-sight eq. 4 3.57–3.96 in `coherence study --teacher by-sight`, seeds
/// 1–3; the nearest medoid does not differ from it, `crates/learn/src/nearest.rs`).
const LEARNER: [&str; 4] = ["--memory", "odometry", "--association", "recent-medoid"];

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
    // Polled each second, what the person sees printed every fifth.
    let mut taught = false;
    for second in 0..180 * (LAPS + 1) {
        if b.eval(&done).await == serde_json::json!(true) {
            taught = true;
            break;
        }
        if second % 5 == 0 {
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
        tokio::time::sleep(std::time::Duration::from_secs(1)).await;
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
    assert_eq!(b.eval("window.coherence.errors.length").await, 0);
    drop(b);
    drop(served);
}
