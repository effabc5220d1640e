//! Obstacles on the ground and the feet's clearance from them: a planned
//! sole must not land on one, and a swinging sole must pass above it.

use crate::footstep::polygon_gap;
use crate::plan::{Phase, PhaseKind, WalkingPlan};
use crate::se2::Se2;
use nalgebra::{Vector2, Vector3};
use serde::Deserialize;
use thiserror::Error;

/// A box on the ground: `size` = (x, y, z) extent in its own frame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    pub name: String,
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub center: [f64; 2],
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub size: [f64; 3],
    #[serde(default)]
    pub yaw: f64,
    /// The path generator plans a step over it (low obstacles only).
    #[serde(default)]
    pub step_over: bool,
}

impl Obstacle {
    /// The box's outline on the ground, counter-clockwise.
    pub fn footprint(&self) -> [Vector2<f64>; 4] {
        let frame = Se2::new(self.center[0], self.center[1], self.yaw);
        let (hx, hy) = (self.size[0] / 2.0, self.size[1] / 2.0);
        [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)].map(|(x, y)| frame.transform_point(Vector2::new(x, y)))
    }

    /// The same box seen from another frame: `to` maps this box's frame
    /// into that one.
    pub fn transformed(&self, to: &Se2) -> Obstacle {
        let pose = to.compose(&Se2::new(self.center[0], self.center[1], self.yaw));
        Obstacle {
            center: [pose.x, pose.y],
            yaw: pose.theta,
            ..self.clone()
        }
    }

    pub fn height(&self) -> f64 {
        self.size[2]
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ClearanceError {
    #[error("footstep {step} ({side} foot at x = {x:.3}, y = {y:.3}) lands on obstacle '{obstacle}'")]
    LandsOn {
        step: usize,
        side: &'static str,
        x: f64,
        y: f64,
        obstacle: String,
    },
    #[error("footstep {step} ({side} foot at x = {x:.3}, y = {y:.3}) lands {gap:.3} m from obstacle '{obstacle}', inside the {margin:.3} m the localization's uncertainty needs")]
    TooNear {
        step: usize,
        side: &'static str,
        x: f64,
        y: f64,
        obstacle: String,
        gap: f64,
        margin: f64,
    },
    #[error("the swing to footstep {step} passes through obstacle '{obstacle}': the sole is {z:.3} m above the ground over it at t = {t:.2} s, and it is {height:.3} m tall (a step over needs `step_over = true` and a swing higher than the obstacle)")]
    SwingHits {
        step: usize,
        obstacle: String,
        z: f64,
        height: f64,
        t: f64,
    },
}

/// Samples per swing for the clearance check: 2 mm of travel at 0.2 m steps.
const SWING_SAMPLES: usize = 100;

/// Checks every footstep from `from` on, and every swing landing there,
/// against the obstacles; the footsteps in `guarded` (and their swings) keep
/// `margin` from them.
pub fn check_clearance(
    plan: &WalkingPlan,
    obstacles: &[Obstacle],
    from: usize,
    guarded: std::ops::Range<usize>,
    margin: f64,
) -> Result<(), ClearanceError> {
    if obstacles.is_empty() {
        return Ok(());
    }
    let prints: Vec<[Vector2<f64>; 4]> = obstacles.iter().map(Obstacle::footprint).collect();
    let outline = plan.sole.outline();
    for (i, f) in plan.footsteps.iter().enumerate().skip(from) {
        let sole = outline.corners(f.side, &f.pose);
        let need = if guarded.contains(&i) { margin } else { 0.0 };
        for (o, print) in obstacles.iter().zip(&prints) {
            let gap = polygon_gap(&sole, print);
            if gap < 0.0 {
                return Err(ClearanceError::LandsOn {
                    step: i,
                    side: f.side.name(),
                    x: f.pose.x,
                    y: f.pose.y,
                    obstacle: o.name.clone(),
                });
            }
            if gap < need {
                return Err(ClearanceError::TooNear {
                    step: i,
                    side: f.side.name(),
                    x: f.pose.x,
                    y: f.pose.y,
                    obstacle: o.name.clone(),
                    gap,
                    margin,
                });
            }
        }
    }
    for phase in plan
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::SingleSupport && p.step >= from)
    {
        let need = if guarded.contains(&phase.step) { margin } else { 0.0 };
        for (t, corners, z) in swing_soles(plan, *phase) {
            for (o, print) in obstacles.iter().zip(&prints) {
                if z < o.height() && polygon_gap(&corners, print) < need {
                    return Err(ClearanceError::SwingHits {
                        step: phase.step,
                        obstacle: o.name.clone(),
                        z,
                        height: o.height(),
                        t,
                    });
                }
            }
        }
    }
    Ok(())
}

/// The swing's sole at `SWING_SAMPLES` + 1 instants: (time, its outline's
/// corners on the ground, the height of its lowest corner).
fn swing_soles(plan: &WalkingPlan, phase: Phase) -> impl Iterator<Item = (f64, [Vector2<f64>; 4], f64)> + '_ {
    let swing = plan.swing_of(&phase);
    let side = plan.footsteps[phase.step].side;
    let outline = plan.sole.outline();
    let (t0, t1) = (phase.t0, phase.t1);
    (0..=SWING_SAMPLES).map(move |k| {
        let t = t0 + (t1 - t0) * k as f64 / SWING_SAMPLES as f64;
        let pose = swing.eval(t).pose;
        let flat = Se2::from_se3(&pose);
        let corners = outline.corners(side, &flat);
        // The lowest corner of the (possibly tilted) sole.
        let z = corners
            .iter()
            .map(|c| {
                let local = flat.inverse().transform_point(*c);
                pose.transform_point(&Vector3::new(local.x, local.y, 0.0)).z
            })
            .fold(f64::INFINITY, f64::min);
        (t, corners, z)
    })
}

/// How near footstep `step` comes to one obstacle, m: its landed sole's gap,
/// or its swing's while the sole is lower than the obstacle's top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    pub step: usize,
    pub obstacle: usize,
    pub gap: f64,
}

/// The gap of each footstep in `steps` to each obstacle, step-major.
pub fn gaps(plan: &WalkingPlan, obstacles: &[Obstacle], steps: std::ops::Range<usize>) -> Vec<Gap> {
    let prints: Vec<[Vector2<f64>; 4]> = obstacles.iter().map(Obstacle::footprint).collect();
    let outline = plan.sole.outline();
    let mut out = Vec::with_capacity(steps.len() * obstacles.len());
    for step in steps.filter(|&i| i < plan.footsteps.len()) {
        let f = &plan.footsteps[step];
        let sole = outline.corners(f.side, &f.pose);
        let first = out.len();
        for (o, print) in prints.iter().enumerate() {
            out.push(Gap {
                step,
                obstacle: o,
                gap: polygon_gap(&sole, print),
            });
        }
        for phase in plan
            .phases
            .iter()
            .filter(|p| p.kind == PhaseKind::SingleSupport && p.step == step)
        {
            for (_, corners, z) in swing_soles(plan, *phase) {
                for (g, (o, print)) in out[first..].iter_mut().zip(obstacles.iter().zip(&prints)) {
                    if z < o.height() {
                        g.gap = g.gap.min(polygon_gap(&corners, print));
                    }
                }
            }
        }
    }
    out
}
