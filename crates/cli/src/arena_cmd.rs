//! `coherence arena show`: draws an arena with the robot at its start and its sensor rays.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Subcommand;
use coherence_plot::{Figure, Panel, RobotGlyph, Scene};
use coherence_sim::{sensors, Arena, Robot, SimParams, BODY_RADIUS_MM};
use rand::{rngs::SmallRng, SeedableRng};

#[derive(Subcommand)]
pub enum ArenaCommand {
    /// Draw an arena (built-in name or TOML file) with the robot at its first start pose.
    Show {
        /// `paper`, `square`, `maze`, or a path to an arena TOML file.
        arena: String,
        /// Output image (.png or .svg).
        #[arg(long, default_value = "arena.png")]
        out: PathBuf,
    },
}

pub fn run(c: ArenaCommand) -> Result<()> {
    match c {
        ArenaCommand::Show { arena, out } => {
            let arena = Arena::by_name_or_path(&arena)?;
            save_arena(&arena, &out)?;
            println!("wrote {}", out.display());
            Ok(())
        }
    }
}

/// The arena's walls as plot segments.
pub fn walls_of(arena: &Arena) -> Vec<[(f64, f64); 2]> {
    arena
        .walls()
        .iter()
        .map(|w| [(w.a.x, w.a.y), (w.b.x, w.b.y)])
        .collect()
}

/// A robot glyph at each start pose with its eight sensor rays shaded by the reading.
fn robots_at_starts(arena: &Arena) -> Vec<RobotGlyph> {
    let params = SimParams::default();
    let mut rng = SmallRng::seed_from_u64(0);
    arena
        .starts()
        .iter()
        .enumerate()
        .map(|(i, &pose)| {
            let mut robot = Robot::new(pose, arena);
            let mut readings = [0.0; 8];
            robot.sense(arena, &params, &mut rng, &mut readings);
            let rays = sensors::central_rays(
                arena.walls(),
                pose.position(),
                pose.heading,
                BODY_RADIUS_MM,
                params.sensor.range_mm,
            );
            RobotGlyph {
                x: pose.x,
                y: pose.y,
                heading: pose.heading,
                radius: BODY_RADIUS_MM,
                rays: rays
                    .iter()
                    .zip(readings)
                    .map(|((a, b), r)| ((a.x, a.y), (b.x, b.y), r / sensors::MAX_READING))
                    .collect(),
                // Number the sensors on the first robot only, to keep the picture readable.
                ray_labels: if i == 0 {
                    (1..=8).map(|k| k.to_string()).collect()
                } else {
                    Vec::new()
                },
            }
        })
        .collect()
}

fn save_arena(arena: &Arena, out: &Path) -> Result<()> {
    let scene = Scene {
        title: format!("arena '{}'", arena.name()),
        note: format!(
            "{} walls, {} start poses; rays shaded by IR reading",
            arena.walls().len(),
            arena.starts().len()
        ),
        walls: walls_of(arena),
        robots: robots_at_starts(arena),
        ..Scene::default()
    };
    let mut fig = Figure::single(Panel::Scene(scene));
    fig.panel_size = (900, 700);
    coherence_plot::save(&fig, out).with_context(|| format!("drawing arena '{}'", arena.name()))?;
    Ok(())
}
