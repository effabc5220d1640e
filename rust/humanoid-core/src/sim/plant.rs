//! `[plant]` of a scenario: how the simulated robot and its world differ
//! from what the controller believes. The harness builds the Drake plant
//! from these settings (`harness/sim/drift.py` draws `[plant.random]` per
//! seed and gives each figure's source); the controller never sees them.
//! The ranges are what a real robot on a real floor can be, a margin
//! beyond: past them the plant is no longer the robot.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{check, check_positive};
use crate::model::RobotModel;

/// The bush's six axes, in the sole frame: shear along x (forward) and y,
/// compression along z, then roll, pitch and yaw (torsion).
pub const BUSH_AXES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// Declares the bush as resolved (every figure) and as a file writes it
/// (a preset and the figures it changes), from one list of axes.
macro_rules! bush {
    ($(($k:ident, $d:ident)),* $(,)?) => {
        /// The rubber bush under each sole, per foot: a six-axis spring at the
        /// sole frame, per axis (`BUSH_AXES`): stiffness (N/m along x, y, z;
        /// N·m/rad about roll, pitch, yaw) and damping (N·s/m; N·m·s/rad).
        /// The robot file's presets give every figure, with their sources.
        #[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct AnkleCompliance {
            $(pub $k: f64, pub $d: f64,)*
        }

        /// `[plant.ankle_compliance]`: one of the robot's presets (its
        /// nominal one unless named), with any figure changed.
        #[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct BushTable {
            #[serde(skip_serializing_if = "Option::is_none")]
            pub preset: Option<String>,
            $(
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $k: Option<f64>,
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $d: Option<f64>,
            )*
        }

        impl AnkleCompliance {
            /// Every figure with its key: stiffness then damping, per axis.
            pub fn figures(&self) -> [(&'static str, f64); 12] {
                [$((stringify!($k), self.$k), (stringify!($d), self.$d),)*]
            }
        }

        impl BushTable {
            /// The figures the table gives, with their keys.
            fn given(&self) -> Vec<(&'static str, f64)> {
                [$((stringify!($k), self.$k), (stringify!($d), self.$d),)*]
                    .into_iter()
                    .filter_map(|(k, v)| v.map(|v| (k, v)))
                    .collect()
            }

            /// The table's figures over `base`'s.
            fn over(&self, base: &AnkleCompliance) -> AnkleCompliance {
                AnkleCompliance { $($k: self.$k.unwrap_or(base.$k), $d: self.$d.unwrap_or(base.$d),)* }
            }

            /// Every figure, when the table gives them all: the keys it lacks otherwise.
            fn complete(&self) -> Result<AnkleCompliance, Vec<&'static str>> {
                let missing: Vec<&str> = [$((stringify!($k), self.$k.is_none()), (stringify!($d), self.$d.is_none()),)*]
                    .into_iter()
                    .filter_map(|(k, none)| none.then_some(k))
                    .collect();
                if missing.is_empty() {
                    Ok(AnkleCompliance { $($k: self.$k.unwrap_or(0.0), $d: self.$d.unwrap_or(0.0),)* })
                } else {
                    Err(missing)
                }
            }

            /// The table of `bush`, every figure given, from `preset`.
            pub fn of(bush: &AnkleCompliance, preset: Option<String>) -> Self {
                BushTable { preset, $($k: Some(bush.$k), $d: Some(bush.$d),)* }
            }
        }
    };
}

bush!(
    (stiffness_x, damping_x),
    (stiffness_y, damping_y),
    (stiffness_z, damping_z),
    (stiffness_roll, damping_roll),
    (stiffness_pitch, damping_pitch),
    (stiffness_yaw, damping_yaw),
);

impl AnkleCompliance {
    /// Stiffness positive and below 1e9, damping from 0 to 1e9; the message
    /// names the key under `table`.
    pub fn validate(&self, table: &str) -> Result<(), String> {
        for (k, v) in self.figures() {
            if k.starts_with("stiffness") {
                check_positive(table, k, v, 1e9)?;
            } else {
                check(table, k, v, 0.0, 1e9)?;
            }
        }
        Ok(())
    }
}

