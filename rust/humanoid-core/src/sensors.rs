//! What the robot's own sensors report, as the controller receives them:
//! the ankle six-axis force/torque sensors, the IMU and the joint encoders,
//! at the frames the robot file names. The models that make these readings
//! from the simulated plant live in the harness.

use crate::se2::Se2;
use nalgebra::{Vector2, Vector3};

/// One ankle sensor's reading: the force and moment that the ground, through
/// the sole, exerts on the ankle, at the sensor's origin, in its frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FootWrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl FootWrench {
    pub fn is_finite(&self) -> bool {
        self.force.iter().chain(self.moment.iter()).all(|x| x.is_finite())
    }

    /// The centre of pressure on the sole plane, `depth` below the sensor,
    /// in the sensor's x-y axes; `None` below `min_force` of normal force.
    /// The moment about the sole point p is M − p × F; its x-y part vanishes
    /// at the centre of pressure.
    pub fn cop(&self, depth: f64, min_force: f64) -> Option<Vector2<f64>> {
        let (f, m) = (self.force, self.moment);
        if f.z < min_force {
            return None;
        }
        Some(Vector2::new((-m.y - depth * f.x) / f.z, (m.x - depth * f.y) / f.z))
    }
}

/// What the two ankle sensors say of the contacts, in the world frame of the
/// plan: each sole is taken to be where the plan put it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootContacts {
    /// Normal force on each sole, [right, left], N.
    pub normal_forces: [f64; 2],
    /// Each foot's centre of pressure; `None` on an unloaded foot.
    pub cops: [Option<Vector2<f64>>; 2],
    /// Both feet's together (the measured ZMP); `None` in the air.
    pub zmp: Option<Vector2<f64>>,
}

impl FootContacts {
    /// `sensors`: each sensor's origin in its sole's frame (its axes are
    /// the sole's), m: above the sole by its depth, and on JVRC-1 behind
    /// the sole's centre. A foot under `min_force` of normal force has no
    /// centre of pressure.
    pub fn measure(wrenches: &[FootWrench; 2], feet: [Se2; 2], sensors: &[Vector3<f64>; 2], min_force: f64) -> Self {
        let mut cops = [None, None];
        let (mut sum, mut total) = (Vector2::zeros(), 0.0);
        for i in 0..2 {
            if let Some(local) = wrenches[i].cop(sensors[i].z, min_force) {
                let p = feet[i].transform_point(local + sensors[i].xy());
                cops[i] = Some(p);
                sum += p * wrenches[i].force.z;
                total += wrenches[i].force.z;
            }
        }
        FootContacts {
            normal_forces: [wrenches[0].force.z, wrenches[1].force.z],
            cops,
            zmp: (total > 0.0).then(|| sum / total),
        }
    }
}

/// The chest IMU: angular velocity (rad/s) and specific force (m/s², what
/// an accelerometer reads: acceleration minus gravity), both in its frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuReading {
    pub gyro: Vector3<f64>,
    pub accel: Vector3<f64>,
}

impl ImuReading {
    pub fn is_finite(&self) -> bool {
        self.gyro.iter().chain(self.accel.iter()).all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_of_pressure_of_a_point_force() {
        // 500 N pushing up at (0.03, −0.01) on a sole 0.02 m below the
        // sensor, with a 20 N forward shear: the moment at the sensor is
        // r × F with r = (0.03, −0.01, −0.02).
        let r = Vector3::new(0.03, -0.01, -0.02);
        let f = Vector3::new(20.0, 0.0, 500.0);
        let w = FootWrench {
            force: f,
            moment: r.cross(&f),
        };
        let p = w.cop(0.02, 10.0).unwrap();
        assert!((p - Vector2::new(0.03, -0.01)).norm() < 1e-12, "{p}");
        assert!(FootWrench {
            force: Vector3::new(0.0, 0.0, 5.0),
            ..w
        }
        .cop(0.02, 10.0)
        .is_none());
    }

    #[test]
    fn a_sensor_behind_its_soles_centre_reads_the_cop_in_the_soles_frame() {
        // JVRC-1's: 0.1077 m above the sole and 0.0303 m behind its centre.
        // A force at the sole's centre is 0.0303 m ahead of the sensor.
        let sensor = Vector3::new(-0.0303, 0.0012, 0.1077);
        let r = -sensor;
        let f = Vector3::new(0.0, 0.0, 600.0);
        let w = FootWrench {
            force: f,
            moment: r.cross(&f),
        };
        let feet = [Se2::new(1.0, -0.1, 0.0), Se2::new(1.0, 0.1, 0.0)];
        let c = FootContacts::measure(&[w, FootWrench::default()], feet, &[sensor; 2], 10.0);
        assert!(
            (c.cops[0].unwrap() - Vector2::new(1.0, -0.1)).norm() < 1e-12,
            "{:?}",
            c.cops
        );
        assert!(c.cops[1].is_none());
    }

    #[test]
    fn the_zmp_of_two_feet_weighs_their_cops_by_normal_force() {
        let at = |x: f64, y: f64, fz: f64| {
            let (r, f) = (Vector3::new(x, y, -0.02), Vector3::new(0.0, 0.0, fz));
            FootWrench {
                force: f,
                moment: r.cross(&f),
            }
        };
        let feet = [
            Se2::new(0.0, -0.1, 0.0),
            Se2::new(0.0, 0.1, std::f64::consts::FRAC_PI_2),
        ];
        let c = FootContacts::measure(
            &[at(0.02, 0.0, 300.0), at(0.01, 0.0, 100.0)],
            feet,
            &[Vector3::z() * 0.02; 2],
            10.0,
        );
        let (pr, pl) = (Vector2::new(0.02, -0.1), Vector2::new(0.0, 0.11));
        assert!(
            (c.cops[0].unwrap() - pr).norm() < 1e-12 && (c.cops[1].unwrap() - pl).norm() < 1e-12,
            "the left foot's x is the world's y"
        );
        assert!((c.zmp.unwrap() - (pr * 0.75 + pl * 0.25)).norm() < 1e-12);
        let air = FootContacts::measure(
            &[at(0.0, 0.0, 1.0), at(0.0, 0.0, 1.0)],
            feet,
            &[Vector3::z() * 0.02; 2],
            10.0,
        );
        assert!(air.zmp.is_none() && air.cops == [None, None]);
    }
}
