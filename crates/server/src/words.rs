//! Incoherent regions in words a teacher understands: where the robot was (which sides the
//! sensors saw a wall on) and how the teacher's commands there disagreed.

use coherence_learn::Region;

/// A scaled reading (0–1) above this means a wall is in sight on that side: 0.2 is about
/// 200 of 1023, a wall at roughly two thirds of the sensors' 50 mm range.
const SEEN: f64 = 0.2;

/// Describes a sensor node's prototype (eight readings scaled to 0–1, sensors 1–8).
pub fn situation(prototype: &[f64]) -> String {
    let side = |ix: &[usize]| {
        ix.iter()
            .map(|&i| prototype.get(i).copied().unwrap_or(0.0))
            .fold(0.0, f64::max)
            > SEEN
    };
    let mut seen = Vec::new();
    if side(&[2, 3]) {
        seen.push("ahead");
    }
    if side(&[4, 5]) {
        seen.push("on the right");
    }
    if side(&[0, 1]) {
        seen.push("on the left");
    }
    if side(&[6, 7]) {
        seen.push("behind");
    }
    match seen.as_slice() {
        [] => "is in the open (no wall in sensor range)".to_string(),
        [one] => format!("has a wall {one}"),
        [init @ .., last] => format!("has walls {} and {last}", init.join(", ")),
    }
}

/// What a mean command (left, right wheel, Khepera units) does.
pub fn motion(mean: &[f64]) -> &'static str {
    let (l, r) = (
        mean.first().copied().unwrap_or(0.0),
        mean.get(1).copied().unwrap_or(0.0),
    );
    let (forward, turn) = ((l + r) / 2.0, (r - l) / 2.0);
    match (forward > 3.0, forward < -3.0, turn > 3.0, turn < -3.0) {
        (true, _, true, _) => "going forward while turning left",
        (true, _, _, true) => "going forward while turning right",
        (true, ..) => "going straight ahead",
        (_, true, ..) => "backing up",
        (_, _, true, _) => "turning left on the spot",
        (_, _, _, true) => "turning right on the spot",
        _ => "nearly stopped",
    }
}

/// One sentence for `region` whose sensor prototype is `prototype`.
pub fn describe(region: &Region, prototype: &[f64]) -> String {
    format!(
        "When the robot {}, your {} commands differ by about {:.0} of 20 speed units \
         (on average {}). Try to do the same thing each time you see this situation.",
        situation(prototype),
        region.examples,
        region.spread,
        motion(&region.mean_action),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_sides_and_the_motion() {
        let mut p = [0.0; 8];
        assert_eq!(situation(&p), "is in the open (no wall in sensor range)");
        p[4] = 0.6;
        assert_eq!(situation(&p), "has a wall on the right");
        p[2] = 0.9;
        assert_eq!(situation(&p), "has walls ahead and on the right");
        assert_eq!(motion(&[10.0, 20.0]), "going forward while turning left");
        assert_eq!(motion(&[-10.0, 10.0]), "turning left on the spot");
        assert_eq!(motion(&[0.0, 0.0]), "nearly stopped");
    }
}
