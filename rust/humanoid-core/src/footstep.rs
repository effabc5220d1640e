//! Footsteps and their validation against the leg's reach and self-collision.

use crate::error::ModelError;
use crate::model::RobotModel;
use crate::se2::{wrap_angle, Se2};
use nalgebra::Vector2;
use thiserror::Error;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    Right,
    Left,
}

crate::keyword::keyword!(Side { Right => "right", Left => "left" });

impl Side {
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
    /// +1 for left, −1 for right: the sign of the lateral offset from the waist.
    pub fn sign(self) -> f64 {
        match self {
            Side::Right => -1.0,
            Side::Left => 1.0,
        }
    }
    pub fn index(self) -> usize {
        match self {
            Side::Right => 0,
            Side::Left => 1,
        }
    }
}

/// Where a sole frame lands on the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footstep {
    pub side: Side,
    pub pose: Se2,
    /// Overrides the plan's swing height for the swing that lands here.
    pub swing_height: Option<f64>,
}

/// The sole's support rectangle in its own frame, the hull of its contact
/// points: x ∈ [−rear, front], lateral ∈ [−inner, outer] measured away from
/// the robot's centre line. The sole itself reaches `radius` further (the
/// contact spheres' radius), and the foot may reach further still:
/// [`SoleShape::outline`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleShape {
    pub front: f64,
    pub rear: f64,
    pub inner: f64,
    pub outer: f64,
    pub radius: f64,
    /// The foot's own extent (front, rear, inner, outer), where it reaches
    /// past the spheres (JVRC-1's foot over its sole); None: the spheres'.
    pub foot: Option<[f64; 4]>,
}

impl SoleShape {
    /// The robot's sole, from its robot file's `[sole]`: one source for the
    /// planner, the validators, the plots and the plant's contact points.
    pub fn of_robot(model: &RobotModel) -> Result<SoleShape, ModelError> {
        Ok(model.robot()?.sole)
    }

    /// The foot's physical extent: the support rectangle grown by the
    /// contact radius, or the foot's own where it reaches further.
    /// Clearances (between the feet, to obstacles) use it.
    pub fn outline(&self) -> SoleShape {
        let r = self.radius;
        let [front, rear, inner, outer] =
            self.foot
                .unwrap_or([self.front + r, self.rear + r, self.inner + r, self.outer + r]);
        SoleShape {
            front,
            rear,
            inner,
            outer,
            radius: 0.0,
            foot: None,
        }
    }

    /// Corners in the world for a foot of `side` at `pose`, counter-clockwise.
    pub fn corners(&self, side: Side, pose: &Se2) -> [Vector2<f64>; 4] {
        let (yl, yh) = match side {
            Side::Left => (-self.inner, self.outer),
            Side::Right => (-self.outer, self.inner),
        };
        [
            pose.transform_point(Vector2::new(-self.rear, yl)),
            pose.transform_point(Vector2::new(self.front, yl)),
            pose.transform_point(Vector2::new(self.front, yh)),
            pose.transform_point(Vector2::new(-self.rear, yh)),
        ]
    }
}

/// How far a swing foot may land from the support foot, in the support
/// sole's frame with the lateral axis pointing away from the support.
/// Each robot file's `[reach]` says how its figures follow from the legs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachLimits {
    pub forward: f64,
    pub backward: f64,
    pub lateral_min: f64,
    pub lateral_max: f64,
    pub yaw: f64,
    /// Minimum distance between the two sole rectangles.
    pub clearance: f64,
}

