//! The paper's qualitative findings, reproduced with synthetic teachers over several seeds.

use coherence_learn::NoiseCase;
use coherence_teach::{
    preset, run_session, Behavior, Driver, Session, SessionConfig, Solo, SyntheticTeacher,
};

const SEEDS: [u64; 4] = [1, 2, 3, 4];

fn session(case: NoiseCase, seed: u64, expertise: f64) -> Session {
    let config = SessionConfig::new(Behavior::WallFollowing, case, seed);
    let mut teacher = SyntheticTeacher::new(Behavior::WallFollowing, expertise);
    run_session(&config, &mut teacher, &mut |_, _| {}).expect("session runs")
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// For an expert in case 1, averaged over seeds (one lap is noisy): the teacher drives less
/// (fewer examples) by laps 9–10 than in laps 1–2, intervenes less than while teleoperating,
/// and the learned robot then laps alone. Interventions from laps 1–2 to 9–10 are printed but
/// not asserted: with an expert they plateau after the first lap (see the closing note of
/// the issue that introduced this test).
#[test]
fn expert_case_1_teaches_less_over_time_and_the_robot_then_laps_alone() {
    let mut solo_done = 0;
    let n = SEEDS.len() as f64;
    let (mut teleop, mut iv_early, mut iv_late, mut ex_early, mut ex_late) =
        (0.0, 0.0, 0.0, 0.0, 0.0);
    for seed in SEEDS {
        let s = session(NoiseCase::Case1, seed, preset::EXPERT);
        let pair = |f: &dyn Fn(&coherence_teach::LapRecord) -> u32, a: usize, b: usize| {
            f64::from(f(&s.laps[a]) + f(&s.laps[b])) / 2.0
        };
        teleop += f64::from(s.laps[0].interventions) / n;
        iv_early += pair(&|l| l.interventions, 1, 2) / n;
        iv_late += pair(&|l| l.interventions, 9, 10) / n;
        ex_early += pair(&|l| l.examples, 1, 2) / n;
        ex_late += pair(&|l| l.examples, 9, 10) / n;
        let c = &s.config;
        let solo = Solo {
            behavior: c.behavior,
            arena: &c.arena,
            sim: &c.sim.validate().expect("the session ran with it"),
            noise: &coherence_learn::Noise::new(c.case, c.noise.clone()).unwrap(),
            limit_s: 120.0,
        };
        let run = solo.run(Driver::Learned(&s.learner), c.arena.starts()[0], seed);
        eprintln!(
            "seed {seed}: solo lap finished {} in {:.1} s, clearance {:.1} mm",
            run.finished, run.time_s, run.mean_wall_distance_mm
        );
        solo_done += usize::from(run.finished);
    }
    eprintln!(
        "mean interventions: teleoperation lap {teleop}, laps 1-2 {iv_early}, laps 9-10 {iv_late}"
    );
    eprintln!("mean examples per lap: laps 1-2 {ex_early}, laps 9-10 {ex_late}");
    assert!(
        ex_late < ex_early,
        "the teacher did not drive less: {ex_early} → {ex_late} examples per lap"
    );
    assert!(
        iv_late < teleop,
        "no fewer interventions than teleoperating: {teleop} → {iv_late}"
    );
    assert!(
        solo_done >= 3,
        "the learned robot lapped alone for only {solo_done} of {} seeds",
        SEEDS.len()
    );
}

#[test]
fn sensor_noise_needs_more_interventions_and_keeps_the_sensor_mqe_rising() {
    let (mut iv, mut rise) = ([0.0f64; 4], [0.0f64; 4]);
    for seed in SEEDS {
        for case in NoiseCase::ALL {
            let s = session(case, seed, preset::INTERMEDIATE);
            let i = usize::from(case.number() - 1);
            iv[i] +=
                mean(s.laps[1..].iter().map(|l| f64::from(l.interventions))) / SEEDS.len() as f64;
            // Rise of the sensor map's MQE over laps 2–10.
            let pts = s.monitor.points();
            let at = |lap: u32, last: bool| {
                let mut it = pts.iter().filter(|p| p.lap == lap).map(|p| p.mqe_sensor);
                if last {
                    it.next_back()
                } else {
                    it.next()
                }
            };
            let (a, b) = (at(2, false).unwrap_or(0.0), at(10, true).unwrap_or(0.0));
            rise[i] += (b - a) / SEEDS.len() as f64;
        }
    }
    eprintln!("mean interventions per lap by case: {iv:?}");
    eprintln!("sensor-MQE rise over laps 2-10 by case: {rise:?}");
    assert!(
        iv[1] > iv[0],
        "case 2 should need more interventions than case 1: {iv:?}"
    );
    assert!(
        iv[3] > iv[0],
        "case 4 should need more interventions than case 1: {iv:?}"
    );
    assert!(
        rise[1] > rise[0],
        "case 2's sensor MQE should rise more than case 1's: {rise:?}"
    );
}