/// A robot's bushes (`[ankle_compliance]` of its robot file): named
/// presets, and the one a plant has unless a scenario names another.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BushPresets {
    pub nominal: String,
    pub presets: BTreeMap<String, AnkleCompliance>,
}

impl BushPresets {
    pub fn validate(&self) -> Result<(), String> {
        for (name, b) in &self.presets {
            b.validate(&format!("ankle_compliance.presets.{name}"))?;
        }
        self.get(&self.nominal)
            .map(|_| ())
            .map_err(|e| format!("ankle_compliance.nominal: {e}"))
    }

    pub fn get(&self, name: &str) -> Result<&AnkleCompliance, String> {
        self.presets.get(name).ok_or_else(|| {
            format!(
                "no bush preset {name:?}; the robot's are {}",
                self.presets
                    .keys()
                    .map(|k| format!("{k:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
    }
}

/// How a sole touches the ground (`[plant] sole_contact`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SoleContact {
    /// A sphere at each corner of the contact rectangle.
    #[default]
    Corners,
    /// A grid of spheres over it, each as stiff as the sole area it stands
    /// for, so that the load, and the grip in torsion, spread as on a
    /// uniformly pressed pad (`Robot::contact_points`).
    Grid,
}

/// A link's mass scale and its centre of mass's shift (m, link frame).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct MassError {
    pub scale: f64,
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub com_shift: [f64; 3],
}

impl Default for MassError {
    fn default() -> Self {
        MassError {
            scale: 1.0,
            com_shift: [0.0; 3],
        }
    }
}

/// An external force (N) and torque (N·m, about the link's origin) on a
/// link, world frame, from `time` for `duration` s.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    pub time: f64,
    pub duration: f64,
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub force: [f64; 3],
    #[serde(default, deserialize_with = "crate::exact_arrays::array")]
    pub torque: [f64; 3],
    /// The robot's base link unless named.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<String>,
}

/// `[plant.random]`: the spreads of the drift sources drawn per seed.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomDrift {
    /// rad, N(0, σ) on each leg joint's zero.
    pub joint_offset_sigma: f64,
    /// N(1, σ) on the mass of each link of `mass_links` ...
    pub mass_scale_sigma: f64,
    /// ... and m, N(0, σ) per axis on its centre of mass.
    pub com_shift_sigma: f64,
    /// The harness's default (the torso and the legs) unless named.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_links: Option<Vec<String>>,
    /// Uniform on [low, high], in place of `friction`.
    #[serde(
        deserialize_with = "crate::exact_arrays::optional_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub friction: Option<[f64; 2]>,
    /// Degrees, N(0, σ) per axis, added to `slope_deg`.
    pub slope_sigma_deg: f64,
}

/// `[plant]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSettings {
    /// Sole-ground Coulomb friction (combined); `FRICTION` unless set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Ground tilt, degrees: rising along +x, rising along +y.
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub slope_deg: [f64; 2],
    /// No bush: a regression and speed case.
    pub rigid_ankles: bool,
    /// The bush: the robot's nominal preset unless set. Resolved against
    /// the robot (`resolve`), it gives every figure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ankle_compliance: Option<BushTable>,
    pub sole_contact: SoleContact,
    /// Encoder zero errors, rad: the joint sits at target + offset.
    pub joint_offsets: BTreeMap<String, f64>,
    /// Transmission or encoder gain errors: the joint sits at (1 + e)·target.
    pub joint_scale_errors: BTreeMap<String, f64>,
    pub mass_errors: BTreeMap<String, MassError>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomDrift>,
    pub pushes: Vec<Push>,
}

/// A rubber sole on a dry floor.
pub const FRICTION: f64 = 0.9;

const T: &str = "plant";

