//! Scenario files (`models/scenarios/*.toml`): footsteps, explicit or
//! generated from waypoints, the gait parameters, the world's obstacles and
//! the controller's settings, parsed once. `[mocap]` is the motion
//! capture's (`mocap`); `[plant]` describes the simulated robot and its
//! world (`sim::plant`), which the controller never sees.

use crate::controller::{ControllerSettings, Mode};
use crate::error::describe_toml as describe;
use crate::expect::Expectations;
use crate::footstep::{Footstep, Side};
use crate::gait::GaitParams;
use crate::mocap::MocapSettings;
use crate::model::RobotModel;
pub use crate::obstacle::Obstacle;
use crate::obstacle::{check_clearance, ClearanceError};
use crate::plan::{PlanError, WalkingPlan};
use crate::planner::{generate_from_path, initial_feet, PathSpec};
use crate::posture::StanceGeometry;
use crate::se2::Se2;
use crate::sim::plant::PlantSettings;
use serde::Deserialize;
use thiserror::Error;

/// Footsteps a scenario may have: a 30 min walk at 0.8 s a step.
pub const MAX_FOOTSTEPS: usize = 2250;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ScenarioError {
    #[error("cannot read scenario {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("scenario {path}: {reason}")]
    Malformed { path: String, reason: String },
    #[error("scenario {path}: {source}{}", .numbering.note())]
    Plan {
        path: String,
        source: PlanError,
        numbering: Numbering,
    },
    #[error("scenario {path}: {source}{}", .numbering.note())]
    Clearance {
        path: String,
        source: ClearanceError,
        numbering: Numbering,
    },
}

/// How the file wrote its footsteps, so that an error's "footstep N" can be
/// found in it: the plan counts the two starting feet as footsteps 0 and 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Numbering {
    Path,
    Steps,
}

impl Numbering {
    fn note(self) -> &'static str {
        match self {
            Numbering::Path => "",
            Numbering::Steps => {
                " (footstep k is the file's [[steps]] entry k - 1: footsteps 0 and 1 are the starting feet)"
            }
        }
    }
}

/// A name as a message or a terminal will show it: no control characters
/// (an escape sequence would reach the terminal) and no blanks at either end
/// (Drake trims them, so `a` and `a ` would become one name).
fn check_name(what: &str, name: &str) -> Result<(), String> {
    if name.chars().any(char::is_control) {
        return Err(format!("{what} {name:?} holds a control character"));
    }
    if name.trim() != name {
        return Err(format!("{what} {name:?} starts or ends with a blank"));
    }
    Ok(())
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    /// The robot that walks it unless the caller says otherwise.
    robot: Option<String>,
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
    #[serde(default)]
    plant: PlantSettings,
    #[serde(default)]
    mocap: MocapSettings,
    expect: Option<toml::Table>,
    #[serde(default)]
    controller: ControllerSettings,
    /// `[robots.NAME.gait]`, `[robots.NAME.controller]`, ...: what changes
    /// when robot NAME walks this scenario, over the file's own tables.
    #[serde(default)]
    robots: std::collections::BTreeMap<String, RobotTables>,
}

