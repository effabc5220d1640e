//! The footstep planner: the footsteps of a `[path]` of waypoints, facing
//! along each segment, turning on the spot between them, and stepping over
//! the obstacles marked `step_over`. The scenario file only parses; this
//! plans.

use crate::footstep::{Footstep, ReachLimits, Side, SoleShape};
use crate::obstacle::Obstacle;
use crate::scenario::MAX_FOOTSTEPS;
use crate::se2::{wrap_angle, Se2};
use nalgebra::Vector2;
use serde::Deserialize;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PathSpec {
    /// Points the stance frame walks through, facing along each segment.
    #[serde(deserialize_with = "crate::exact_arrays::arrays")]
    waypoints: Vec<[f64; 2]>,
    /// Longest forward distance between consecutive footsteps, m.
    step_length: f64,
    /// Largest yaw change per step when turning on the spot, rad.
    #[serde(default = "default_turn_step")]
    turn_step: f64,
    /// Swing height for steps over a `step_over` obstacle.
    #[serde(default = "default_step_over_height")]
    step_over_height: f64,
    /// Horizontal clearance between a sole and an obstacle it steps over.
    #[serde(default = "default_step_over_clearance")]
    step_over_clearance: f64,
}

fn default_turn_step() -> f64 {
    0.2
}
fn default_step_over_height() -> f64 {
    0.12
}
fn default_step_over_clearance() -> f64 {
    0.015
}

/// The two starting feet; the one that moves first comes first.
pub(crate) fn initial_feet(stance: &Se2, first: Side, half: f64) -> [Footstep; 2] {
    let foot = |side: Side| Footstep {
        side,
        pose: stance.compose(&Se2::new(0.0, side.sign() * half, 0.0)),
        swing_height: None,
    };
    [foot(first), foot(first.other())]
}

struct Walker {
    steps: Vec<Footstep>,
    next: Side,
    half: f64,
    /// Stance pose each foot last stepped to, by side index.
    at: [Se2; 2],
}

impl Walker {
    fn emit(&mut self, stance: Se2, height: Option<f64>) {
        let side = self.next;
        let pose = stance.compose(&Se2::new(0.0, side.sign() * self.half, 0.0));
        self.steps.push(Footstep {
            side,
            pose,
            swing_height: height,
        });
        self.at[side.index()] = stance;
        self.next = side.other();
    }

    /// Brings the trailing foot beside the leading one.
    fn join(&mut self) {
        let lead = self.at[self.next.other().index()];
        let trail = self.at[self.next.index()];
        if (lead.translation() - trail.translation()).norm() > 1e-9 || wrap_angle(lead.theta - trail.theta).abs() > 1e-9
        {
            self.emit(lead, None);
        }
    }
}

