//! Scenario files (`models/scenarios/*.toml`): footsteps, explicit or
//! generated from waypoints, the gait parameters, and the world's obstacles.
//! Sections for the plant, motion capture and controller belong to the
//! harness; they are kept as raw tables for it to validate.

use crate::footstep::{Footstep, Side, SoleShape};
use crate::gait::GaitParams;
use crate::plan::{PlanError, WalkingPlan};
use crate::posture::StanceGeometry;
use crate::se2::{wrap_angle, Se2};
use nalgebra::Vector2;
use serde::Deserialize;
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ScenarioError {
    #[error("cannot read scenario {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("scenario {path}: {reason}")]
    Malformed { path: String, reason: String },
    #[error("scenario {path}: {source}")]
    Plan { path: String, source: PlanError },
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    gait: GaitParams,
    #[serde(default)]
    start: StartSpec,
    path: Option<PathSpec>,
    steps: Option<Vec<StepSpec>>,
    #[serde(default)]
    obstacles: Vec<Obstacle>,
    plant: Option<toml::Table>,
    mocap: Option<toml::Table>,
    controller: Option<toml::Table>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct StartSpec {
    /// Stance frame (midway between the soles): x, y, yaw in rad.
    stance: [f64; 3],
    first_side: Side,
}

impl Default for StartSpec {
    fn default() -> Self {
        StartSpec { stance: [0.0; 3], first_side: Side::Right }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PathSpec {
    /// Points the stance frame walks through, facing along each segment.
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

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepSpec {
    side: Side,
    /// Sole frame on the ground: x, y, yaw in rad.
    pose: [f64; 3],
    swing_height: Option<f64>,
}

/// A box on the ground: `size` = (x, y, z) extent in its own frame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    pub name: String,
    pub center: [f64; 2],
    pub size: [f64; 3],
    #[serde(default)]
    pub yaw: f64,
    /// The path generator plans a step over it (low obstacles only).
    #[serde(default)]
    pub step_over: bool,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub source: String,
    pub gait: GaitParams,
    pub start: Se2,
    pub footsteps: Vec<Footstep>,
    pub obstacles: Vec<Obstacle>,
    pub plant: toml::Table,
    pub mocap: toml::Table,
    pub controller: toml::Table,
}

impl Scenario {
    pub fn from_file(path: &str, stance: &StanceGeometry) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io { path: path.to_string(), reason: e.to_string() })?;
        Self::from_str(&text, path, stance)
    }

    pub fn from_str(text: &str, path: &str, stance: &StanceGeometry) -> Result<Self, ScenarioError> {
        let bad = |reason: String| ScenarioError::Malformed { path: path.to_string(), reason };
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let span = e.span().map(|s| line_of(text, s.start)).map(|l| format!(" (line {l})")).unwrap_or_default();
            bad(format!("{}{span}", e.message()))
        })?;
        let mut gait = file.gait;
        if gait.com_height == 0.0 {
            gait.com_height = stance.com_height;
        }
        if file.start.stance.iter().any(|x| !x.is_finite()) {
            return Err(bad("start.stance is not finite".into()));
        }
        let start = Se2::new(file.start.stance[0], file.start.stance[1], file.start.stance[2]);
        for o in &file.obstacles {
            if o.center.iter().chain(o.size.iter()).chain([o.yaw].iter()).any(|x| !x.is_finite()) || o.size.iter().any(|&x| x <= 0.0) {
                return Err(bad(format!("obstacle '{}' needs a finite centre and a positive size", o.name)));
            }
        }
        let footsteps = match (&file.path, &file.steps) {
            (Some(_), Some(_)) => return Err(bad("give either [path] or [[steps]], not both".into())),
            (None, None) => return Err(bad("no footsteps: give [path] or [[steps]]".into())),
            (Some(p), None) => generate_from_path(p, &start, file.start.first_side, stance.half_spacing, &file.obstacles).map_err(bad)?,
            (None, Some(s)) => {
                if s.is_empty() {
                    return Err(bad("[[steps]] is empty".into()));
                }
                let first = s[0].side;
                let mut all = initial_feet(&start, first, stance.half_spacing).to_vec();
                for st in s {
                    all.push(Footstep { side: st.side, pose: Se2::new(st.pose[0], st.pose[1], st.pose[2]), swing_height: st.swing_height });
                }
                all
            }
        };
        Ok(Scenario {
            name: file.name,
            description: file.description,
            source: path.to_string(),
            gait,
            start,
            footsteps,
            obstacles: file.obstacles,
            plant: file.plant.unwrap_or_default(),
            mocap: file.mocap.unwrap_or_default(),
            controller: file.controller.unwrap_or_default(),
        })
    }

    pub fn plan(&self, stance: &StanceGeometry) -> Result<WalkingPlan, ScenarioError> {
        let c0 = self.start.transform_point(stance.com_in_stance);
        WalkingPlan::new(self.footsteps.clone(), self.gait, c0, stance.com_height, stance.waist_to_com)
            .map_err(|source| ScenarioError::Plan { path: self.source.clone(), source })
    }
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The two starting feet; the one that moves first comes first.
fn initial_feet(stance: &Se2, first: Side, half: f64) -> [Footstep; 2] {
    let foot = |side: Side| Footstep { side, pose: stance.compose(&Se2::new(0.0, side.sign() * half, 0.0)), swing_height: None };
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
        self.steps.push(Footstep { side, pose, swing_height: height });
        self.at[side.index()] = stance;
        self.next = side.other();
    }

    /// Brings the trailing foot beside the leading one.
    fn join(&mut self) {
        let lead = self.at[self.next.other().index()];
        let trail = self.at[self.next.index()];
        if (lead.translation() - trail.translation()).norm() > 1e-9 || wrap_angle(lead.theta - trail.theta).abs() > 1e-9 {
            self.emit(lead, None);
        }
    }
}