impl ReachLimits {
    /// Every figure positive and finite, the lateral range ordered.
    pub fn validate(&self) -> Result<(), String> {
        for (key, v) in [
            ("forward", self.forward),
            ("backward", self.backward),
            ("lateral_min", self.lateral_min),
            ("lateral_max", self.lateral_max),
            ("yaw", self.yaw),
            ("clearance", self.clearance),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 2.0) {
                return Err(format!("reach.{key} = {v} must be in (0, 2)"));
            }
        }
        if self.lateral_min >= self.lateral_max {
            return Err(format!(
                "reach.lateral_min = {} must be less than reach.lateral_max = {}",
                self.lateral_min, self.lateral_max
            ));
        }
        Ok(())
    }

    /// The robot's, from its robot file's `[reach]`.
    pub fn of_robot(model: &RobotModel) -> Result<ReachLimits, ModelError> {
        Ok(model.robot()?.reach)
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum StepError {
    #[error("footstep {step}: sides do not alternate ({side} follows {side})")]
    NotAlternating { step: usize, side: &'static str },
    #[error("footstep {step}: {axis} step of {value:.3} beyond the leg's reach ({limit:.3})")]
    OutOfReach {
        step: usize,
        axis: &'static str,
        value: f64,
        limit: f64,
    },
    #[error("footstep {step}: the feet would be {lateral:.3} m apart across the stance, closer than the {min:.3} m the two soles need")]
    TooClose { step: usize, lateral: f64, min: f64 },
    #[error(
        "footstep {step}: the {side} foot would land {by:.3} m on the wrong side of the other foot (crossed legs)"
    )]
    Crossed { step: usize, side: &'static str, by: f64 },
    #[error("footstep {step}: soles would overlap (gap {gap:.3} m, need {clearance:.3} m)")]
    Overlap { step: usize, gap: f64, clearance: f64 },
    #[error("footstep {step}: non-finite pose or swing height")]
    NonFinite { step: usize },
    #[error("footstep {step}: swing height {value} must be positive")]
    BadSwingHeight { step: usize, value: f64 },
    #[error("the footstep sequence needs the two initial feet and at least one step, got {0} footsteps")]
    TooShort(usize),
}

/// Checks one step: `swing` lands while `support` carries the robot.
pub fn check_step(
    step: usize,
    support: &Footstep,
    swing: &Footstep,
    limits: &ReachLimits,
    sole: &SoleShape,
) -> Result<(), StepError> {
    let rel = support.pose.relative(&swing.pose);
    let lateral = rel.y * swing.side.sign();
    let out = |axis, value, limit| {
        Err(StepError::OutOfReach {
            step,
            axis,
            value,
            limit,
        })
    };
    if rel.x > limits.forward {
        return out("forward", rel.x, limits.forward);
    }
    if -rel.x > limits.backward {
        return out("backward", -rel.x, limits.backward);
    }
    if lateral > limits.lateral_max {
        return out("lateral", lateral, limits.lateral_max);
    }
    if wrap_angle(rel.theta).abs() > limits.yaw {
        return out("yaw", wrap_angle(rel.theta).abs(), limits.yaw);
    }
    if lateral < 0.0 {
        return Err(StepError::Crossed {
            step,
            side: swing.side.name(),
            by: -lateral,
        });
    }
    if lateral < limits.lateral_min {
        return Err(StepError::TooClose {
            step,
            lateral,
            min: limits.lateral_min,
        });
    }
    let outline = sole.outline();
    let gap = polygon_gap(
        &outline.corners(support.side, &support.pose),
        &outline.corners(swing.side, &swing.pose),
    );
    if gap < limits.clearance {
        return Err(StepError::Overlap {
            step,
            gap,
            clearance: limits.clearance,
        });
    }
    Ok(())
}

/// Validates a whole sequence: `steps[0]`, `steps[1]` are the initial feet,
/// each later footstep swings the foot that landed two entries earlier.
pub fn validate_sequence(steps: &[Footstep], limits: &ReachLimits, sole: &SoleShape) -> Result<(), StepError> {
    if steps.len() < 3 {
        return Err(StepError::TooShort(steps.len()));
    }
    for (i, s) in steps.iter().enumerate() {
        if !s.pose.is_finite() || s.swing_height.is_some_and(|h| !h.is_finite()) {
            return Err(StepError::NonFinite { step: i });
        }
        if let Some(h) = s.swing_height {
            if h <= 0.0 {
                return Err(StepError::BadSwingHeight { step: i, value: h });
            }
        }
        if i > 0 && steps[i - 1].side == s.side {
            return Err(StepError::NotAlternating {
                step: i,
                side: s.side.name(),
            });
        }
    }
    for i in 1..steps.len() {
        check_step(i, &steps[i - 1], &steps[i], limits, sole)?;
    }
    Ok(())
}

/// Signed separation of two convex polygons: positive gap when apart
/// (a lower bound from the separating axes), negative when they intersect.
pub fn polygon_gap(a: &[Vector2<f64>], b: &[Vector2<f64>]) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for poly in [a, b] {
        for i in 0..poly.len() {
            let e = poly[(i + 1) % poly.len()] - poly[i];
            let n = Vector2::new(e.y, -e.x).normalize();
            let (amin, amax) = project(a, &n);
            let (bmin, bmax) = project(b, &n);
            best = best.max((bmin - amax).max(amin - bmax));
        }
    }
    best
}

fn project(p: &[Vector2<f64>], n: &Vector2<f64>) -> (f64, f64) {
    p.iter()
        .map(|v| v.dot(n))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d), hi.max(d)))
}

#[cfg(test)]
pub(crate) fn test_sole() -> SoleShape {
    SoleShape::of_robot(&crate::model::tests::hrp2()).expect("the model's soles")
}