/// Footsteps along a polyline: turn on the spot at each corner, walk each
/// segment in equal steps no longer than `step_length`, and step over any
/// `step_over` obstacle the segment crosses, feet together before and after.
pub(crate) fn generate_from_path(
    p: &PathSpec,
    start: &Se2,
    first: Side,
    half: f64,
    sole: &SoleShape,
    reach: &ReachLimits,
    obstacles: &[Obstacle],
) -> Result<Vec<Footstep>, String> {
    if p.waypoints.len() < 2 {
        return Err("path.waypoints needs at least two points".into());
    }
    for (name, v) in [
        ("step_length", p.step_length),
        ("turn_step", p.turn_step),
        ("step_over_height", p.step_over_height),
    ] {
        if !v.is_finite() || v <= 0.0 {
            return Err(format!("path.{name} = {v} must be a positive finite number"));
        }
    }
    if !p.step_over_clearance.is_finite() || p.step_over_clearance < 0.0 {
        return Err(format!(
            "path.step_over_clearance = {} must be a non-negative finite number",
            p.step_over_clearance
        ));
    }
    if p.step_length > reach.forward {
        return Err(format!(
            "path.step_length = {} m is longer than the leg's forward reach, {} m",
            p.step_length, reach.forward
        ));
    }
    if p.turn_step > reach.yaw {
        return Err(format!(
            "path.turn_step = {} rad is more than the hip-yaw reach, {} rad per step",
            p.turn_step, reach.yaw
        ));
    }
    if p.waypoints.iter().flatten().any(|x| !x.is_finite()) {
        return Err("path.waypoints has a non-finite coordinate".into());
    }
    // Counted before any is made: a far waypoint or a tiny step must not
    // allocate millions of footsteps.
    let mut estimate = 0.0;
    for seg in p.waypoints.windows(2) {
        estimate += (Vector2::from(seg[1]) - Vector2::from(seg[0])).norm() / p.step_length
            + std::f64::consts::PI / p.turn_step
            + 4.0;
    }
    if estimate > MAX_FOOTSTEPS as f64 {
        return Err(format!(
            "path.waypoints and path.step_length = {} m need about {estimate:.0} footsteps, more than the {MAX_FOOTSTEPS} a scenario may have",
            p.step_length
        ));
    }
    for o in obstacles.iter().filter(|o| o.step_over) {
        if o.height() >= p.step_over_height {
            return Err(format!(
                "obstacle '{}' is {} m tall, not below path.step_over_height = {} m",
                o.name,
                o.height(),
                p.step_over_height
            ));
        }
    }
    let mut w = Walker {
        steps: initial_feet(start, first, half).to_vec(),
        next: first,
        half,
        at: [*start; 2],
    };
    let mut cur = *start;
    for (k, seg) in p.waypoints.windows(2).enumerate() {
        let a = Vector2::from(seg[0]);
        let b = Vector2::from(seg[1]);
        if k == 0 && (a - cur.translation()).norm() > 1e-6 {
            return Err(format!(
                "path.waypoints[0] {:?} is not the start stance position",
                seg[0]
            ));
        }
        let d = b - a;
        let len = d.norm();
        if len < 1e-9 {
            return Err(format!("path.waypoints[{}] repeats the point before it", k + 1));
        }
        let u = d / len;
        let heading = u.y.atan2(u.x);
        let turn = wrap_angle(heading - cur.theta);
        if turn.abs() > 1e-9 {
            w.join();
            let n = (turn.abs() / p.turn_step).ceil() as usize;
            for i in 1..=n {
                w.emit(Se2::new(cur.x, cur.y, cur.theta + turn * i as f64 / n as f64), None);
            }
            w.join();
        }
        let at = |s: f64| Se2::new(a.x + u.x * s, a.y + u.y * s, heading);
        let mut crossings: Vec<(f64, f64)> = obstacles
            .iter()
            .filter(|o| o.step_over)
            .filter_map(|o| {
                let c = Vector2::from(o.center) - a;
                let along = c.dot(&u);
                let across = (c - u * along).norm();
                let (ex, ey) = (
                    Vector2::new(o.yaw.cos(), o.yaw.sin()),
                    Vector2::new(-o.yaw.sin(), o.yaw.cos()),
                );
                let half_along = 0.5 * (o.size[0] * u.dot(&ex).abs() + o.size[1] * u.dot(&ey).abs());
                let half_across = 0.5 * (o.size[0] * u.perp(&ex).abs() + o.size[1] * u.perp(&ey).abs());
                (along > 0.0 && along < len && across < half_across + half).then_some((along, half_along))
            })
            .collect();
        crossings.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut s = 0.0;
        let walk_to = |w: &mut Walker, s: &mut f64, target: f64| {
            let n = ((target - *s) / p.step_length - 1e-9).ceil().max(0.0) as usize;
            for i in 1..=n {
                w.emit(at(*s + (target - *s) * i as f64 / n as f64), None);
            }
            *s = target;
        };
        for (along, half_along) in crossings {
            let before = along - half_along - p.step_over_clearance - sole.outline().front;
            let after = along + half_along + p.step_over_clearance + sole.outline().rear;
            if before < s {
                return Err(format!(
                    "obstacle at {along:.2} m along segment {k} is too close to the segment start to step over"
                ));
            }
            walk_to(&mut w, &mut s, before);
            w.join();
            w.emit(at(after), Some(p.step_over_height));
            w.emit(at(after), Some(p.step_over_height));
            s = after;
        }
        if s < len {
            walk_to(&mut w, &mut s, len);
        }
        cur = at(len);
    }
    w.join();
    Ok(w.steps)
}