/// Footsteps along a polyline: turn on the spot at each corner, walk each
/// segment in equal steps no longer than `step_length`, and step over any
/// `step_over` obstacle the segment crosses, feet together before and after.
fn generate_from_path(p: &PathSpec, start: &Se2, first: Side, half: f64, obstacles: &[Obstacle]) -> Result<Vec<Footstep>, String> {
    if p.waypoints.len() < 2 {
        return Err("path.waypoints needs at least two points".into());
    }
    for (name, v) in [("step_length", p.step_length), ("turn_step", p.turn_step), ("step_over_height", p.step_over_height)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(format!("path.{name} = {v} must be a positive finite number"));
        }
    }
    if p.waypoints.iter().flatten().any(|x| !x.is_finite()) {
        return Err("path.waypoints has a non-finite coordinate".into());
    }
    let sole = SoleShape::HRP2;
    let mut w = Walker { steps: initial_feet(start, first, half).to_vec(), next: first, half, at: [*start; 2] };
    let mut cur = *start;
    for (k, seg) in p.waypoints.windows(2).enumerate() {
        let a = Vector2::from(seg[0]);
        let b = Vector2::from(seg[1]);
        if k == 0 && (a - cur.translation()).norm() > 1e-6 {
            return Err(format!("path.waypoints[0] {:?} is not the start stance position", seg[0]));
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
                let (ex, ey) = (Vector2::new(o.yaw.cos(), o.yaw.sin()), Vector2::new(-o.yaw.sin(), o.yaw.cos()));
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
            let before = along - half_along - p.step_over_clearance - sole.front;
            let after = along + half_along + p.step_over_clearance + sole.rear;
            if before < s {
                return Err(format!("obstacle at {along:.2} m along segment {k} is too close to the segment start to step over"));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_str(text, "t.toml", &StanceGeometry::hrp2())
    }

    #[test]
    fn path_generation_ends_feet_together_and_validates() {
        let s = parse("name='s'\n[path]\nwaypoints=[[0,0],[1.0,0],[1.0,1.0]]\nstep_length=0.2\n").unwrap();
        let n = s.footsteps.len();
        let (a, b) = (s.footsteps[n - 1].pose, s.footsteps[n - 2].pose);
        assert!((a.theta - b.theta).abs() < 1e-9 && ((a.x + b.x) / 2.0 - 1.0).abs() < 1e-9);
        assert!((wrap_angle(a.theta) - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        s.plan(&StanceGeometry::hrp2()).unwrap();
    }

    #[test]
    fn step_over_obstacle_gets_high_swings() {
        let text = "name='s'\n[path]\nwaypoints=[[0,0],[1.5,0]]\nstep_length=0.15\n[[obstacles]]\nname='bar'\ncenter=[0.7,0]\nsize=[0.03,0.6,0.04]\nstep_over=true\n";
        let s = parse(text).unwrap();
        let high: Vec<_> = s.footsteps.iter().filter(|f| f.swing_height.is_some()).collect();
        assert_eq!(high.len(), 2);
        for f in high {
            assert!(f.pose.x - SoleShape::HRP2.rear > 0.7 + 0.015);
        }
        s.plan(&StanceGeometry::hrp2()).unwrap();
    }

    #[test]
    fn errors_name_the_problem() {
        let e = parse("name='s'\nbogus=1\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n").unwrap_err().to_string();
        assert!(e.contains("unknown field `bogus`") && e.contains("line 2"), "{e}");
        let e = parse("name='s'\n[gait]\nstep_duration=0.0\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n").unwrap().plan(&StanceGeometry::hrp2()).unwrap_err().to_string();
        assert!(e.contains("step_duration = 0 must be a positive"), "{e}");
        let e = parse("name='s'\n[gait]\nstep_duration=-1.0\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n").unwrap().plan(&StanceGeometry::hrp2()).unwrap_err().to_string();
        assert!(e.contains("step_duration = -1"), "{e}");
        let e = parse("name='s'\nsteps=[]\n").unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = parse("name='s'\n").unwrap_err().to_string();
        assert!(e.contains("no footsteps"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='left'\npose=[0.1,0.095,0]\n[[steps]]\nside='left'\npose=[0.2,0.095,0]\n").unwrap().plan(&StanceGeometry::hrp2()).unwrap_err().to_string();
        assert!(e.contains("footstep 3") && e.contains("alternate"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='right'\npose=[0.6,-0.095,0]\n").unwrap().plan(&StanceGeometry::hrp2()).unwrap_err().to_string();
        assert!(e.contains("footstep 2") && e.contains("forward"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='right'\npose=[nan,-0.095,0]\n").unwrap().plan(&StanceGeometry::hrp2()).unwrap_err().to_string();
        assert!(e.contains("footstep 2") && e.contains("non-finite"), "{e}");
        let e = parse("name='s'\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=inf\n").unwrap_err().to_string();
        assert!(e.contains("step_length"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='up'\npose=[0,0,0]\n").unwrap_err().to_string();
        assert!(e.contains("unknown variant `up`"), "{e}");
    }
}