/// A joint table's keys as the model's joint names: a name stands for
/// itself, a leg joint's role (`right_hip_yaw`) for the joint the robot file
/// gives it, so that one drift set runs on every robot.
fn resolve_joints(
    model: &RobotModel,
    table: &str,
    joints: BTreeMap<String, f64>,
) -> Result<BTreeMap<String, f64>, String> {
    let mut out = BTreeMap::new();
    for (key, v) in joints {
        let name = match model.joint(&key) {
            Ok(_) => key.clone(),
            Err(_) => match model.robot().ok().and_then(|r| r.joint_by_role(&key)) {
                Some(j) => model.joints[j].name.clone(),
                None => {
                    return Err(format!(
                        "plant.{table}.{key}: no such joint in the model, nor a leg joint's role (right_ or left_ then one of {})",
                        crate::robot::LEG_ROLES.join(", ")
                    ))
                }
            },
        };
        if out.insert(name.clone(), v).is_some() {
            return Err(format!(
                "plant.{table}.{key}: joint {name} is named twice (by its name and by its role)"
            ));
        }
    }
    Ok(out)
}

impl PlantSettings {
    pub fn friction(&self) -> f64 {
        self.friction.unwrap_or(FRICTION)
    }

    /// The bush under each sole; None on rigid ankles, or while the table
    /// lacks figures that only its robot's preset can give (`resolve`).
    pub fn bush(&self) -> Option<AnkleCompliance> {
        if self.rigid_ankles {
            return None;
        }
        self.ankle_compliance.as_ref().and_then(|t| t.complete().ok())
    }

    /// The preset the bush's figures start from, if a robot's.
    pub fn bush_preset(&self) -> Option<&str> {
        self.bush().and(self.ankle_compliance.as_ref()?.preset.as_deref())
    }

