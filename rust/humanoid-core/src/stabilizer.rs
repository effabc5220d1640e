//! Foot force difference control: the part of HRP-2's stabilizer that makes
//! the double support share the load as the plan says (Kajita et al.,
//! "Biped walking stabilization based on linear inverted pendulum tracking",
//! IROS 2010, §III-C).
//!
//! Why: with stiff position-controlled legs on stiff ground, how the weight
//! splits between two planted feet is decided by sub-millimetre height
//! errors, not by the plan. Measured in the co-simulation without it, the
//! landing foot touched down 25 ms early, bounced onto one edge and carried
//! under 50 N through the whole double support, so the centre of pressure
//! stayed on the old foot and the CoM overshot at lift-off. The law moves the
//! soles' height targets apart by Δz so that the measured force difference
//! f_R − f_L tracks the planned one:
//!
//!   dΔz/dt = K·((f_R − f_L) − (f_R,d − f_L,d)) − Δz / T
//!
//! with z_R += Δz/2 and z_L −= Δz/2. The leak 1/T returns the feet to the
//! plan's heights when the forces agree. The only measurement is each ankle
//! force sensor's normal force.

use crate::footstep::Side;
use crate::plan::{PhaseKind, TickReference};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootForceSettings {
    /// K, m/(N·s). With about 2e6 N/m of ground stiffness per foot, 3e-5
    /// corrects a force error with a 17 ms time constant, a third of the
    /// gain at which the 5 ms loop would oscillate.
    pub gain: f64,
    /// T, s.
    pub time_constant: f64,
    /// |Δz| never exceeds this, m.
    pub limit: f64,
    /// Below this total normal force (N) the robot is not standing: hold Δz.
    pub min_force: f64,
}

impl Default for FootForceSettings {
    fn default() -> Self {
        FootForceSettings { gain: 3e-5, time_constant: 1.0, limit: 0.01, min_force: 50.0 }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootForceControl {
    pub settings: FootForceSettings,
    dz: f64,
}

impl FootForceControl {
    pub fn new(settings: FootForceSettings) -> Self {
        FootForceControl { settings, dz: 0.0 }
    }

    /// Current offset Δz = z_R − z_L added to the plan, m.
    pub fn offset(&self) -> f64 {
        self.dz
    }

    /// The planned share of the total normal force carried by the right foot:
    /// the reference ZMP's position along the segment between the soles in
    /// double support, all or nothing in single support.
    pub fn right_share(r: &TickReference) -> f64 {
        match (r.phase, r.support) {
            (PhaseKind::SingleSupport, Some(Side::Right)) => 1.0,
            (PhaseKind::SingleSupport, _) => 0.0,
            _ => {
                let pr = r.feet[Side::Right.index()].pose.translation.xy();
                let pl = r.feet[Side::Left.index()].pose.translation.xy();
                let seg = pl - pr;
                let l2 = seg.norm_squared();
                if l2 < 1e-12 {
                    return 0.5;
                }
                1.0 - ((r.zmp - pr).dot(&seg) / l2).clamp(0.0, 1.0)
            }
        }
    }

    /// One control period with measured normal forces [right, left] (N).
    /// Without a measurement the offset only leaks back to zero.
    pub fn update(&mut self, r: &TickReference, measured: Option<[f64; 2]>, dt: f64) -> f64 {
        let s = self.settings;
        let mut rate = -self.dz / s.time_constant;
        if let Some([fr, fl]) = measured {
            let total = fr + fl;
            if total >= s.min_force {
                let share = Self::right_share(r);
                let desired = (2.0 * share - 1.0) * total;
                rate += s.gain * ((fr - fl) - desired);
            }
        }
        self.dz = (self.dz + dt * rate).clamp(-s.limit, s.limit);
        self.dz
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footstep::Footstep;
    use crate::gait::GaitParams;
    use crate::plan::WalkingPlan;
    use crate::se2::Se2;
    use nalgebra::Vector2;

    fn plan() -> WalkingPlan {
        let f = |side, x: f64, y: f64| Footstep { side, pose: Se2::new(x, y, 0.0), swing_height: None };
        let steps = vec![f(Side::Right, 0.0, -0.095), f(Side::Left, 0.0, 0.095), f(Side::Right, 0.2, -0.095), f(Side::Left, 0.4, 0.095), f(Side::Right, 0.4, -0.095)];
        let gait = GaitParams { com_height: 0.8, ..GaitParams::default() };
        WalkingPlan::new(steps, gait, Vector2::zeros(), 0.8, Vector2::zeros(), crate::footstep::test_sole()).unwrap()
    }

    #[test]
    fn share_follows_the_zmp_between_the_feet() {
        let p = plan();
        let standing = p.sample(0.5);
        assert!((FootForceControl::right_share(&standing) - 0.5).abs() < 1e-9, "ZMP midway at the start");
        let single = p.phases.iter().find(|ph| ph.kind == PhaseKind::SingleSupport).unwrap();
        let r = p.sample((single.t0 + single.t1) / 2.0);
        let expected = if r.support == Some(Side::Right) { 1.0 } else { 0.0 };
        assert_eq!(FootForceControl::right_share(&r), expected);
    }

    #[test]
    fn raises_the_overloaded_foot_and_leaks_back() {
        let p = plan();
        let r = p.sample(0.5);
        let mut c = FootForceControl::new(FootForceSettings::default());
        // The right foot carries 100 N more than its half: it must go up.
        let dz = c.update(&r, Some([330.0, 230.0]), 0.005);
        assert!((dz - 0.005 * 3e-5 * 100.0).abs() < 1e-15);
        for _ in 0..100 {
            c.update(&r, Some([330.0, 230.0]), 0.005);
        }
        assert!(c.offset() > dz);
        let before = c.offset();
        c.update(&r, None, 0.005);
        assert!((c.offset() - before * (1.0 - 0.005)).abs() < 1e-15, "only the leak without a measurement");
        let mut airborne = FootForceControl::new(FootForceSettings::default());
        assert_eq!(airborne.update(&r, Some([10.0, 5.0]), 0.005), 0.0, "no correction off the ground");
    }

    #[test]
    fn never_exceeds_its_limit() {
        let p = plan();
        let r = p.sample(0.5);
        let mut c = FootForceControl::new(FootForceSettings::default());
        for _ in 0..10_000 {
            c.update(&r, Some([560.0, 0.0]), 0.005);
        }
        assert_eq!(c.offset(), 0.01);
    }
}