/// The tables a scenario may set for one robot: each is merged over the
/// file's table of the same name when that robot walks it.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // read to check the tables' names; the values merge as TOML
struct RobotTables {
    gait: Option<toml::Table>,
    plant: Option<toml::Table>,
    mocap: Option<toml::Table>,
    controller: Option<toml::Table>,
    expect: Option<toml::Table>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct StartSpec {
    /// Stance frame (midway between the soles): x, y, yaw in rad.
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    stance: [f64; 3],
    first_side: Side,
}

impl Default for StartSpec {
    fn default() -> Self {
        StartSpec {
            stance: [0.0; 3],
            first_side: Side::Right,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepSpec {
    side: Side,
    /// Sole frame on the ground: x, y, yaw in rad ...
    #[serde(default, deserialize_with = "crate::exact_arrays::optional_array")]
    pose: Option<[f64; 3]>,
    /// ... or the stance frame the foot steps to (x, y, yaw): the sole lands
    /// the robot's own half stance width to its side of it, so that one
    /// file steps alike on robots of different widths.
    #[serde(default, deserialize_with = "crate::exact_arrays::optional_array")]
    stance: Option<[f64; 3]>,
    swing_height: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    /// The robot the file names (`robot = "jvrc1"`); the caller decides.
    pub robot: Option<String>,
    pub description: String,
    pub source: String,
    pub gait: GaitParams,
    pub start: Se2,
    pub footsteps: Vec<Footstep>,
    pub obstacles: Vec<Obstacle>,
    /// The simulated robot's and world's settings (overrides applied);
    /// its names are checked against a model by `resolve_plant`.
    pub plant: PlantSettings,
    pub mocap: MocapSettings,
    /// `[expect]`: the bounds `harness check` holds the walk to.
    pub expect: Expectations,
    pub controller: ControllerSettings,
    pub numbering: Numbering,
}

/// The sections a dotted override may reach.
const OVERRIDABLE: [&str; 4] = ["plant", "mocap", "controller", "expect"];

impl Scenario {
    pub fn from_file(path: &str, stance: &StanceGeometry) -> Result<Self, ScenarioError> {
        Self::from_file_with(path, stance, &[])
    }

    /// Reads the file once, then applies `overrides` (dotted keys under
    /// `plant.`, `mocap.`, `controller.` or `expect.`) before anything is checked.
    pub fn from_file_with(
        path: &str,
        stance: &StanceGeometry,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ScenarioError> {
        let text = read_file(path)?;
        Self::from_str_with(&text, path, stance, overrides)
    }

    pub fn from_str(text: &str, path: &str, stance: &StanceGeometry) -> Result<Self, ScenarioError> {
        Self::from_str_with(text, path, stance, &[])
    }

    pub fn from_str_with(
        text: &str,
        path: &str,
        stance: &StanceGeometry,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ScenarioError> {
        Self::parse(text, path, stance, None, &toml::Table::new(), overrides)
    }

    /// The robot the file at `path` names, read before a model is chosen
    /// to parse it against.
    pub fn robot_of(path: &str) -> Result<Option<String>, ScenarioError> {
        let text = read_file(path)?;
        let bad = |reason: String| ScenarioError::Malformed {
            path: path.to_string(),
            reason,
        };
        let doc: toml::Table = toml::from_str(&text).map_err(|e| bad(describe(&text, &e)))?;
        match doc.get("robot") {
            None => Ok(None),
            Some(toml::Value::String(r)) => Ok(Some(r.clone())),
            Some(v) => Err(bad(format!(
                "robot = {v} must be a robot's name, a string such as \"jvrc1\""
            ))),
        }
    }

    /// The scenario at `path` as `model`'s robot walks it: the robot's
    /// half-sitting gives the stance, its robot file's `[defaults]` lie
    /// under the file's own tables, and `[plant]`'s names (or roles) are
    /// checked against the model. Returns the stance too.
    pub fn for_robot(
        path: &str,
        model: &RobotModel,
        overrides: &[(String, toml::Value)],
    ) -> Result<(Self, StanceGeometry), ScenarioError> {
        let model_err = |e: crate::ModelError| ScenarioError::Malformed {
            path: path.to_string(),
            reason: e.to_string(),
        };
        let robot = model.robot().map_err(model_err)?;
        let q = crate::posture::load_posture(model, &robot.half_sitting.to_string_lossy()).map_err(model_err)?;
        let stance = StanceGeometry::from_posture(model, &q).map_err(model_err)?;
        let text = read_file(path)?;
        let mut sc = Self::parse(&text, path, &stance, Some(&robot.name), &robot.defaults, overrides)?;
        sc.resolve_plant(model)?;
        Ok((sc, stance))
    }

    /// `robot`'s `[robots.NAME]` tables and its `defaults` apply when given:
    /// robot defaults, then the file, then its tables for the robot, then
    /// the overrides.
    fn parse(
        text: &str,
        path: &str,
        stance: &StanceGeometry,
        robot: Option<&str>,
        defaults: &toml::Table,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ScenarioError> {
        let bad = |reason: String| ScenarioError::Malformed {
            path: path.to_string(),
            reason,
        };
        // The file alone first, so that its own mistakes name their line.
        let alone: ScenarioFile = toml::from_str(text).map_err(|e| bad(describe(text, &e)))?;
        let own = robot.filter(|r| alone.robots.contains_key(*r));
        let file: ScenarioFile = if overrides.is_empty() && defaults.is_empty() && own.is_none() {
            alone
        } else {
            let mut doc: toml::Table = toml::from_str(text).map_err(|e| bad(describe(text, &e)))?;
            let mut per_robot = match doc.remove("robots") {
                Some(toml::Value::Table(t)) => t,
                _ => toml::Table::new(),
            };
            doc = merged(defaults.clone(), doc);
            if let Some(toml::Value::Table(tables)) = own.and_then(|r| per_robot.remove(r)) {
                doc = merged(doc, tables);
            }
            for (key, value) in overrides {
                set_dotted(&mut doc, key, value.clone()).map_err(bad)?;
            }
            // Written out again so that a bad overridden value is reported
            // with the line that holds it.
            let again = toml::to_string(&doc).map_err(|e| bad(e.to_string()))?;
            toml::from_str(&again).map_err(|e| bad(format!("{} (after the overrides)", describe(&again, &e))))?
        };
        file.controller.validate().map_err(bad)?;
        file.mocap.validate().map_err(bad)?;
        file.plant.validate().map_err(bad)?;
        let expect = Expectations::from_table(&file.expect.clone().unwrap_or_default()).map_err(bad)?;
        check_name("name", &file.name).map_err(bad)?;
        // In single support the polygon is one sole: no ZMP keeps more than
        // half its narrower side, and the full validator would refuse every
        // correction.
        let sole = &stance.sole;
        let deepest = (sole.front + sole.rear).min(sole.inner + sole.outer) / 2.0;
        let zmp_margin = file.controller.correction.zmp_margin;
        if zmp_margin >= deepest {
            return Err(bad(format!(
                "controller.correction.zmp_margin = {zmp_margin} m must be less than {deepest:.3} m, half the sole's narrower side: in single support no ZMP is further inside, so every correction would be refused"
            )));
        }
        let mut gait = file.gait;
        if gait.com_height == 0.0 {
            gait.com_height = stance.com_height;
        }
        if file.start.stance.iter().any(|x| !x.is_finite()) {
            return Err(bad("start.stance is not finite".into()));
        }
        let start = Se2::new(file.start.stance[0], file.start.stance[1], file.start.stance[2]);
        for (i, o) in file.obstacles.iter().enumerate() {
            if o.center
                .iter()
                .chain(o.size.iter())
                .chain([o.yaw].iter())
                .any(|x| !x.is_finite())
                || o.size.iter().any(|&x| x <= 0.0)
            {
                return Err(bad(format!(
                    "obstacle '{}' needs a finite centre and a positive size",
                    o.name
                )));
            }
            if o.name.is_empty() {
                return Err(bad(format!("obstacles[{i}] has an empty name")));
            }
            check_name(&format!("obstacles[{i}].name"), &o.name).map_err(bad)?;
            if file.obstacles[..i].iter().any(|p| p.name == o.name) {
                return Err(bad(format!(
                    "two obstacles are named '{}': names must be unique",
                    o.name
                )));
            }
        }
        let footsteps = match (&file.path, &file.steps) {
            (Some(_), Some(_)) => return Err(bad("give either [path] or [[steps]], not both".into())),
            (None, None) => return Err(bad("no footsteps: give [path] or [[steps]]".into())),
            (Some(p), None) => generate_from_path(
                p,
                &start,
                file.start.first_side,
                stance.half_spacing,
                &stance.sole,
                &stance.reach,
                &file.obstacles,
            )
            .map_err(bad)?,
            (None, Some(s)) => {
                if s.is_empty() {
                    return Err(bad("[[steps]] is empty".into()));
                }
                if s.len() + 2 > MAX_FOOTSTEPS {
                    return Err(bad(format!(
                        "{} [[steps]]: at most {} footsteps",
                        s.len(),
                        MAX_FOOTSTEPS - 2
                    )));
                }
                let first = s[0].side;
                let mut all = initial_feet(&start, first, stance.half_spacing).to_vec();
                for (i, st) in s.iter().enumerate() {
                    let pose = match (st.pose, st.stance) {
                        (Some([x, y, yaw]), None) => Se2::new(x, y, yaw),
                        (None, Some([x, y, yaw])) => {
                            Se2::new(x, y, yaw).compose(&Se2::new(0.0, st.side.sign() * stance.half_spacing, 0.0))
                        }
                        _ => {
                            return Err(bad(format!(
                                "steps[{i}] needs either pose or stance, not both or neither"
                            )))
                        }
                    };
                    all.push(Footstep {
                        side: st.side,
                        pose,
                        swing_height: st.swing_height,
                    });
                }
                all
            }
        };
        Ok(Scenario {
            name: file.name,
            robot: file.robot,
            description: file.description,
            source: path.to_string(),
            gait,
            start,
            footsteps,
            obstacles: file.obstacles,
            plant: file.plant,
            mocap: file.mocap,
            expect,
            controller: file.controller,
            numbering: if file.steps.is_some() {
                Numbering::Steps
            } else {
                Numbering::Path
            },
        })
    }

    /// Checks `[plant]`'s joint and link names against the robot the plant
    /// is built from, naming the file, and puts a push that names no link
    /// on its base.
    pub fn resolve_plant(&mut self, model: &RobotModel) -> Result<(), ScenarioError> {
        self.plant.resolve(model).map_err(|reason| ScenarioError::Malformed {
            path: self.source.clone(),
            reason,
        })?;
        // The controller's model of the bush, unless the scenario sets it,
        // is the plant's as the scenario gives it.
        if let Some(b) = self.plant.bush() {
            self.controller.bush.fill_from(&b);
        }
        Ok(())
    }

    /// The controller mode `name` with this scenario's settings; refuses
    /// settings its motion capture cannot serve, naming the file.
    pub fn mode(&self, name: &str) -> Result<Mode, ScenarioError> {
        self.controller
            .mode(name, &self.mocap, self.gait.step_duration)
            .map_err(|reason| ScenarioError::Malformed {
                path: self.source.clone(),
                reason,
            })
    }

    /// The reference walk; fails if it cannot be walked: a step out of
    /// reach, a sole on an obstacle, a swing through one.
    pub fn plan(&self, stance: &StanceGeometry) -> Result<WalkingPlan, ScenarioError> {
        let c0 = self.start.transform_point(stance.com_in_stance);
        let plan = WalkingPlan::new(
            self.footsteps.clone(),
            self.gait,
            c0,
            stance.com_height,
            stance.waist_to_com,
            stance.sole,
            stance.reach,
        )
        .map_err(|source| ScenarioError::Plan {
            path: self.source.clone(),
            source,
            numbering: self.numbering,
        })?;
        check_clearance(&plan, &self.obstacles, 0, 0..0, 0.0).map_err(|source| ScenarioError::Clearance {
            path: self.source.clone(),
            source,
            numbering: self.numbering,
        })?;
        Ok(plan)
    }
}

/// `over` laid on `under`: tables merge key by key, anything else replaces.
fn merged(mut under: toml::Table, over: toml::Table) -> toml::Table {
    for (k, v) in over {
        let v = match (under.remove(&k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => toml::Value::Table(merged(a, b)),
            (_, v) => v,
        };
        under.insert(k, v);
    }
    under
}

fn read_file(path: &str) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
        path: path.to_string(),
        reason: e.to_string(),
    })
}

fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() < 2 || !OVERRIDABLE.contains(&parts[0]) || parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "override key '{key}' must be a dotted key under {}",
            OVERRIDABLE.map(|s| format!("{s}.")).join(", ")
        ));
    }
    let mut node = doc;
    for part in &parts[..parts.len() - 1] {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| format!("override key '{key}': '{part}' is not a table"))?;
    }
    node.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::se2::wrap_angle;

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_str(text, "t.toml", &crate::posture::test_stance())
    }

    #[test]
    fn path_generation_ends_feet_together_and_validates() {
        let s = parse("name='s'\n[path]\nwaypoints=[[0,0],[1.0,0],[1.0,1.0]]\nstep_length=0.2\n").unwrap();
        let n = s.footsteps.len();
        let (a, b) = (s.footsteps[n - 1].pose, s.footsteps[n - 2].pose);
        assert!((a.theta - b.theta).abs() < 1e-9 && ((a.x + b.x) / 2.0 - 1.0).abs() < 1e-9);
        assert!((wrap_angle(a.theta) - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        s.plan(&crate::posture::test_stance()).unwrap();
    }

    #[test]
    fn a_step_to_a_stance_lands_the_robots_half_width_to_its_side() {
        let half = crate::posture::test_stance().half_spacing;
        let text = |step: &str| format!("name='s'\n[[steps]]\nside='left'\n{step}\n");
        let s = parse(&text("stance = [0.3, 0.1, 0.2]")).unwrap();
        let want = Se2::new(0.3, 0.1, 0.2).compose(&Se2::new(0.0, half, 0.0));
        let got = s.footsteps[2].pose;
        assert!((got.x - want.x).abs() < 1e-15 && (got.y - want.y).abs() < 1e-15 && got.theta == 0.2);
        for bad in ["stance = [0, 0.1, 0]\npose = [0, 0.2, 0]", "swing_height = 0.1"] {
            let e = parse(&text(bad)).unwrap_err().to_string();
            assert!(e.contains("steps[0] needs either pose or stance"), "{e}");
        }
    }

    #[test]
    fn step_over_obstacle_gets_high_swings() {
        let text = "name='s'\n[path]\nwaypoints=[[0,0],[1.5,0]]\nstep_length=0.15\n[[obstacles]]\nname='bar'\ncenter=[0.7,0]\nsize=[0.03,0.6,0.04]\nstep_over=true\n";
        let s = parse(text).unwrap();
        let high: Vec<_> = s.footsteps.iter().filter(|f| f.swing_height.is_some()).collect();
        assert_eq!(high.len(), 2);
        for f in high {
            assert!(f.pose.x - crate::posture::test_stance().sole.outline().rear > 0.7 + 0.015);
        }
        s.plan(&crate::posture::test_stance()).unwrap();
    }

    #[test]
    fn names_that_a_terminal_or_drake_would_change_are_refused() {
        let e = parse("name=\"s\\u001b[2J\"\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("name \"s\\u{1b}[2J\" holds a control character"), "{e}");
        let two = "[[obstacles]]\nname='a'\ncenter=[3,3]\nsize=[0.1,0.1,0.1]\n[[obstacles]]\nname='a '\ncenter=[4,4]\nsize=[0.1,0.1,0.1]\n";
        let e = parse(&format!(
            "name='s'\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n{two}"
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("obstacles[1].name \"a \" starts or ends with a blank"),
            "{e}"
        );
        // A path's footsteps are the planner's: no note about entries.
        let e = parse("name='s'\n[gait]\nstep_duration=0.0\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n")
            .unwrap()
            .plan(&crate::posture::test_stance())
            .unwrap_err()
            .to_string();
        assert!(!e.contains("[[steps]]"), "{e}");
    }

    #[test]
    fn errors_name_the_problem() {
        let e = parse("name='s'\nbogus=1\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `bogus`") && e.contains("line 2"), "{e}");
        let e = parse("name='s'\n[gait]\nstep_duration=0.0\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n")
            .unwrap()
            .plan(&crate::posture::test_stance())
            .unwrap_err()
            .to_string();
        assert!(e.contains("step_duration = 0 must be a positive"), "{e}");
        let e = parse("name='s'\n[gait]\nstep_duration=-1.0\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n")
            .unwrap()
            .plan(&crate::posture::test_stance())
            .unwrap_err()
            .to_string();
        assert!(e.contains("step_duration = -1"), "{e}");
        let e = parse("name = 'x'\n[gait\n").unwrap_err().to_string();
        assert!(!e.contains('\n') && e.contains("line 2"), "{e}");
        let e = parse("name='s'\nsteps=[]\n").unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = parse("name='s'\n").unwrap_err().to_string();
        assert!(e.contains("no footsteps"), "{e}");
        let e =
            parse("name='s'\n[[steps]]\nside='left'\npose=[0.1,0.095,0]\n[[steps]]\nside='left'\npose=[0.2,0.095,0]\n")
                .unwrap()
                .plan(&crate::posture::test_stance())
                .unwrap_err()
                .to_string();
        assert!(e.contains("footstep 3") && e.contains("alternate"), "{e}");
        assert!(e.contains("footstep k is the file's [[steps]] entry k - 1"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='right'\npose=[0.6,-0.095,0]\n")
            .unwrap()
            .plan(&crate::posture::test_stance())
            .unwrap_err()
            .to_string();
        assert!(e.contains("footstep 2") && e.contains("forward"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='right'\npose=[nan,-0.095,0]\n")
            .unwrap()
            .plan(&crate::posture::test_stance())
            .unwrap_err()
            .to_string();
        assert!(e.contains("footstep 2") && e.contains("non-finite"), "{e}");
        let e = parse("name='s'\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=inf\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("step_length"), "{e}");
        let e = parse("name='s'\n[[steps]]\nside='up'\npose=[0,0,0]\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("string \"up\", expected one of `right` or `left` (line 3"),
            "{e}"
        );
        let e = parse("name='s'\n[[steps]]\nside=1\npose=[0,0,0]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("integer `1`, expected one of `right` or `left`"), "{e}");
        let e = parse("name='s'\n[gait]\ncom_height=0\n[[steps]]\nside='right'\npose=[0.1,-0.095,0]\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("com_height = 0 must be a positive") && e.contains("line 3"),
            "{e}"
        );
        let sc = parse("name='s'\n[gait]\ncom_height=0.7\n[[steps]]\nside='right'\npose=[0.1,-0.095,0]\n").unwrap();
        assert_eq!(sc.gait.com_height, 0.7);
    }

    #[test]
    fn a_zmp_margin_no_single_support_can_keep_is_refused() {
        let st = crate::posture::test_stance();
        let deepest = (st.sole.front + st.sole.rear).min(st.sole.inner + st.sole.outer) / 2.0;
        let with = |m: f64| {
            parse(&format!(
                "name='s'\n[controller.correction]\nzmp_margin={m}\n[[steps]]\nside='right'\npose=[0.1,-0.095,0]\n"
            ))
        };
        assert!(with(deepest - 1e-3).is_ok());
        let e = with(deepest).unwrap_err().to_string();
        assert!(
            e.contains(&format!("zmp_margin = {deepest} m must be less than {deepest:.3} m")),
            "{e}"
        );
    }

    fn plan_err(text: &str) -> String {
        let st = crate::posture::test_stance();
        match parse(text) {
            Err(e) => e.to_string(),
            Ok(s) => s.plan(&st).unwrap_err().to_string(),
        }
    }

    const WALK: &str = "name='s'\n[path]\nwaypoints=[[0,0],[1.5,0]]\nstep_length=0.15\n";

    #[test]
    fn walks_that_cannot_be_done_are_refused_at_planning() {
        let bar = |h: f64, over: bool| {
            format!("{WALK}[[obstacles]]\nname='bar'\ncenter=[0.7,0]\nsize=[0.03,0.6,{h}]\nstep_over={over}\n")
        };
        parse(&bar(0.04, true))
            .unwrap()
            .plan(&crate::posture::test_stance())
            .unwrap();
        let e = plan_err(&bar(0.04, false));
        assert!(
            e.contains("obstacle 'bar'") && (e.contains("lands on") || e.contains("passes through")),
            "{e}"
        );
        let e = plan_err(&bar(0.15, true));
        assert!(
            e.contains("obstacle 'bar' is 0.15 m tall") && e.contains("step_over_height = 0.12"),
            "{e}"
        );
        // A bar lower than the apex but higher than the sole passes over it.
        let e = plan_err(&format!("{}\n", bar(0.11, true)));
        assert!(
            e.contains("the swing to footstep") && e.contains("passes through obstacle 'bar'"),
            "{e}"
        );
    }

    #[test]
    fn plan_size_is_bounded_before_allocation() {
        let e = plan_err("name='s'\n[path]\nwaypoints=[[0,0],[1e9,0]]\nstep_length=0.2\n");
        assert!(e.contains("footsteps, more than the 2250"), "{e}");
        let e = plan_err("name='s'\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=1e-6\n");
        assert!(e.contains("path.step_length = 0.000001 m need about"), "{e}");
        let e = plan_err("name='s'\n[gait]\nstanding_end=1e7\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n");
        assert!(e.contains("lasts") && e.contains("at most"), "{e}");
    }

    #[test]
    fn messages_name_the_key_at_fault() {
        let e = plan_err("name='s'\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\nturn_step=3\n");
        assert!(e.contains("path.turn_step = 3"), "{e}");
        let e = plan_err("name='s'\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.5\n");
        assert!(e.contains("path.step_length = 0.5"), "{e}");
        let e = plan_err("name='s'\n[gait]\nstep_duration=0.01\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n");
        assert!(
            e.contains("gait.step_duration = 0.01") && e.contains("double support"),
            "{e}"
        );
        let e = plan_err("name='s'\n[gait]\nzmp_offset=[1.0,0.0]\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n");
        assert!(
            e.contains("gait.zmp_offset = [1, 0] puts the planned ZMP off the sole"),
            "{e}"
        );
        let e = plan_err("name='s'\n[gait]\ndt=0.001\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n");
        assert!(e.contains("dt = 0.001") && e.contains("5 ms"), "{e}");
        let e = plan_err(&format!("{WALK}[controller.correction]\nmax_forward = true\n"));
        assert!(
            e.contains("invalid type: boolean")
                && e.contains("max_forward = true")
                && e.contains("[controller.correction]"),
            "{e}"
        );
        let e = plan_err(&format!("{WALK}[controller.correction]\nmax_forwrd = 0.1\n"));
        assert!(
            e.contains("unknown field `max_forwrd`") && e.contains("max_lateral"),
            "{e}"
        );
        let e = plan_err(&format!("{WALK}[controller.naive]\ngain = -1.0\n"));
        assert!(e.contains("controller.naive.gain = -1"), "{e}");
        let two = "[[obstacles]]\nname='box'\ncenter=[3,3]\nsize=[0.1,0.1,0.1]\n";
        let e = plan_err(&format!("{WALK}{two}{two}"));
        assert!(e.contains("two obstacles are named 'box'"), "{e}");
    }

    /// The controller's model of the bush is the plant's unless the
    /// scenario sets it, and then stays apart from it; a rigid plant leaves
    /// it unknown.
    #[test]
    fn the_controllers_bush_model_defaults_to_the_plants() {
        let model = crate::model::tests::hrp2();
        let presets = model.robot().unwrap().bushes.clone().unwrap();
        let resolved = |extra: &str| {
            let mut s = parse(&format!("{WALK}{extra}")).unwrap();
            s.resolve_plant(&model).unwrap();
            s.controller.bush.stiffness_z
        };
        let z = |name: &str| Some(presets.presets[name].stiffness_z);
        assert_eq!(resolved(""), z(&presets.nominal));
        assert_eq!(
            resolved("[plant.ankle_compliance]\npreset = 'laas-2017'\n"),
            z("laas-2017")
        );
        assert_eq!(resolved("[plant.ankle_compliance]\nstiffness_z = 1e5\n"), Some(1e5));
        let apart = "[plant.ankle_compliance]\npreset = 'laas-2017'\n[controller.bush]\nstiffness_z = 5e4\n";
        assert_eq!(resolved(apart), Some(5e4));
        assert_eq!(resolved("[plant]\nrigid_ankles = true\n"), None);
    }

    #[test]
    fn overrides_apply_before_the_checks() {
        let st = crate::posture::test_stance();
        let ov = |k: &str, v: toml::Value| vec![(k.to_string(), v)];
        let s = Scenario::from_str_with(
            WALK,
            "t.toml",
            &st,
            &ov("controller.correction.max_yaw", toml::Value::Float(0.05)),
        )
        .unwrap();
        assert_eq!(s.controller.correction.max_yaw, 0.05);
        let s = Scenario::from_str_with(WALK, "t.toml", &st, &ov("mocap.dropout", toml::Value::Float(0.3))).unwrap();
        assert_eq!(s.mocap.dropout, 0.3);
        let e = Scenario::from_str_with(
            WALK,
            "t.toml",
            &st,
            &ov("controller.correction.max_yaw", toml::Value::String("fast".into())),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("max_yaw = \"fast\"") && e.contains("after the overrides"),
            "{e}"
        );
        let e = Scenario::from_str_with(WALK, "t.toml", &st, &ov("gait.dt", toml::Value::Float(0.01)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("must be a dotted key under plant., mocap., controller."),
            "{e}"
        );
    }
}