    /// Range and consistency checks; the message names the key under `plant`.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(f) = self.friction {
            check_positive(T, "friction", f, 1.5)?;
        }
        for (i, s) in self.slope_deg.iter().enumerate() {
            check(T, &format!("slope_deg[{i}]"), *s, -10.0, 10.0)?;
        }
        if self.rigid_ankles && self.ankle_compliance.is_some() {
            return Err(
                "plant.rigid_ankles = true and [plant.ankle_compliance] contradict each other: a rigid ankle has no bush"
                    .into(),
            );
        }
        if let Some(a) = &self.ankle_compliance {
            let t = "plant.ankle_compliance";
            for (k, v) in a.given() {
                if k.starts_with("stiffness") {
                    check_positive(t, k, v, 1e9)?;
                } else {
                    check(t, k, v, 0.0, 1e9)?;
                }
            }
        }
        for (j, v) in &self.joint_offsets {
            check("plant.joint_offsets", j, *v, -0.2, 0.2)?;
        }
        for (j, v) in &self.joint_scale_errors {
            check("plant.joint_scale_errors", j, *v, -0.5, 0.5)?;
        }
        for (b, m) in &self.mass_errors {
            let t = format!("plant.mass_errors.{b}");
            check_positive(&t, "scale", m.scale, 3.0)?;
            for (i, c) in m.com_shift.iter().enumerate() {
                check(&t, &format!("com_shift[{i}]"), *c, -0.1, 0.1)?;
            }
        }
        for (i, p) in self.pushes.iter().enumerate() {
            let t = format!("plant.pushes[{i}]");
            if !(p.time.is_finite() && p.time >= 0.0) {
                return Err(format!("{t}.time = {} s must be a finite time from 0", p.time));
            }
            if !(p.duration.is_finite() && p.duration > 0.0) {
                return Err(format!("{t}.duration = {} s must be finite and positive", p.duration));
            }
            for (k, v) in p.force.iter().enumerate() {
                check(&t, &format!("force[{k}]"), *v, -1000.0, 1000.0)?;
            }
            for (k, v) in p.torque.iter().enumerate() {
                check(&t, &format!("torque[{k}]"), *v, -500.0, 500.0)?;
            }
        }
        if let Some(r) = &self.random {
            let t = "plant.random";
            check(t, "joint_offset_sigma", r.joint_offset_sigma, 0.0, 0.05)?;
            check(t, "mass_scale_sigma", r.mass_scale_sigma, 0.0, 0.3)?;
            check(t, "com_shift_sigma", r.com_shift_sigma, 0.0, 0.05)?;
            check(t, "slope_sigma_deg", r.slope_sigma_deg, 0.0, 3.0)?;
            if let Some(links) = &r.mass_links {
                if let Some(twice) = links.iter().enumerate().find(|(i, b)| links[..*i].contains(b)) {
                    return Err(format!("plant.random.mass_links names {:?} twice", twice.1));
                }
            }
            if let Some([lo, hi]) = r.friction {
                if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi && hi <= 1.5) {
                    return Err(format!(
                        "plant.random.friction = [{lo}, {hi}] must be a range [low, high] with 0 < low <= high <= 1.5"
                    ));
                }
                if self.friction.is_some() {
                    return Err(
                        "plant.friction and plant.random.friction are both set: the drawn friction would replace the fixed one"
                            .into(),
                    );
                }
            }
        }
        Ok(())
    }

    /// Checks every joint and link name against `model`, and names the
    /// model's base link on each push that names none.
    pub fn resolve(&mut self, model: &RobotModel) -> Result<(), String> {
        // The bush is the robot's nominal preset, or the one the scenario
        // names, with the figures it changes; a robot without presets stands
        // on rigid ankles unless the scenario gives every figure.
        if let (Ok(robot), false) = (model.robot(), self.rigid_ankles) {
            let table = self.ankle_compliance.take();
            self.ankle_compliance = match (&robot.bushes, table) {
                (None, None) => {
                    self.rigid_ankles = true;
                    None
                }
                (None, Some(t)) => {
                    let bush = t.complete().map_err(|missing| {
                        format!(
                            "plant.ankle_compliance: {} has no bush presets, so the table must give every figure; it lacks {}",
                            robot.name,
                            missing.join(", ")
                        )
                    })?;
                    Some(BushTable::of(&bush, None))
                }
                (Some(presets), t) => {
                    let t = t.unwrap_or_default();
                    let name = t.preset.clone().unwrap_or_else(|| presets.nominal.clone());
                    let base = presets
                        .get(&name)
                        .map_err(|e| format!("plant.ankle_compliance.preset: {e}"))?;
                    Some(BushTable::of(&t.over(base), Some(name)))
                }
            };
        }
        for (table, joints) in [
            ("joint_offsets", &mut self.joint_offsets),
            ("joint_scale_errors", &mut self.joint_scale_errors),
        ] {
            *joints = resolve_joints(model, table, std::mem::take(joints))?;
        }
        let link = |what: String, name: &str| match model.body(name) {
            Ok(_) => Ok(()),
            Err(_) => Err(format!("{what} = {name:?}: no such link in the model")),
        };
        for b in self.mass_errors.keys() {
            link(format!("plant.mass_errors.{b}"), b)?;
        }
        if let Some(links) = self.random.as_ref().and_then(|r| r.mass_links.as_ref()) {
            for b in links {
                link("plant.random.mass_links".into(), b)?;
            }
        }
        let base = &model.bodies[0].name;
        for (i, p) in self.pushes.iter_mut().enumerate() {
            let name = p.link.get_or_insert_with(|| base.clone());
            link(format!("plant.pushes[{i}].link"), name)?;
        }
        Ok(())
    }

    /// Refuses a push the plant cannot apply as written: each starts and
    /// lasts a whole number of plant steps of `plant_dt` s (the plant
    /// samples its input at step starts, so anything else would be rounded
    /// into a different impulse), starts before the walk's end at
    /// `walk_end` s and lasts no longer than the walk.
    pub fn check_pushes(&self, plant_dt: f64, walk_end: f64) -> Result<(), String> {
        for (i, p) in self.pushes.iter().enumerate() {
            let w = format!("plant.pushes[{i}]");
            if p.time >= walk_end {
                return Err(format!(
                    "{w}.time = {} s is after the walk's end at {walk_end:.3} s",
                    p.time
                ));
            }
            if p.duration > walk_end {
                return Err(format!(
                    "{w}.duration = {} s is longer than the {walk_end:.3} s walk",
                    p.duration
                ));
            }
            for (key, v) in [("time", p.time), ("duration", p.duration)] {
                let k = v / plant_dt;
                if (k - k.round()).abs() > 1e-6 {
                    return Err(format!(
                        "{w}.{key} = {v} s is not a whole number of plant steps of {plant_dt} s"
                    ));
                }
            }
            if (p.duration / plant_dt).round() < 1.0 {
                return Err(format!(
                    "{w}.duration = {} s must last at least one plant step of {plant_dt} s: a shorter push is none",
                    p.duration
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<PlantSettings, String> {
        let p: PlantSettings = toml::from_str(text).map_err(|e| e.message().to_string())?;
        p.validate().map(|_| p)
    }

    #[test]
    fn an_empty_table_is_the_nominal_robot_on_its_bush() {
        let model = crate::model::tests::hrp2();
        let presets = model.robot().unwrap().bushes.clone().unwrap();
        let mut p = parse("").unwrap();
        assert_eq!(p.friction(), FRICTION);
        assert_eq!(p.bush(), None, "no figures before the robot gives them");
        p.resolve(&model).unwrap();
        assert_eq!(p.bush().as_ref(), presets.presets.get(&presets.nominal));
        assert_eq!(p.bush_preset(), Some(presets.nominal.as_str()));
        let mut rigid = parse("rigid_ankles = true").unwrap();
        rigid.resolve(&model).unwrap();
        assert_eq!(rigid.bush(), None);
        assert_eq!(rigid.bush_preset(), None);
    }

    #[test]
    fn a_table_changes_its_presets_figures_and_names_what_it_lacks() {
        let model = crate::model::tests::hrp2();
        let presets = model.robot().unwrap().bushes.clone().unwrap();
        for name in presets.presets.keys() {
            let mut p = parse(&format!("[ankle_compliance]\npreset = {name:?}\nstiffness_x = 5000")).unwrap();
            p.resolve(&model).unwrap();
            let want = AnkleCompliance {
                stiffness_x: 5000.0,
                ..presets.presets[name]
            };
            assert_eq!(p.bush(), Some(want));
            assert_eq!(p.bush_preset(), Some(name.as_str()));
            // Resolved, the table stands alone: it resolves to itself.
            let again = p.clone();
            p.resolve(&model).unwrap();
            assert_eq!(p, again);
        }
        let mut p = parse("[ankle_compliance]\npreset = 'soft'").unwrap();
        let e = p.resolve(&model).unwrap_err();
        assert!(
            e.contains("plant.ankle_compliance.preset: no bush preset \"soft\""),
            "{e}"
        );
        let jvrc = crate::model::tests::jvrc1();
        let mut p = parse("[ankle_compliance]\nstiffness_x = 5000").unwrap();
        let e = p.resolve(&jvrc).unwrap_err();
        assert!(
            e.contains("has no bush presets") && e.contains("lacks damping_x, stiffness_y"),
            "{e}"
        );
        let mut p = parse("").unwrap();
        p.resolve(&jvrc).unwrap();
        assert!(p.rigid_ankles && p.bush().is_none());
    }

    #[test]
    fn every_bad_value_names_its_key() {
        for (text, named) in [
            ("friction = 0", "plant.friction = 0 must be in (0, 1.5]"),
            ("friction = 2", "plant.friction = 2 must be in (0, 1.5]"),
            (
                "slope_deg = [20.0, 0.0]",
                "plant.slope_deg[0] = 20 must be in [-10, 10]",
            ),
            ("slope_deg = [1.0]", "an array of length 2"),
            ("frobnicate = 1", "unknown field `frobnicate`"),
            (
                "[ankle_compliance]\nstiffness_z = 0",
                "plant.ankle_compliance.stiffness_z = 0",
            ),
            (
                "[joint_offsets]\nRLEG_JOINT0 = 1.0",
                "plant.joint_offsets.RLEG_JOINT0 = 1 must be in [-0.2, 0.2]",
            ),
            ("[mass_errors.WAIST]\nscale = 0", "plant.mass_errors.WAIST.scale = 0"),
            (
                "[mass_errors.WAIST]\ncom_shift = [1.0, 0.0, 0.0]",
                "plant.mass_errors.WAIST.com_shift[0] = 1",
            ),
            ("[[pushes]]\ntime = 1.0\nforce = [0, 1, 0]", "missing field `duration`"),
            (
                "[[pushes]]\ntime = 1.0\nduration = 0.1\nforce = [0, 0, 0]\ntorque = [0, 0, 1e4]",
                "plant.pushes[0].torque[2] = 10000",
            ),
            (
                "[[pushes]]\ntime = -1.0\nduration = 0.1\nforce = [0, 0, 0]",
                "plant.pushes[0].time = -1 s must be a finite time",
            ),
            (
                "rigid_ankles = true\n[ankle_compliance]\nstiffness_z = 1e5",
                "contradict each other",
            ),
            (
                "[random]\njoint_offset_sigma = 0.5",
                "plant.random.joint_offset_sigma = 0.5 must be in [0, 0.05]",
            ),
            ("[random]\nmass_links = ['WAIST', 'WAIST']", "names \"WAIST\" twice"),
            (
                "[random]\nfriction = [0.9, 0.5]",
                "plant.random.friction = [0.9, 0.5] must be a range",
            ),
            ("[random]\nfriction = 0.7", "invalid type"),
            ("friction = 0.7\n[random]\nfriction = [0.5, 0.9]", "both set"),
        ] {
            let e = parse(text).expect_err(text);
            assert!(e.contains(named), "{text}: {e}");
        }
    }

    #[test]
    fn names_are_the_models_and_a_push_defaults_to_its_base() {
        let model = crate::model::tests::hrp2();
        let mut p = parse("[[pushes]]\ntime = 1.0\nduration = 0.1\nforce = [0, 1, 0]").unwrap();
        p.resolve(&model).unwrap();
        assert_eq!(p.pushes[0].link.as_deref(), Some(model.bodies[0].name.as_str()));
        for (text, named) in [
            (
                "[joint_offsets]\nNOPE = 0.01",
                "plant.joint_offsets.NOPE: no such joint",
            ),
            (
                "[mass_errors.NOWHERE]\nscale = 1.1",
                "plant.mass_errors.NOWHERE = \"NOWHERE\": no such link",
            ),
            (
                "[random]\nmass_links = ['TAIL']",
                "plant.random.mass_links = \"TAIL\": no such link",
            ),
            (
                "[[pushes]]\ntime = 1.0\nduration = 0.1\nforce = [0, 1, 0]\nlink = 'TAIL'",
                "plant.pushes[0].link = \"TAIL\": no such link",
            ),
        ] {
            let e = parse(text).unwrap().resolve(&model).expect_err(text);
            assert!(e.contains(named), "{text}: {e}");
        }
    }

    #[test]
    fn a_role_names_the_same_joint_on_either_robot() {
        for (robot, hip_yaw) in [("hrp2", "RLEG_JOINT0"), ("jvrc1", "R_HIP_Y")] {
            let model = crate::robot::shipped(robot);
            let mut p = parse("[joint_scale_errors]\nright_hip_yaw = -0.12").unwrap();
            p.resolve(&model).unwrap();
            assert_eq!(p.joint_scale_errors.get(hip_yaw), Some(&-0.12), "{robot}");
            let twice = format!("[joint_offsets]\nright_hip_yaw = 0.01\n{hip_yaw} = 0.02");
            let e = parse(&twice).unwrap().resolve(&model).unwrap_err();
            assert!(e.contains("named twice"), "{e}");
        }
        let e = parse("[joint_offsets]\nright_elbow = 0.01")
            .unwrap()
            .resolve(&crate::model::tests::hrp2())
            .unwrap_err();
        assert!(e.contains("nor a leg joint's role") && e.contains("hip_yaw"), "{e}");
    }

    #[test]
    fn a_push_lasts_whole_plant_steps_within_the_walk() {
        let p = |t: f64, d: f64| PlantSettings {
            pushes: vec![Push {
                time: t,
                duration: d,
                force: [0.0, 1.0, 0.0],
                torque: [0.0; 3],
                link: None,
            }],
            ..PlantSettings::default()
        };
        assert!(p(1.0, 0.1).check_pushes(0.005, 10.0).is_ok());
        for ((t, d), named) in [
            ((1.0, 0.003), "duration = 0.003 s is not a whole number of plant steps"),
            ((100.0, 0.1), "time = 100 s is after the walk's end at 10.000 s"),
            ((1.0, 1e-12), "must last at least one plant step"),
            ((1.0, 20.0), "duration = 20 s is longer than the 10.000 s walk"),
        ] {
            let e = p(t, d).check_pushes(0.005, 10.0).expect_err(named);
            assert!(e.contains(named), "{e}");
        }
    }
}
