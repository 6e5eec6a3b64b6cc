//! Each malformed arena gets an error naming the place and the problem, never a panic.

use coherence_sim::{Arena, ArenaError};

const BOX: &str = "outer = [[0, 0], [500, 0], [500, 500], [0, 500], [0, 0]]\n";
const START: &str = "\n[[start]]\nx = 250.0\ny = 250.0\nheading_deg = 0.0\n";

fn err(text: &str) -> String {
    match Arena::from_toml_str(text, "t.toml") {
        Ok(_) => panic!("accepted a bad arena:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn good_box_loads() {
    assert!(Arena::from_toml_str(&format!("{BOX}{START}"), "t.toml").is_ok());
}

#[test]
fn bad_toml_names_the_line() {
    let e = err("outer = [[0, 0], [500, 0]\n[[start]]\nx = \n");
    assert!(e.starts_with("t.toml: line "), "{e}");
}

#[test]
fn wrong_field_type_names_the_line() {
    let e = err(&format!(
        "{BOX}\n[[start]]\nx = \"left\"\ny = 1.0\nheading_deg = 0.0\n"
    ));
    assert!(e.contains("line 4"), "{e}");
}

#[test]
fn open_polygon() {
    let e = err(&format!(
        "outer = [[0, 0], [500, 0], [500, 500], [0, 500]]\n{START}"
    ));
    assert!(e.contains("t.toml:1: outer is open"), "{e}");
}

#[test]
fn zero_length_wall() {
    let e = err(&format!(
        "outer = [[0, 0], [500, 0], [500, 0], [500, 500], [0, 500], [0, 0]]\n{START}"
    ));
    assert!(e.contains("wall 2 of outer has zero length"), "{e}");
}

#[test]
fn self_intersection() {
    let e = err(&format!(
        "outer = [[0, 0], [500, 500], [500, 0], [0, 500], [0, 0]]\n{START}"
    ));
    assert!(e.contains("walls intersect: wall 1 of outer"), "{e}");
}

#[test]
fn obstacle_crossing_the_boundary() {
    let e = err(&format!(
        "{BOX}\n[[obstacle]]\npoints = [[400, 100], [600, 100], [600, 200], [400, 200], [400, 100]]\n{START}"
    ));
    assert!(e.contains("of obstacle 1 (line 3)"), "{e}");
}

#[test]
fn obstacle_outside_the_boundary() {
    let e = err(&format!(
        "{BOX}\n[[obstacle]]\npoints = [[600, 100], [700, 100], [700, 200], [600, 200], [600, 100]]\n{START}"
    ));
    assert!(e.contains("t.toml:3: obstacle 1 lies outside"), "{e}");
}

#[test]
fn too_few_corners() {
    let e = err(&format!("outer = [[0, 0], [500, 0], [0, 0]]\n{START}"));
    assert!(e.contains("outer has 2 corners"), "{e}");
}

#[test]
fn start_inside_a_wall() {
    let e = err(&format!(
        "{BOX}\n[[start]]\nx = 10.0\ny = 250.0\nheading_deg = 0.0\n"
    ));
    assert!(
        e.contains("t.toml:3: start 1 at (10, 250) puts the robot inside a wall"),
        "{e}"
    );
}

#[test]
fn start_outside_the_arena() {
    let e = err(&format!(
        "{BOX}\n[[start]]\nx = 900.0\ny = 250.0\nheading_deg = 0.0\n"
    ));
    assert!(e.contains("outside the free space"), "{e}");
}

#[test]
fn missing_start() {
    assert!(err(BOX).contains("at least one [[start]]"));
}

#[test]
fn unknown_field_is_rejected() {
    let e = err(&format!("{BOX}walls = 3\n{START}"));
    assert!(e.contains("unknown field `walls`"), "{e}");
}

#[test]
fn missing_file_names_the_path() {
    match Arena::by_name_or_path("no/such/arena.toml") {
        Err(ArenaError::Unknown(name, builtins)) => {
            assert_eq!(name, "no/such/arena.toml");
            assert!(builtins.contains("paper"));
        }
        other => panic!("unexpected: {other:?}"),
    }
}

#[test]
fn file_errors_carry_the_file_name() {
    let dir = std::env::temp_dir().join(format!("coherence-sim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("open.toml");
    std::fs::write(
        &path,
        format!("outer = [[0, 0], [500, 0], [500, 500]]\n{START}"),
    )
    .unwrap();
    let e = Arena::from_file(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("open.toml:1: outer"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn nan_center_is_refused_with_its_line() {
    let e = err(&format!("center = [nan, 310.0]\n{BOX}{START}"));
    assert!(e.starts_with("t.toml:1: center = [NaN, 310]"), "{e}");
}

#[test]
fn center_outside_the_boundary_is_refused() {
    let e = err(&format!("{BOX}center = [900.0, 250.0]\n{START}"));
    assert!(e.contains("center = [900, 250]"), "{e}");
    assert!(e.contains("inside the outer boundary"), "{e}");
}

#[test]
fn a_start_facing_against_the_laps_is_refused_with_the_way_out() {
    // At the bottom of the box heading west: clockwise around the centre.
    let west = "\n[[start]]\nx = 250.0\ny = 60.0\nheading_deg = 180.0\n";
    let e = err(&format!("{BOX}{west}"));
    assert!(e.contains("t.toml:3: start 1"), "{e}");
    assert!(e.contains("driven counter-clockwise"), "{e}");
    assert!(e.contains("direction = \"clockwise\""), "{e}");
    let cw = Arena::from_toml_str(&format!("direction = \"clockwise\"\n{BOX}{west}"), "t.toml");
    assert_eq!(
        cw.map(|a| a.direction()).ok(),
        Some(coherence_sim::Direction::Clockwise)
    );
    let e = err(&format!("direction = \"sideways\"\n{BOX}{START}"));
    assert!(
        e.contains("line 1") && e.contains("counter-clockwise"),
        "{e}"
    );
}
