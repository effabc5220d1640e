//! HRP-2's sensors as the harness models them, from the plant's truth: the
//! ankle force/torque sensors, the chest IMU and the joint encoders. The
//! noise is drawn by the caller (its seeded streams stay its own) and
//! passed in as standard normal samples; the figures and their sources are
//! in `harness/sim/sensors.py`.

use nalgebra::{Rotation3, Vector3};

use crate::gait::GRAVITY;
use crate::se3::log_so3;

/// A reading's per-run bias and its white noise's standard deviation per
/// axis: reading = truth + bias + white · n, n standard normal.
#[derive(Clone, Debug)]
pub struct Noise<const N: usize> {
    pub bias: [f64; N],
    pub white: [f64; N],
}

impl<const N: usize> Noise<N> {
    fn apply(&self, truth: [f64; N], n: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| truth[i] + self.bias[i] + self.white[i] * n[i])
    }
}

/// The joints' calibration errors, as the plant has them: the joint sits at
/// gain · target + offset when its servo believes it at target.
#[derive(Clone, Debug, Default)]
pub struct Calibration {
    pub offsets: Option<Vec<f64>>,
    pub gains: Option<Vec<f64>>,
}

#[derive(Clone, Debug)]
pub struct SensorModels {
    /// The control period, s: the IMU's readings are means over it.
    pub period: f64,
    pub force_torque: Noise<12>,
    pub imu: Noise<6>,
    pub calibration: Calibration,
    /// The encoders' resolution, rad.
    pub encoder_step: f64,
    last: Option<(Rotation3<f64>, Vector3<f64>)>,
}

/// The IMU frame's true motion: its orientation, and its angular and
/// linear velocity in the world.
#[derive(Clone, Copy, Debug)]
pub struct ImuMotion {
    pub rotation: Rotation3<f64>,
    pub omega: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

/// One control period's readings.
#[derive(Clone, Debug, PartialEq)]
pub struct Readings {
    /// Right force, moment, left force, moment, each in its sensor's frame.
    pub force_torque: [f64; 12],
    /// Gyro (rad/s) then specific force (m/s²), in the IMU's frame.
    pub imu: [f64; 6],
    /// The angles the servos believe their joints at.
    pub encoders: Vec<f64>,
}

impl SensorModels {
    pub fn new(
        period: f64,
        force_torque: Noise<12>,
        imu: Noise<6>,
        calibration: Calibration,
        encoder_step: f64,
    ) -> Self {
        SensorModels {
            period,
            force_torque,
            imu,
            calibration,
            encoder_step,
            last: None,
        }
    }

    /// From the true ankle wrenches (force, moment per foot, sensor frames),
    /// the IMU frame's motion and the joints' true angles; `n_ft`, `n_imu`
    /// standard normal samples. Called once per control period.
    pub fn read(
        &mut self,
        wrenches: &[f64; 12],
        motion: &ImuMotion,
        joints: &[f64],
        n_ft: &[f64; 12],
        n_imu: &[f64; 6],
    ) -> Readings {
        let imu = self.imu_truth(motion);
        Readings {
            force_torque: self.force_torque.apply(*wrenches, n_ft),
            imu: self.imu.apply(imu, n_imu),
            encoders: self.encoders(joints),
        }
    }

    /// Both IMU readings are the means over the period, as a delta-angle and
    /// delta-velocity IMU gives them: an instantaneous sample would alias
    /// the chest's vibration on a fine plant step into the attitude. The
    /// first reading, with no period behind it, takes the instant's rate
    /// and no acceleration.
    fn imu_truth(&mut self, motion: &ImuMotion) -> [f64; 6] {
        let ImuMotion {
            rotation,
            omega,
            velocity,
        } = motion;
        let (gyro, a) = match self.last {
            None => (rotation.inverse() * omega, Vector3::zeros()),
            Some((r0, v0)) => (
                log_so3(&(r0.inverse() * rotation)) / self.period,
                (velocity - v0) / self.period,
            ),
        };
        self.last = Some((*rotation, *velocity));
        let specific = rotation.inverse() * (a + Vector3::new(0.0, 0.0, GRAVITY));
        [gyro.x, gyro.y, gyro.z, specific.x, specific.y, specific.z]
    }

