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
//! force sensor's normal force; the share comes from the distribution of
//! the stabilizer's desired ZMP ([`super::distribution`]).

use serde::Deserialize;

/// `[controller.stabilizer.foot_force]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FootForceSettings {
    pub enabled: bool,
    /// K, m/(N·s). The loop closes through the two feet's vertical
    /// stiffness in series: on the isotropic model of HRP-2's bush
    /// (`benallegue-2014`), 4e4 N/m per foot, the default 3e-4 corrects a
    /// force error with a 40 ms time constant, short enough for the 0.1 s
    /// double support; LAAS's bush, 6 times stiffer vertically, closes it
    /// 6 times faster, and walks every shipped scenario at this gain
    /// (README). lipm_walking_controller uses 1e-4 on HRP-2Kai and HRP-4.
    /// On rigid ankles (point contacts, about 2e6 N/m per foot) that gain
    /// would oscillate: 3e-5 suits them (a 17 ms time constant, a third of
    /// the gain at which the 5 ms loop oscillates).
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
        FootForceSettings {
            enabled: true,
            gain: 3e-4,
            time_constant: 1.0,
            limit: 0.01,
            min_force: 50.0,
        }
    }
}

impl FootForceSettings {
    pub fn validate(&self) -> Result<(), String> {
        let w = "controller.stabilizer.foot_force";
        crate::error::check(w, "gain", self.gain, 0.0, 1e-2)?;
        crate::error::check_time_constant(w, "time_constant", self.time_constant, 100.0)?;
        crate::error::check(w, "limit", self.limit, 0.0, 0.05)?;
        crate::error::check(w, "min_force", self.min_force, 0.0, 1000.0)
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

    /// One control period towards `right_share` (the share of the total
    /// normal force the right foot should carry, from the ZMP distribution)
    /// with measured normal forces [right, left] (N). Without a measurement,
    /// or switched off, the offset only leaks back to zero.
    pub fn update(&mut self, right_share: f64, measured: Option<[f64; 2]>, dt: f64) -> f64 {
        let s = self.settings;
        let mut rate = -self.dz / s.time_constant;
        if let (true, Some([fr, fl])) = (s.enabled, measured) {
            let total = fr + fl;
            if total >= s.min_force {
                let desired = (2.0 * right_share - 1.0) * total;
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

    #[test]
    fn raises_the_overloaded_foot_and_leaks_back() {
        // A leak time other than 1 s, so the leak's division shows.
        let mut c = FootForceControl::new(FootForceSettings {
            time_constant: 2.0,
            ..FootForceSettings::default()
        });
        // Even shares wanted; the right foot carries 100 N more than its half: it must go up.
        let dz = c.update(0.5, Some([330.0, 230.0]), 0.005);
        assert!((dz - 0.005 * 3e-4 * 100.0).abs() < 1e-15);
        for _ in 0..100 {
            c.update(0.5, Some([330.0, 230.0]), 0.005);
        }
        assert!(c.offset() > dz);
        let before = c.offset();
        c.update(0.5, None, 0.005);
        assert!(
            (c.offset() - before * (1.0 - 0.005 / 2.0)).abs() < 1e-15,
            "only the leak without a measurement"
        );
        let mut airborne = FootForceControl::new(FootForceSettings::default());
        assert_eq!(
            airborne.update(0.5, Some([10.0, 5.0]), 0.005),
            0.0,
            "no correction off the ground"
        );
        let mut off = FootForceControl::new(FootForceSettings {
            enabled: false,
            ..FootForceSettings::default()
        });
        assert_eq!(off.update(0.5, Some([330.0, 230.0]), 0.005), 0.0, "switched off");
    }

    #[test]
    fn tracks_an_uneven_share() {
        // 70 % wanted on the right: 392/168 N is on target, no correction.
        let mut c = FootForceControl::new(FootForceSettings::default());
        assert!(c.update(0.7, Some([392.0, 168.0]), 0.005).abs() < 1e-12);
        assert!(
            c.update(0.7, Some([280.0, 280.0]), 0.005) < 0.0,
            "the right foot underloaded goes down"
        );
    }

    #[test]
    fn never_exceeds_its_limit() {
        let mut c = FootForceControl::new(FootForceSettings::default());
        for _ in 0..10_000 {
            c.update(0.5, Some([560.0, 0.0]), 0.005);
        }
        assert_eq!(c.offset(), 0.01);
    }
}
