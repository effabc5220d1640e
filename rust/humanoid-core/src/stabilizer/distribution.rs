//! The desired ZMP made feasible and shared between the feet (Kajita et
//! al., IROS 2010, §III-B).
//!
//! The desired ZMP is first brought inside the support polygon of the feet
//! the plan has on the ground (shrunk by a margin): a ZMP outside it cannot
//! be produced. In double support it is then split: its projection on the
//! segment between the two sole frames gives each foot's share of the
//! normal force (what the foot force difference control tracks), and the
//! rest, perpendicular to that segment, is carried by both ankles as a
//! centre-of-pressure offset. In single support the support foot carries
//! everything. Kajita's paper and lipm_walking_controller's QP both reach
//! the same split when the friction cones do not bind, which they do not
//! on flat ground at walking speeds.

use crate::footstep::{Side, SoleShape};
use crate::plan::{PhaseKind, TickReference};
use crate::se2::Se2;
use crate::support::{closest_point, convex_hull, signed_distance};
use nalgebra::Vector2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// The desired ZMP inside the support polygon, world.
    pub zmp: Vector2<f64>,
    /// The share of the normal force the right foot should carry.
    pub right_share: f64,
    /// Each foot's desired centre of pressure, world; `None` for a swing foot.
    pub cops: [Option<Vector2<f64>>; 2],
}

fn clamp_into(p: Vector2<f64>, poly: &[Vector2<f64>]) -> Vector2<f64> {
    if signed_distance(&p, poly) >= 0.0 {
        p
    } else {
        closest_point(&p, poly)
    }
}

/// `sole` shrunk by `margin` on every side (never below a point).
fn shrunk(sole: &SoleShape, margin: f64) -> SoleShape {
    let m = |x: f64| (x - margin).max(1e-4);
    SoleShape { front: m(sole.front), rear: m(sole.rear), inner: m(sole.inner), outer: m(sole.outer), radius: 0.0 }
}

pub fn distribute(desired: Vector2<f64>, r: &TickReference, sole: &SoleShape, margin: f64) -> Distribution {
    let sole = shrunk(sole, margin);
    let pose = |s: Side| Se2::from_se3(&r.feet[s.index()].pose);
    let rect = |s: Side| sole.corners(s, &pose(s)).to_vec();
    match (r.phase, r.support) {
        (PhaseKind::SingleSupport, Some(s)) => {
            let zmp = clamp_into(desired, &rect(s));
            let mut cops = [None, None];
            cops[s.index()] = Some(zmp);
            Distribution { zmp, right_share: if s == Side::Right { 1.0 } else { 0.0 }, cops }
        }
        _ => {
            let mut pts = rect(Side::Right);
            pts.extend(rect(Side::Left));
            let zmp = clamp_into(desired, &convex_hull(&pts));
            let (pr, pl) = (r.feet[0].pose.translation.xy(), r.feet[1].pose.translation.xy());
            let seg = pl - pr;
            let l2 = seg.norm_squared();
            let t = if l2 < 1e-12 { 0.5 } else { ((zmp - pr).dot(&seg) / l2).clamp(0.0, 1.0) };
            let rest = zmp - (pr + seg * t);
            let cop = |s: Side, o: Vector2<f64>| Some(clamp_into(o + rest, &rect(s)));
            Distribution { zmp, right_share: 1.0 - t, cops: [cop(Side::Right, pr), cop(Side::Left, pl)] }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footstep::{test_sole, Footstep};
    use crate::gait::GaitParams;
    use crate::plan::WalkingPlan;

    fn plan() -> WalkingPlan {
        let f = |side, x: f64, y: f64| Footstep { side, pose: Se2::new(x, y, 0.0), swing_height: None };
        let steps = vec![f(Side::Right, 0.0, -0.095), f(Side::Left, 0.0, 0.095), f(Side::Right, 0.2, -0.095), f(Side::Left, 0.4, 0.095), f(Side::Right, 0.4, -0.095)];
        let gait = GaitParams { com_height: 0.8, ..GaitParams::default() };
        WalkingPlan::new(steps, gait, Vector2::zeros(), 0.8, Vector2::zeros(), test_sole()).unwrap()
    }

    #[test]
    fn double_support_shares_by_position_between_the_feet() {
        let p = plan();
        let r = p.sample(0.5);
        let d = distribute(Vector2::new(0.02, -0.095 + 0.19 * 0.25), &r, &test_sole(), 0.0);
        assert!((d.right_share - 0.75).abs() < 1e-9, "{}", d.right_share);
        // The part along x is carried by both ankles.
        for c in d.cops {
            assert!((c.unwrap().x - 0.02).abs() < 1e-9);
        }
    }

    #[test]
    fn single_support_clamps_into_the_support_sole() {
        let p = plan();
        let single = p.phases.iter().find(|ph| ph.kind == PhaseKind::SingleSupport).unwrap();
        let r = p.sample((single.t0 + single.t1) / 2.0);
        let s = r.support.unwrap();
        let foot = r.feet[s.index()].pose.translation.xy();
        let d = distribute(foot + Vector2::new(0.5, 0.0), &r, &test_sole(), 0.01);
        assert!((d.zmp.x - (foot.x + test_sole().front - 0.01)).abs() < 1e-9, "on the front edge less the margin: {}", d.zmp);
        assert!(d.cops[s.other().index()].is_none());
        assert_eq!(d.right_share, if s == Side::Right { 1.0 } else { 0.0 });
        let inside = foot + Vector2::new(0.01, 0.0);
        assert_eq!(distribute(inside, &r, &test_sole(), 0.01).zmp, inside, "a feasible ZMP is kept");
    }
}
