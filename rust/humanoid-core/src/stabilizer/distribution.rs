//! The desired ZMP made feasible and shared between the feet (Kajita et
//! al., IROS 2010, §III-B).
//!
//! The desired ZMP is first brought inside the support polygon of the feet
//! the plan has on the ground (shrunk by a margin): a ZMP outside it cannot
//! be produced. With both feet down it is then split: its projection on the
//! segment between the two sole frames gives each foot's share of the
//! normal force (what the foot force difference control tracks), and what
//! the shares leave of it is carried by both ankles as the same
//! centre-of-pressure offset from their sole frames, so the CoPs weigh back
//! to the ZMP. In single support the support foot carries everything.
//! Kajita's paper and lipm_walking_controller's QP both reach the
//! projection's split when the friction cones do not bind, which they do
//! not on flat ground at walking speeds.
//!
//! A double support next to a single support blends that split, over its
//! own time, into the single support's: the share at each end is the
//! neighbouring phase's (all on its support foot), and in the middle it is
//! the projection's, with weights |2τ − 1| and 1 − |2τ − 1| at progress τ.
//! The projection alone reaches all or nothing only when the desired ZMP is
//! on a sole frame, which the DCM feedback's ZMP is not: at each lift-off
//! the forces asked for stepped by 10–20 % of the weight, and the bush
//! feedforward turned that into a 5 mm step of the feet's heights in one
//! tick. The blend is continuous and never raises the split's gain on the
//! ZMP above the projection's. A split by the ZMP's distance to each sole
//! (Kajita's ratio) is continuous too, but across the gap between the soles
//! it has almost twice the projection's gain, and the feedforward then
//! rocked the standing robot: the naive baseline fell at 5 s instead of
//! 28 s.

use crate::footstep::{Side, SoleShape};
use crate::plan::{PhaseKind, TickReference, Transfer};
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
    SoleShape {
        front: m(sole.front),
        rear: m(sole.rear),
        inner: m(sole.inner),
        outer: m(sole.outer),
        radius: 0.0,
        foot: None,
    }
}