#[cfg(test)]
pub(crate) fn test_reach() -> ReachLimits {
    ReachLimits::of_robot(&crate::model::tests::hrp2()).expect("the model's reach")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sole_comes_from_the_robot_file() {
        // models/hrp2/robot.toml: a 0.24 x 0.138 m sole, 0.015 m forward and
        // 0.01 m outward of the ankle, with a 5 mm contact sphere in each corner.
        let s = test_sole();
        for (got, want) in [
            (s.front, 0.13),
            (s.rear, 0.1),
            (s.inner, 0.054),
            (s.outer, 0.074),
            (s.radius, 0.005),
        ] {
            assert!((got - want).abs() < 1e-9, "{s:?}");
        }
        let o = s.outline();
        for (got, want) in [(o.front, 0.135), (o.rear, 0.105), (o.inner, 0.059), (o.outer, 0.079)] {
            assert!((got - want).abs() < 1e-9, "{o:?}");
        }
    }

    fn fs(side: Side, x: f64, y: f64, th: f64) -> Footstep {
        Footstep {
            side,
            pose: Se2::new(x, y, th),
            swing_height: None,
        }
    }

    fn seq_err(steps: &[Footstep]) -> StepError {
        validate_sequence(steps, &test_reach(), &test_sole()).unwrap_err()
    }

    #[test]
    fn a_normal_walk_passes() {
        let steps = [
            fs(Side::Right, 0.0, -0.095, 0.0),
            fs(Side::Left, 0.0, 0.095, 0.0),
            fs(Side::Right, 0.2, -0.095, 0.0),
            fs(Side::Left, 0.4, 0.095, 0.1),
        ];
        validate_sequence(&steps, &test_reach(), &test_sole()).unwrap();
    }

    #[test]
    fn each_error_names_the_step() {
        let r0 = fs(Side::Right, 0.0, -0.095, 0.0);
        let l0 = fs(Side::Left, 0.0, 0.095, 0.0);
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Left, 0.1, 0.095, 0.0)]),
            StepError::NotAlternating { step: 2, .. }
        ));
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Right, 0.5, -0.095, 0.0)]),
            StepError::OutOfReach {
                step: 2,
                axis: "forward",
                ..
            }
        ));
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Right, -0.3, -0.095, 0.0)]),
            StepError::OutOfReach {
                step: 2,
                axis: "backward",
                ..
            }
        ));
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Right, 0.0, -0.4, 0.0)]),
            StepError::OutOfReach {
                step: 2,
                axis: "lateral",
                ..
            }
        ));
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Right, 0.0, -0.095, 0.8)]),
            StepError::OutOfReach {
                step: 2,
                axis: "yaw",
                ..
            }
        ));
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Right, 0.05, 0.02, 0.0)]),
            StepError::TooClose { step: 2, .. }
        ));
        let e = seq_err(&[r0, l0, fs(Side::Right, 0.05, 0.02, 0.0)]).to_string();
        assert!(e.contains("0.075 m apart") && !e.contains("reach"), "{e}");
        let e = seq_err(&[r0, l0, fs(Side::Right, 0.05, 0.15, 0.0)]);
        assert!(
            matches!(
                e,
                StepError::Crossed {
                    step: 2,
                    side: "right",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("0.055 m on the wrong side"), "{e}");
        // Toes-in far enough that the inner corners meet, though the ankles are apart.
        let e = check_step(
            2,
            &l0,
            &fs(Side::Right, 0.12, -0.05, 0.5),
            &ReachLimits {
                lateral_min: 0.0,
                yaw: 1.0,
                ..test_reach()
            },
            &test_sole(),
        );
        assert!(matches!(e, Err(StepError::Overlap { step: 2, .. })), "{e:?}");
        assert!(matches!(
            seq_err(&[r0, l0, fs(Side::Right, f64::NAN, 0.0, 0.0)]),
            StepError::NonFinite { step: 2 }
        ));
        assert!(matches!(seq_err(&[r0, l0]), StepError::TooShort(2)));
        let e = seq_err(&[r0, l0, fs(Side::Right, 0.5, -0.095, 0.0)]).to_string();
        assert!(e.contains("footstep 2") && e.contains("forward"), "{e}");
    }

    #[test]
    fn polygon_gap_signs() {
        let sq = |x: f64| {
            [
                Vector2::new(x, 0.0),
                Vector2::new(x + 1.0, 0.0),
                Vector2::new(x + 1.0, 1.0),
                Vector2::new(x, 1.0),
            ]
        };
        assert!((polygon_gap(&sq(0.0), &sq(1.5)) - 0.5).abs() < 1e-12);
        assert!(polygon_gap(&sq(0.0), &sq(0.5)) < 0.0);
    }
}
