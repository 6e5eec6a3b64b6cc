//! The memory option: a learner driven through a trace tells blind states apart by what it
//! last saw, or by its odometry since then, and with no memory it is the paper's learner to
//! the bit.

use coherence_learn::{Action, Example, Learner, LearnerConfig, Memory, Policy, Trace};

/// Readings 22 mm off a wall on the right (sensors 5–7 see it), else the open's zeros.
fn readings(wall: bool) -> [f64; 8] {
    if wall {
        [0.0, 0.0, 0.0, 0.0, 120.0, 330.0, 200.0, 0.0]
    } else {
        [0.0; 8]
    }
}

const ALONG: Action = Action {
    left: 8.0,
    right: 8.0,
};
const ROUND_THE_CORNER: Action = Action {
    left: 12.0,
    right: 2.0,
};

/// One stretch of a drive: a wall followed, the wall lost at a corner (turned for 10
/// ticks), then the open (driven straight for 90 ticks, long after the memory faded).
fn stretch() -> Vec<([f64; 8], Action)> {
    let mut ticks = vec![(readings(true), ALONG); 30];
    ticks.extend(std::iter::repeat_n((readings(false), ROUND_THE_CORNER), 10));
    ticks.extend(std::iter::repeat_n((readings(false), ALONG), 90));
    ticks
}

/// A learner taught every tick of `laps` stretches through its own memory.
fn taught(memory: Memory, laps: usize) -> Learner {
    let config = LearnerConfig {
        memory,
        ..LearnerConfig::default()
    };
    let mut l = Learner::new(&config).expect("valid config");
    let mut trace = Trace::new(l.memory());
    for _ in 0..laps {
        for (r, action) in stretch() {
            let percept = trace.sense(&r);
            l.learn_percept(&percept, action).expect("finite");
            trace.moved(action);
        }
    }
    l
}

/// What `l` does at each tick of a stretch, driven through a fresh memory.
fn acts(l: &Learner) -> Vec<Action> {
    let mut trace = Trace::new(l.memory());
    stretch()
        .iter()
        .map(|(r, _)| {
            let a = Policy::act(l, &trace.sense(r));
            trace.moved(a);
            a
        })
        .collect()
}

fn turn(a: Action) -> f64 {
    a.left - a.right
}

#[test]
fn the_blind_robot_turns_the_corner_it_just_lost_and_drives_straight_in_the_open() {
    for memory in [Memory::robot(), Memory::Odometry] {
        let l = taught(memory, 5);
        let a = acts(&l);
        // Just past the corner (ticks 31–35) and deep in the open (the last 20 ticks) the
        // readings are the same zeros; only the memory tells them apart.
        let corner: f64 = a[31..36].iter().map(|&x| turn(x)).sum::<f64>() / 5.0;
        let open: f64 = a[110..].iter().map(|&x| turn(x)).sum::<f64>() / 20.0;
        assert!(corner > 6.0, "{memory:?} turns round the corner: {corner}");
        assert!(open.abs() < 3.0, "{memory:?} straight in the open: {open}");
    }
}

#[test]
fn only_the_memory_tells_the_lost_corner_from_the_open() {
    // The same zero readings at both ticks: without memory one state, one action; with the
    // robot's memory or its odometry two states, and the taught corner turn differs from
    // the open's.
    let plain = acts(&taught(Memory::Off, 5));
    assert_eq!(plain[31], plain[120], "the same readings, the same action");
    for memory in [Memory::robot(), Memory::Odometry] {
        let remembering = acts(&taught(memory, 5));
        assert_ne!(
            remembering[31], remembering[120],
            "{memory:?} splits the state"
        );
    }
}

#[test]
fn odometry_widens_the_sensor_map_and_passes_the_readings() {
    let l = taught(Memory::Odometry, 1);
    assert_eq!(l.sensor_map().som().node(0).len(), 11);
    assert_eq!(taught(Memory::Off, 1).sensor_map().som().node(0).len(), 8);
    // While a sensor sees, the percept is the readings and zero odometry: what a learner
    // without memory would be handed.
    let mut trace = Trace::new(Memory::Odometry);
    trace.moved(ALONG);
    assert_eq!(trace.sense(&readings(true)), readings(true).into());
}

#[test]
fn no_memory_is_the_paper_learner_to_the_bit() {
    let plain = {
        let mut l = Learner::new(&LearnerConfig::default()).expect("default");
        for (sensors, action) in stretch() {
            l.learn(&Example { sensors, action }).expect("finite");
        }
        l
    };
    let traced = taught(Memory::Off, 1);
    assert_eq!(traced.memory(), Memory::Off);
    let som = plain.sensor_map().som();
    for k in 0..som.nodes() {
        assert_eq!(som.node(k), traced.sensor_map().som().node(k));
    }
    for (r, _) in stretch() {
        assert_eq!(plain.act(&r), Policy::act(&traced, &r.into()));
    }
}

#[test]
fn a_memory_with_constants_out_of_range_is_refused() {
    let config = LearnerConfig {
        memory: Memory::Trace {
            half_life_ticks: -1.0,
            sees_from: 50.0,
            reset: coherence_learn::memory::Reset::Robot,
        },
        ..LearnerConfig::default()
    };
    let e = Learner::new(&config).expect_err("negative half-life");
    assert!(e.to_string().contains("half_life_ticks = -1"), "{e}");
}

#[test]
fn a_percept_with_non_finite_odometry_is_refused_by_name_and_makes_the_robot_stand_still() {
    let config = LearnerConfig {
        memory: Memory::Odometry,
        ..LearnerConfig::default()
    };
    let mut learner = Learner::new(&config).expect("default config is valid");
    for (sensors, action) in stretch() {
        learner
            .learn(&Example { sensors, action })
            .expect("finite example");
    }
    let lost = coherence_learn::Percept {
        odometry: [0.5, f64::INFINITY, 0.0],
        ..coherence_learn::Percept::from(readings(false))
    };
    let err = learner
        .learn_percept(&lost, Action::default())
        .expect_err("infinite odometry");
    assert!(
        err.to_string().contains("odometry number 2 is inf"),
        "{err}"
    );
    assert_eq!(learner.act_percept(&lost), Action::default());
}