/// The right foot's share `projected` blended into the neighbouring single
/// support's (1 on the right foot, 0 on the left) with weight |2τ − 1|,
/// towards the one before in the first half of the double support and the
/// one after in the second; left alone next to standing.
fn blended(projected: f64, tr: &Transfer) -> f64 {
    let w = (2.0 * tr.progress - 1.0).abs();
    match if tr.progress < 0.5 { tr.from } else { tr.to } {
        Some(side) => (1.0 - w) * projected + w * if side == Side::Right { 1.0 } else { 0.0 },
        None => projected,
    }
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
            Distribution {
                zmp,
                right_share: if s == Side::Right { 1.0 } else { 0.0 },
                cops,
            }
        }
        _ => {
            let mut pts = rect(Side::Right);
            pts.extend(rect(Side::Left));
            let zmp = clamp_into(desired, &convex_hull(&pts));
            let (pr, pl) = (r.feet[0].pose.translation.xy(), r.feet[1].pose.translation.xy());
            let seg = pl - pr;
            let l2 = seg.norm_squared();
            let projected = if l2 < 1e-12 {
                0.5
            } else {
                1.0 - ((zmp - pr).dot(&seg) / l2).clamp(0.0, 1.0)
            };
            let share = r.transfer.map_or(projected, |tr| blended(projected, &tr));
            let rest = zmp - (pr * share + pl * (1.0 - share));
            let cop = |s: Side, o: Vector2<f64>| Some(clamp_into(o + rest, &rect(s)));
            Distribution {
                zmp,
                right_share: share,
                cops: [cop(Side::Right, pr), cop(Side::Left, pl)],
            }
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
        let f = |side, x: f64, y: f64| Footstep {
            side,
            pose: Se2::new(x, y, 0.0),
            swing_height: None,
        };
        let steps = vec![
            f(Side::Right, 0.0, -0.095),
            f(Side::Left, 0.0, 0.095),
            f(Side::Right, 0.2, -0.095),
            f(Side::Left, 0.4, 0.095),
            f(Side::Right, 0.4, -0.095),
        ];
        let gait = GaitParams {
            com_height: 0.8,
            ..GaitParams::default()
        };
        WalkingPlan::new(
            steps,
            gait,
            Vector2::zeros(),
            0.8,
            Vector2::zeros(),
            test_sole(),
            crate::footstep::test_reach(),
        )
        .unwrap()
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
    fn a_double_support_blends_from_one_single_support_into_the_next() {
        let p = plan();
        let i = (1..p.phases.len() - 1)
            .find(|&i| {
                p.phases[i].kind == PhaseKind::DoubleSupport
                    && p.phases[i - 1].kind == PhaseKind::SingleSupport
                    && p.phases[i + 1].kind == PhaseKind::SingleSupport
            })
            .expect("a double support between two steps");
        let (ds, before, after) = (
            p.phases[i],
            p.phases[i - 1].support(&p.footsteps).unwrap(),
            p.phases[i + 1].support(&p.footsteps).unwrap(),
        );
        assert_ne!(before, after);
        let share_of = |s: Side| if s == Side::Right { 1.0 } else { 0.0 };
        let at = |tau: f64| p.sample(ds.t0 + tau * (ds.t1 - ds.t0));
        // Midway between the sole frames and 2 mm off the segment between them: a projection of 0.5 whatever τ.
        let zmp = |r: &TickReference| {
            let (pr, pl) = (r.feet[0].pose.translation.xy(), r.feet[1].pose.translation.xy());
            let across = pl - pr;
            (pr + pl) / 2.0 + Vector2::new(across.y, -across.x).normalize() * 0.002
        };
        for (tau, want) in [
            (0.0, share_of(before)),
            (0.25, 0.5 * 0.5 + 0.5 * share_of(before)),
            (0.5, 0.5),
            (0.75, 0.5 * 0.5 + 0.5 * share_of(after)),
            (1.0 - 1e-9, share_of(after)),
        ] {
            let r = at(tau);
            let d = distribute(zmp(&r), &r, &test_sole(), 0.0);
            assert!(
                (d.right_share - want).abs() < 1e-6,
                "at τ = {tau}: {} instead of {want}",
                d.right_share
            );
            // What the share leaves is the CoPs' common offset, weighed back
            // to the ZMP while it fits in the soles (at the ends, a ZMP
            // between the feet does not: the CoP stops at the sole's edge).
            let (cr, cl) = (d.cops[0].unwrap(), d.cops[1].unwrap());
            if tau > 0.0 && tau < 0.9 {
                assert!(
                    (cr * d.right_share + cl * (1.0 - d.right_share) - zmp(&r)).norm() < 1e-9,
                    "at τ = {tau}: {cr} {cl}"
                );
            }
        }
    }

    #[test]
    fn the_share_does_not_step_when_single_support_begins_or_ends() {
        // A desired ZMP 2 cm ahead of and 1 cm beside the reference, as the
        // DCM feedback makes it: the share asked for must not step where
        // single support begins or ends (within a phase it moves with the
        // ZMP). By the projection alone, it stepped there by up to 10 % of
        // the weight.
        let p = plan();
        let sole = test_sole();
        let shares: Vec<(PhaseKind, f64)> = (0..p.n_ticks())
            .map(|k| {
                let r = p.sample(k as f64 * crate::gait::CONTROL_PERIOD);
                (
                    r.phase,
                    distribute(r.zmp + Vector2::new(0.02, 0.01), &r, &sole, 0.01).right_share,
                )
            })
            .collect();
        let mut switches = 0;
        for w in shares.windows(2) {
            if w[0].0 != w[1].0 && (w[0].0 == PhaseKind::SingleSupport || w[1].0 == PhaseKind::SingleSupport) {
                switches += 1;
                // One tick of the blend's own motion: at most 2 / 20 ticks of double support.
                assert!(
                    (w[0].1 - w[1].1).abs() < 0.02,
                    "the share steps at a change of phase: {:?} -> {:?}",
                    w[0],
                    w[1]
                );
            }
        }
        assert!(switches >= 4, "{switches}");
    }

    #[test]
    fn single_support_clamps_into_the_support_sole() {
        let p = plan();
        let single = p.phases.iter().find(|ph| ph.kind == PhaseKind::SingleSupport).unwrap();
        let r = p.sample((single.t0 + single.t1) / 2.0);
        let s = r.support.unwrap();
        let foot = r.feet[s.index()].pose.translation.xy();
        let d = distribute(foot + Vector2::new(0.5, 0.0), &r, &test_sole(), 0.01);
        assert!(
            (d.zmp.x - (foot.x + test_sole().front - 0.01)).abs() < 1e-9,
            "on the front edge less the margin: {}",
            d.zmp
        );
        assert!(d.cops[s.other().index()].is_none());
        assert_eq!(d.right_share, if s == Side::Right { 1.0 } else { 0.0 });
        let inside = foot + Vector2::new(0.01, 0.0);
        assert_eq!(
            distribute(inside, &r, &test_sole(), 0.01).zmp,
            inside,
            "a feasible ZMP is kept"
        );
    }
}