    fn encoders(&self, joints: &[f64]) -> Vec<f64> {
        let c = &self.calibration;
        joints
            .iter()
            .enumerate()
            .map(|(i, &q)| {
                let mut e = q - c.offsets.as_ref().map_or(0.0, |o| o[i]);
                if let Some(g) = &c.gains {
                    e /= g[i];
                }
                (e / self.encoder_step).round_ties_even() * self.encoder_step
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet() -> SensorModels {
        SensorModels::new(
            0.005,
            Noise {
                bias: [0.0; 12],
                white: [0.0; 12],
            },
            Noise {
                bias: [0.0; 6],
                white: [0.0; 6],
            },
            Calibration::default(),
            1e-5,
        )
    }

    #[test]
    fn the_imu_reads_the_mean_rates_of_its_period() {
        // 2 rad/s about the body's own z for one period from a 0.1 rad roll,
        // and 1 m/s² along world x: the delta angle and the mean
        // acceleration, not the instant's rate passed in.
        let mut s = quiet();
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
        // Walking at 0.3 m/s along y: the acceleration is a difference of velocities.
        let walking = Vector3::new(0.0, 0.3, 0.0);
        s.read(
            &[0.0; 12],
            &ImuMotion {
                rotation: tilt,
                omega: Vector3::zeros(),
                velocity: walking,
            },
            &[],
            &[0.0; 12],
            &[0.0; 6],
        );
        let after = tilt * Rotation3::from_axis_angle(&Vector3::z_axis(), 2.0 * 0.005);
        let motion = ImuMotion {
            rotation: after,
            omega: after * Vector3::new(0.0, 0.0, 0.6),
            velocity: walking + Vector3::new(0.005, 0.0, 0.0),
        };
        let r = s.read(&[0.0; 12], &motion, &[], &[0.0; 12], &[0.0; 6]);
        let want_g = [0.0, 0.0, 2.0];
        let want_a = after.inverse() * Vector3::new(1.0, 0.0, GRAVITY);
        for i in 0..3 {
            assert!((r.imu[i] - want_g[i]).abs() < 1e-9, "{:?}", r.imu);
            assert!((r.imu[3 + i] - want_a[i]).abs() < 1e-9, "{:?}", r.imu);
        }
    }

    #[test]
    fn a_reading_is_the_truth_plus_its_bias_plus_its_white_noise() {
        // Standard normal draws scaled by each axis's 1σ, on top of the
        // run's bias: fz biased by 1 N, 2 N of noise drawn at 1.5σ; the
        // gyro's x biased by 0.01 rad/s, 0.002 drawn at −2σ.
        let mut ft = Noise {
            bias: [0.0; 12],
            white: [0.0; 12],
        };
        (ft.bias[2], ft.white[2]) = (1.0, 2.0);
        let mut imu = Noise {
            bias: [0.0; 6],
            white: [0.0; 6],
        };
        (imu.bias[0], imu.white[0]) = (0.01, 0.002);
        let mut s = SensorModels::new(0.005, ft, imu, Calibration::default(), 1e-5);
        let mut wrench = [0.0; 12];
        wrench[2] = 300.0;
        let (mut n_ft, mut n_imu) = ([0.0; 12], [0.0; 6]);
        n_ft[2] = 1.5;
        n_imu[0] = -2.0;
        let still = ImuMotion {
            rotation: Rotation3::identity(),
            omega: Vector3::zeros(),
            velocity: Vector3::zeros(),
        };
        let r = s.read(&wrench, &still, &[], &n_ft, &n_imu);
        assert_eq!(r.force_torque[2], 304.0);
        assert!(r.force_torque.iter().enumerate().all(|(i, &x)| i == 2 || x == 0.0));
        assert!((r.imu[0] - 0.006).abs() < 1e-15, "{:?}", r.imu);
        assert_eq!(r.imu[5], GRAVITY, "at rest the accelerometer reads g up");
    }

    #[test]
    fn encoders_read_what_the_servo_believes_not_the_joint() {
        let mut s = quiet();
        s.calibration = Calibration {
            offsets: Some(vec![0.01, -0.02]),
            gains: Some(vec![0.9, 1.0]),
        };
        let target = [0.3, -0.4];
        let true_angles = [target[0] * 0.9 + 0.01, target[1] - 0.02];
        let e = s.encoders(&true_angles);
        assert!((e[0] - 0.3).abs() < 1e-5 && (e[1] + 0.4).abs() < 1e-5, "{e:?}");
        // Resolution 1e-5 rad, ties to even as numpy rounds.
        let plain = quiet().encoders(&[0.123456789, 2.5e-5]);
        assert!(
            (plain[0] - 0.12346).abs() < 1e-12 && (plain[1] - 2e-5).abs() < 1e-15,
            "{plain:?}"
        );
    }
}
