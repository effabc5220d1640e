//! What the ground does to each foot, from the plant's generalized contact
//! forces rather than from its contacts one by one.
//!
//! A foot is the far end of a chain of six one-degree-of-freedom joints:
//! the bush's three slides and three hinges above a sole pad, or, on rigid
//! ankles, the leg's six hinges. Whatever touches the foot acts on those
//! joints only through its total wrench W = [m_o; f] about a point o:
//! τ_j = s_jᵀ W, where s_j = [ω_j; v_j(o)] is joint j's unit twist. Six
//! independent twists make that a 6 × 6 system, so the plant's joint-space
//! contact forces on the chain give W back exactly, in one array read
//! instead of a binding call per contact. The poses come from the model's
//! own kinematics at the plant's positions (the plant loads the same URDF),
//! the bush's from its six joint positions.
//!
//! A discrete plant's contact forces are those of the step just taken,
//! found at the configuration the step started from: the twists, the
//! contact points and the count of ground contacts are taken at that
//! configuration (the previous read), so W is the sum of the step's
//! contact forces, to rounding.

use std::sync::Arc;

use nalgebra::{Matrix6, Rotation3, Vector2, Vector3, Vector6};

use crate::kinematics::Kinematics;
use crate::model::{RobotModel, BASE_NV};
use crate::se3::Se3;
use crate::support::{centre_of_pressure, ContactZmp, GroundPlane};

/// The chain between a foot and its ankle link.
#[derive(Clone, Debug)]
pub enum Chain {
    /// The bush: slides along the mount's x, y, z, then hinges about yaw
    /// (z), roll (x) and pitch (y), all through the slid point, as the
    /// plant builds it. `mount` is the mount frame in the ankle link's
    /// frame; `q` the joints' indices in the plant's positions. The foot is
    /// the pad at the chain's end.
    Bush { mount: Se3, q: [usize; 6] },
    /// The leg's six hinges of the model, hip to ankle: the foot is the
    /// ankle link itself. A contact on another link of the leg (a shin on
    /// an obstacle) acts on those hinges too, and is then read as the
    /// foot's; the bush's pad is alone at the end of its chain.
    Leg { joints: [usize; 6] },
}

#[derive(Clone, Debug)]
pub struct Foot {
    /// The ankle link (a body of the model) and its force sensor's frame in it.
    pub ankle: usize,
    pub sensor: Se3,
    pub chain: Chain,
    /// Indices of the chain's six joints in the plant's velocities (and so
    /// in its generalized forces), in the order of the twists.
    pub tau: [usize; 6],
    /// The foot's contact spheres (centre, radius) in its body's frame.
    pub spheres: Vec<(Vector3<f64>, f64)>,
    /// The sole frame (the footprint) in the body's frame.
    pub sole: Se3,
}

/// One configuration's geometry: per foot the joints' twists about the
/// foot body's origin and that origin (world); every sole sphere's contact
/// point (midway between its deepest point and the plane) and its signed
/// depth below the plane (negative in the ground), both feet in order.
#[derive(Clone, Debug)]
struct Geometry {
    twists: [Matrix6<f64>; 2],
    origins: [Vector3<f64>; 2],
    spheres: Vec<(Vector3<f64>, f64)>,
}

impl Geometry {
    fn in_ground(&self) -> usize {
        self.spheres.iter().filter(|(_, d)| *d < 0.0).count()
    }
}

/// A read of both feet.
#[derive(Clone, Debug, PartialEq)]
pub struct FootReading {
    /// Each foot's total contact force, world.
    pub force: [Vector3<f64>; 2],
    /// Each foot's wrench in its ankle sensor's frame, [fx, fy, fz, mx,
    /// my, mz], the moment about the sensor's origin.
    pub wrench: [[f64; 6]; 2],
    /// The centre of pressure of both feet on the ground plane, the hull of
    /// the sole points in the ground and the margin; None below the
    /// minimum normal force.
    pub zmp: Option<ContactZmp>,
    /// Each sole frame's (x, y, yaw) on the ground now.
    pub soles: [[f64; 3]; 2],
    /// How many sole spheres were in the ground when the step began: the
    /// plant's ground contacts of that step.
    pub ground_contacts: usize,
    /// Whether a sole sphere entered or left the ground during the step,
    /// or rose fast in it: then the support polygon is uncertain.
    pub uncertain: bool,
}

#[derive(Clone, Debug)]
pub struct FootContacts {
    feet: [Foot; 2],
    model: Arc<RobotModel>,
    /// Per entry of the model's q, its index in the plant's q.
    q_map: Vec<usize>,
    ground: GroundPlane,
    min_force: f64,
    /// How far a sphere in the ground may rise in one step and still be
    /// sure to carry load.
    rise: f64,
    previous: Option<Geometry>,
    /// The last update's model positions and kinematics, kept for
    /// `BodyState` to reuse at the same configuration.
    q_model: Vec<f64>,
    kin: Kinematics,
}

impl FootContacts {
    /// `rise`: see `FootReading::uncertain`.
    pub fn new(
        feet: [Foot; 2],
        model: Arc<RobotModel>,
        q_map: Vec<usize>,
        ground: GroundPlane,
        min_force: f64,
        rise: f64,
    ) -> Self {
        let kin = Kinematics {
            poses: Vec::with_capacity(model.bodies.len()),
        };
        let ground = GroundPlane {
            point: ground.point,
            normal: ground.normal.normalize(),
        };
        FootContacts {
            feet,
            model,
            q_map,
            ground,
            min_force,
            rise,
            previous: None,
            q_model: Vec::new(),
            kin,
        }
    }

    /// The least lengths of the `tau` and `q` that `update` indexes.
    pub fn needs(&self) -> (usize, usize) {
        let tau = self.feet.iter().flat_map(|f| f.tau).max().map_or(0, |m| m + 1);
        let bush = self.feet.iter().filter_map(|f| match &f.chain {
            Chain::Bush { q, .. } => q.iter().max().copied(),
            Chain::Leg { .. } => None,
        });
        (tau, bush.chain(self.q_map.iter().copied()).max().map_or(0, |m| m + 1))
    }

    /// Whether the plant's positions `q` hold a base quaternion that is not
    /// zero: the kinematics of any other are not a pose.
    pub fn is_configuration(&self, q: &[f64]) -> bool {
        self.q_map[3..7].iter().map(|&i| q[i] * q[i]).sum::<f64>() > 1e-18
    }

    /// Reads both feet after a plant step from the plant's generalized
    /// contact forces `tau` and its positions `q`. The first read, before
    /// any step, takes the present configuration as the step's start.
    pub fn update(&mut self, tau: &[f64], q: &[f64]) -> FootReading {
        self.q_model.clear();
        self.q_model.extend(self.q_map.iter().map(|&i| q[i]));
        self.kin.update_unchecked(&self.model, &self.q_model);
        let kin = &self.kin;
        let ankles = [0, 1].map(|s| *kin.pose(self.feet[s].ankle));
        let sensors = [0, 1].map(|s| ankles[s].compose(&self.feet[s].sensor));
        let bodies = [0, 1].map(|s| match &self.feet[s].chain {
            Chain::Bush { mount, q: index } => pad_pose(&ankles[s].compose(mount), &index.map(|i| q[i])),
            Chain::Leg { .. } => ankles[s],
        });
        let now = self.geometry(kin, q, &ankles, &bodies);
        let start = self.previous.replace(now.clone()).unwrap_or_else(|| now.clone());
        let mut force = [Vector3::zeros(); 2];
        let mut moment = [Vector3::zeros(); 2];
        let mut wrench = [[0.0; 6]; 2];
        for s in 0..2 {
            let t = Vector6::from_fn(|i, _| tau[self.feet[s].tau[i]]);
            let w = solve_wrench(&start.twists[s], &t);
            let (m_o, f) = (w.fixed_rows::<3>(0).into_owned(), w.fixed_rows::<3>(3).into_owned());
            force[s] = f;
            moment[s] = m_o;
            let r = sensors[s].rotation.inverse();
            let (fs, ms) = (r * f, r * (m_o + (start.origins[s] - sensors[s].translation).cross(&f)));
            wrench[s] = [fs.x, fs.y, fs.z, ms.x, ms.y, ms.z];
        }
        // The support: the spheres in the ground at both ends of the step. A
        // sphere that stays in and does not rise fast carries load; one that
        // entered or left the ground during the step, or rose by `rise` or
        // more in it, may or may not have (the plant's contact force depends
        // on its velocity), which `uncertain` flags.
        let pairs = || {
            start
                .spheres
                .iter()
                .zip(&now.spheres)
                .map(|((p, d0), (_, d1))| (p, *d0, *d1))
        };
        let support: Vec<Vector2<f64>> = pairs()
            .filter(|(_, d0, d1)| *d0 < 0.0 && *d1 < 0.0)
            .map(|(p, _, _)| p.xy())
            .collect();
        let uncertain = pairs().any(|(_, d0, d1)| (d0 < 0.0) != (d1 < 0.0) || (d0 < 0.0 && d1 - d0 >= self.rise));
        let zmp = self.centre_of_pressure(&force, &moment, &start, &support);
        let soles = [0, 1].map(|s| {
            let sole = bodies[s].compose(&self.feet[s].sole);
            let r = sole.rotation.matrix();
            [sole.translation.x, sole.translation.y, r[(1, 0)].atan2(r[(0, 0)])]
        });
        FootReading {
            force,
            wrench,
            zmp,
            soles,
            ground_contacts: start.in_ground(),
            uncertain,
        }
    }

    /// The model, its positions at the last update and their kinematics.
    pub fn kinematics(&self) -> (&Arc<RobotModel>, &[f64], &Kinematics) {
        (&self.model, &self.q_model, &self.kin)
    }

    fn geometry(&self, kin: &Kinematics, q: &[f64], ankles: &[Se3; 2], bodies: &[Se3; 2]) -> Geometry {
        let mut twists = [Matrix6::zeros(); 2];
        let mut origins = [Vector3::zeros(); 2];
        let mut spheres = Vec::new();
        for s in 0..2 {
            let foot = &self.feet[s];
            origins[s] = bodies[s].translation;
            twists[s] = match &foot.chain {
                Chain::Bush { mount, q: index } => {
                    bush_twists(&ankles[s].compose(mount), &index.map(|i| q[i]), &origins[s])
                }
                Chain::Leg { joints } => {
                    let jac = kin.frame_jacobian(&self.model, foot.ankle, &Vector3::zeros());
                    Matrix6::from_fn(|r, c| jac[(r, BASE_NV + joints[c])])
                }
            };
            for (c, r) in &foot.spheres {
                let centre = bodies[s].transform_point(c);
                let depth = self.ground.normal.dot(&(centre - self.ground.point)) - r;
                spheres.push((centre - self.ground.normal * (r + depth / 2.0), depth));
            }
        }
        Geometry {
            twists,
            origins,
            spheres,
        }
    }

    fn centre_of_pressure(
        &self,
        force: &[Vector3<f64>; 2],
        moment: &[Vector3<f64>; 2],
        start: &Geometry,
        support: &[Vector2<f64>],
    ) -> Option<ContactZmp> {
        let g = self.ground.point;
        let f = force[0] + force[1];
        let m = (0..2).fold(Vector3::zeros(), |acc, s| {
            acc + moment[s] + (start.origins[s] - g).cross(&force[s])
        });
        centre_of_pressure(&f, &m, support, &self.ground, self.min_force)
    }
}

/// The pad's pose at the end of the bush mounted at `mount` (world), its
/// joints at `q` (x, y, z, yaw, roll, pitch): slid, then yawed, rolled and
/// pitched.
pub fn pad_pose(mount: &Se3, q: &[f64; 6]) -> Se3 {
    bush_link_poses(mount, q)[5]
}

/// The pose of each bush joint's child link, mount to pad (the last is the
/// pad), the joints at `q`.
pub fn bush_link_poses(mount: &Se3, q: &[f64; 6]) -> [Se3; 6] {
    let hinge =
        |axis: &nalgebra::Unit<Vector3<f64>>, a: f64| Se3::new(Rotation3::from_axis_angle(axis, a), Vector3::zeros());
    let x = mount.compose(&Se3::from_translation(Vector3::new(q[0], 0.0, 0.0)));
    let y = mount.compose(&Se3::from_translation(Vector3::new(q[0], q[1], 0.0)));
    let z = mount.compose(&Se3::from_translation(Vector3::new(q[0], q[1], q[2])));
    let yaw = z.compose(&hinge(&Vector3::z_axis(), q[3]));
    let roll = yaw.compose(&hinge(&Vector3::x_axis(), q[4]));
    let pitch = roll.compose(&hinge(&Vector3::y_axis(), q[5]));
    [x, y, z, yaw, roll, pitch]
}

/// The bush joints' unit twists about `origin` (world), the mount at
/// `mount` and the joints at `q` (x, y, z, yaw, roll, pitch).
pub fn bush_twists(mount: &Se3, q: &[f64; 6], origin: &Vector3<f64>) -> Matrix6<f64> {
    let r = mount.rotation;
    let hinge = mount.transform_point(&Vector3::new(q[0], q[1], q[2]));
    let yawed = r * Rotation3::from_axis_angle(&Vector3::z_axis(), q[3]);
    let rolled = yawed * Rotation3::from_axis_angle(&Vector3::x_axis(), q[4]);
    let axes = [
        r * Vector3::x(),
        r * Vector3::y(),
        r * Vector3::z(),
        r * Vector3::z(),
        yawed * Vector3::x(),
        rolled * Vector3::y(),
    ];
    let mut twists = Matrix6::zeros();
    for (j, a) in axes.iter().enumerate() {
        let (w, v) = if j < 3 {
            (Vector3::zeros(), *a)
        } else {
            (*a, a.cross(&(origin - hinge)))
        };
        twists.fixed_view_mut::<3, 1>(0, j).copy_from(&w);
        twists.fixed_view_mut::<3, 1>(3, j).copy_from(&v);
    }
    twists
}

/// W with twistsᵀ W = tau; least squares if the chain is singular.
fn solve_wrench(twists: &Matrix6<f64>, tau: &Vector6<f64>) -> Vector6<f64> {
    let a = twists.transpose();
    a.lu().solve(tau).unwrap_or_else(|| {
        a.svd(true, true)
            .solve(tau, 1e-12)
            .unwrap_or_else(|_| Vector6::repeat(f64::NAN))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tests::hrp2;
    use crate::support::contact_zmp;

    fn mount() -> Se3 {
        Se3::new(
            Rotation3::from_euler_angles(0.1, -0.2, 0.7),
            Vector3::new(0.3, -0.1, 0.05),
        )
    }

    #[test]
    fn the_bush_twists_are_the_pads_motion_per_joint() {
        // Each twist must be the pad's velocity (about the pad's origin) when
        // its joint alone moves at unit rate, by finite differences of the pose.
        let q = [0.002, -0.001, 0.003, 0.05, -0.03, 0.04];
        let m = mount();
        let origin = pad_pose(&m, &q).translation;
        let twists = bush_twists(&m, &q, &origin);
        let h = 1e-6;
        for j in 0..6 {
            let (mut lo, mut hi) = (q, q);
            lo[j] -= h;
            hi[j] += h;
            let (a, b) = (pad_pose(&m, &lo), pad_pose(&m, &hi));
            let v = (b.translation - a.translation) / (2.0 * h);
            let w = crate::se3::log_so3(&(b.rotation * a.rotation.inverse())) / (2.0 * h);
            let col = twists.column(j);
            assert!(
                (col.fixed_rows::<3>(0) - w).norm() < 1e-8,
                "joint {j}: ω {w:?} against {:?}",
                col.fixed_rows::<3>(0)
            );
            assert!(
                (col.fixed_rows::<3>(3) - v).norm() < 1e-8,
                "joint {j}: v {v:?} against {:?}",
                col.fixed_rows::<3>(3)
            );
        }
    }

    /// `FootContacts::rise` in these tests, m.
    const RISE: f64 = 1e-4;

    /// The "plant" of these tests: the model's q, then six bush positions per foot.
    struct Rig {
        model: Arc<RobotModel>,
        q: Vec<f64>,
        ankles: [usize; 2],
        sensor: Se3,
    }

    fn rig(bush: [[f64; 6]; 2]) -> Rig {
        let model = Arc::new(hrp2());
        let mut q = vec![0.0; model.nq()];
        q[2] = 0.65;
        q[3] = 1.0;
        for (name, a) in [
            ("RLEG_JOINT2", -0.4),
            ("RLEG_JOINT3", 0.8),
            ("RLEG_JOINT4", -0.4),
            ("LLEG_JOINT2", -0.3),
            ("LLEG_JOINT3", 0.7),
            ("LLEG_JOINT4", -0.35),
            ("RLEG_JOINT1", 0.05),
        ] {
            q[7 + model.joint(name).unwrap()] = a;
        }
        q.extend(bush.iter().flatten());
        let ankles = [model.body("RLEG_LINK5").unwrap(), model.body("LLEG_LINK5").unwrap()];
        Rig {
            model,
            q,
            ankles,
            sensor: Se3::from_translation(Vector3::new(0.0, 0.0, -0.02)),
        }
    }

    impl Rig {
        fn contacts(&self, chains: [Chain; 2], tau: [[usize; 6]; 2]) -> FootContacts {
            self.contacts_on(chains, tau, vec![], GroundPlane::FLAT)
        }

        /// With `spheres` under the right foot (none under the left) and the ground at `ground`.
        fn contacts_on(
            &self,
            chains: [Chain; 2],
            tau: [[usize; 6]; 2],
            spheres: Vec<(Vector3<f64>, f64)>,
            ground: GroundPlane,
        ) -> FootContacts {
            let [c0, c1] = chains;
            let foot = |s: usize, chain, spheres| Foot {
                ankle: self.ankles[s],
                sensor: self.sensor,
                chain,
                tau: tau[s],
                spheres,
                sole: Se3::identity(),
            };
            let map = (0..self.model.nq()).collect();
            FootContacts::new(
                [foot(0, c0, spheres), foot(1, c1, vec![])],
                self.model.clone(),
                map,
                ground,
                1.0,
                RISE,
            )
        }

        fn kin(&self) -> Kinematics {
            Kinematics::compute_unchecked(&self.model, &self.q[..self.model.nq()])
        }
    }

    /// What `read` must give for point forces `fs` at `pts` on each foot:
    /// each foot's wrench at its sensor, in the sensor's frame, and the CoP.
    fn check_sums(r: &Rig, read: &FootReading, pts: &[[Vector3<f64>; 2]; 2], fs: &[[Vector3<f64>; 2]; 2]) {
        let kin = r.kin();
        let sensors = [0, 1].map(|s| kin.pose(r.ankles[s]).compose(&r.sensor));
        for s in 0..2 {
            let f: Vector3<f64> = fs[s].iter().sum();
            let m: Vector3<f64> = pts[s]
                .iter()
                .zip(&fs[s])
                .map(|(p, fi)| (p - sensors[s].translation).cross(fi))
                .sum();
            let r = sensors[s].rotation.inverse();
            let (fe, me) = (r * f, r * m);
            let want = [fe.x, fe.y, fe.z, me.x, me.y, me.z];
            for (i, (got, want)) in read.wrench[s].iter().zip(want).enumerate() {
                assert!((got - want).abs() < 1e-8, "foot {s} axis {i}: {got} against {want}");
            }
            assert!((read.force[s] - f).norm() < 1e-9);
        }
        let all_p: Vec<Vector3<f64>> = pts.iter().flatten().copied().collect();
        let all_f: Vec<Vector3<f64>> = fs.iter().flatten().copied().collect();
        let direct = contact_zmp(&all_p, &all_f, &GroundPlane::FLAT, 1.0).unwrap();
        let cop = read.zmp.as_ref().expect("loaded").cop;
        assert!((cop - direct.cop).norm() < 1e-9, "{cop:?} against {:?}", direct.cop);
    }

    fn forces() -> [[Vector3<f64>; 2]; 2] {
        [
            [Vector3::new(3.0, -1.0, 120.0), Vector3::new(-2.0, 4.0, 80.0)],
            [Vector3::new(1.0, 1.0, 200.0), Vector3::new(0.5, -3.0, 50.0)],
        ]
    }

    /// Points a few centimetres around a foot body's origin, below it.
    fn points_under(body: &Se3) -> [Vector3<f64>; 2] {
        [
            body.transform_point(&Vector3::new(0.08, -0.03, -0.1)),
            body.transform_point(&Vector3::new(-0.05, 0.04, -0.1)),
        ]
    }

    #[test]
    fn on_bushes_the_wrenches_and_the_cop_are_the_point_forces_sums() {
        // Point forces on both pads, their joint-space forces through the
        // points' velocities per bush joint rate (τ_j = Σ v_p,j · f), and what
        // `FootContacts` makes of them against the direct sums.
        let bush = [
            [0.001, 0.002, -0.003, 0.02, 0.01, -0.02],
            [-0.002, 0.0, 0.001, -0.01, 0.03, 0.02],
        ];
        let r = rig(bush);
        let nq = r.model.nq();
        let index = |s: usize| [0, 1, 2, 3, 4, 5].map(|i| nq + 6 * s + i);
        let mounts = [
            mount(),
            Se3::new(
                Rotation3::from_euler_angles(-0.05, 0.02, 0.3),
                Vector3::new(0.01, 0.0, -0.1),
            ),
        ];
        let mut contacts = r.contacts(
            [
                Chain::Bush {
                    mount: mounts[0],
                    q: index(0),
                },
                Chain::Bush {
                    mount: mounts[1],
                    q: index(1),
                },
            ],
            [index(0), index(1)].map(|i| i.map(|j| j - nq)),
        );
        let kin = r.kin();
        let (pts, fs) = (
            [0, 1].map(|s| points_under(&pad_pose(&kin.pose(r.ankles[s]).compose(&mounts[s]), &bush[s]))),
            forces(),
        );
        let mut tau = vec![0.0; 12];
        for s in 0..2 {
            let m = kin.pose(r.ankles[s]).compose(&mounts[s]);
            let origin = pad_pose(&m, &bush[s]).translation;
            let twists = bush_twists(&m, &bush[s], &origin);
            for (p, f) in pts[s].iter().zip(&fs[s]) {
                for j in 0..6 {
                    let w = twists.fixed_view::<3, 1>(0, j).into_owned();
                    let v = twists.fixed_view::<3, 1>(3, j) + w.cross(&(p - origin));
                    tau[6 * s + j] += v.dot(f);
                }
            }
        }
        check_sums(&r, &contacts.update(&tau, &r.q), &pts, &fs);
    }

    #[test]
    fn on_legs_the_wrenches_and_the_cop_are_the_point_forces_sums() {
        // Rigid ankles: point forces on the ankle links, their joint forces
        // through the model's point Jacobians (τ = J_pᵀ f).
        let r = rig([[0.0; 6]; 2]);
        let legs = ["RLEG", "LLEG"]
            .map(|side| [0, 1, 2, 3, 4, 5].map(|i| r.model.joint(&format!("{side}_JOINT{i}")).unwrap()));
        let mut contacts = r.contacts(
            [Chain::Leg { joints: legs[0] }, Chain::Leg { joints: legs[1] }],
            legs.map(|j| j.map(|i| BASE_NV + i)),
        );
        let kin = r.kin();
        let (pts, fs) = ([0, 1].map(|s| points_under(kin.pose(r.ankles[s]))), forces());
        let mut tau = vec![0.0; r.model.nv()];
        for s in 0..2 {
            for (p, f) in pts[s].iter().zip(&fs[s]) {
                let local = kin.pose(r.ankles[s]).inverse().transform_point(p);
                let jac = kin.frame_jacobian(&r.model, r.ankles[s], &local);
                for (c, t) in tau.iter_mut().enumerate() {
                    *t += jac.fixed_view::<3, 1>(3, c).dot(f);
                }
            }
        }
        check_sums(&r, &contacts.update(&tau, &r.q), &pts, &fs);
    }

    #[test]
    fn the_geometry_is_the_one_the_step_started_from() {
        // The same joint forces read at a moved configuration still give the
        // wrench of the first one: the twists of the previous read apply.
        let r = rig([[0.0; 6]; 2]);
        let nq = r.model.nq();
        let index = |s: usize| [0, 1, 2, 3, 4, 5].map(|i| nq + 6 * s + i);
        let mut contacts = r.contacts(
            [
                Chain::Bush {
                    mount: mount(),
                    q: index(0),
                },
                Chain::Bush {
                    mount: mount(),
                    q: index(1),
                },
            ],
            [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9, 10, 11]],
        );
        let mut moved = r.q.clone();
        moved[nq + 3] = 0.3; // the right pad yawed 0.3 rad
        let tau = [1.0, 2.0, 3.0, 0.4, 0.5, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let first = contacts.update(&tau, &r.q);
        let second = contacts.update(&tau, &moved);
        for (a, b) in first.wrench[0].iter().zip(second.wrench[0]) {
            // Only the sensor frame is the same: the wrench about it is.
            assert!(
                (a - b).abs() < 1e-12,
                "{:?} against {:?}",
                first.wrench[0],
                second.wrench[0]
            );
        }
        let third = contacts.update(&tau, &moved);
        assert!(
            (0..6).any(|i| (third.wrench[0][i] - first.wrench[0][i]).abs() > 1e-3),
            "the yawed twists give another wrench"
        );
    }

    fn bushes(nq: usize, mounts: [Se3; 2]) -> [Chain; 2] {
        [0, 1].map(|s| Chain::Bush {
            mount: mounts[s],
            q: [0, 1, 2, 3, 4, 5].map(|i| nq + 6 * s + i),
        })
    }

    const BUSH_TAU: [[usize; 6]; 2] = [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9, 10, 11]];

    /// A bush mounted 0.1 m below the ankle, square to it.
    fn flat_mount() -> Se3 {
        Se3::from_translation(Vector3::new(0.0, 0.0, -0.1))
    }

    /// Four 1 cm spheres at a sole's corners (0.2 × 0.1 m), at heights `z` in the pad's frame.
    fn corner_spheres(z: [f64; 4]) -> Vec<(Vector3<f64>, f64)> {
        [(0.1, 0.05), (-0.1, 0.05), (-0.1, -0.05), (0.1, -0.05)]
            .iter()
            .zip(z)
            .map(|(&(x, y), z)| (Vector3::new(x, y, z), 0.01))
            .collect()
    }

    #[test]
    fn the_support_is_the_spheres_in_the_ground_at_both_ends_of_the_step() {
        // Four spheres under the right pad at different heights, the ground
        // between the second and third lowest, the pad slid down and up
        // along its bush between reads.
        let r = rig([[0.0; 6]; 2]);
        let nq = r.model.nq();
        let flat = flat_mount();
        let spheres = corner_spheres([0.0, 0.001, 0.002, 0.004]);
        let mount = r.kin().pose(r.ankles[0]).compose(&flat);
        // A sphere's bottom with the right bush slid by dz and rolled by `roll`.
        let bottom_at = |i: usize, dz: f64, roll: f64| {
            pad_pose(&mount, &[0.0, 0.0, dz, 0.0, roll, 0.0])
                .transform_point(&spheres[i].0)
                .z
                - spheres[i].1
        };
        let bottom = |i: usize, dz: f64| bottom_at(i, dz, 0.0);
        let mut order = [0, 1, 2, 3];
        order.sort_by(|&a, &b| bottom(a, 0.0).total_cmp(&bottom(b, 0.0)));
        let plane = (bottom(order[1], 0.0) + bottom(order[2], 0.0)) / 2.0;
        let ground = GroundPlane {
            point: Vector3::new(0.0, 0.0, plane),
            normal: Vector3::z(),
        };
        let mut contacts = r.contacts_on(bushes(nq, [flat, flat]), BUSH_TAU, spheres.clone(), ground);
        // 500 N up the right bush's slide: a load on the right pad alone.
        let mut tau = [0.0; 12];
        tau[2] = 500.0;
        let mut read_rolled = |dz: f64, roll: f64| {
            let mut q = r.q.clone();
            q[nq + 2] = dz;
            q[nq + 4] = roll;
            contacts.update(&tau, &q)
        };
        // Which spheres the support polygon's corners are, by their place
        // on the ground (0.1 m apart).
        let places: Vec<Vector2<f64>> = spheres
            .iter()
            .map(|(c, _)| pad_pose(&mount, &[0.0; 6]).transform_point(c).xy())
            .collect();
        let hull = |reading: &FootReading| -> Vec<usize> {
            let mut at: Vec<usize> = reading
                .zmp
                .as_ref()
                .expect("loaded")
                .hull
                .iter()
                .map(|p| {
                    (0..4)
                        .min_by(|&a, &b| (places[a] - p).norm().total_cmp(&(places[b] - p).norm()))
                        .unwrap()
                })
                .collect();
            at.sort();
            at
        };
        let set = |ids: &[usize]| {
            let mut v = ids.to_vec();
            v.sort();
            v
        };
        let (two, three) = (set(&order[..2]), set(&order[..3]));
        let first = read_rolled(0.0, 0.0);
        assert_eq!(
            (first.ground_contacts, first.uncertain, hull(&first)),
            (2, false, two.clone())
        );
        // Slid down until the third lowest is in the ground, the highest not.
        let down = plane - bottom(order[2], 0.0) - 2.0 * RISE;
        assert!(bottom(order[2], down) < plane && bottom(order[3], down) > plane);
        let entered = read_rolled(down, 0.0);
        assert_eq!(
            (entered.ground_contacts, entered.uncertain, hull(&entered)),
            (2, true, two.clone()),
            "counted from the step's start; a sphere entered"
        );
        let rest = read_rolled(down, 0.0);
        assert_eq!(
            (rest.ground_contacts, rest.uncertain, hull(&rest)),
            (3, false, three.clone())
        );
        // Rising by more than `rise`, still in the ground: uncertain; by less: not.
        let up = down + 1.2 * RISE;
        assert!(bottom(order[2], up) < plane);
        let rising = read_rolled(up, 0.0);
        assert_eq!(
            (rising.ground_contacts, rising.uncertain, hull(&rising)),
            (3, true, three.clone())
        );
        let slow = read_rolled(up + 0.4 * RISE, 0.0);
        assert_eq!(
            (slow.ground_contacts, slow.uncertain, hull(&slow)),
            (3, false, three.clone())
        );
        let left = read_rolled(0.0, 0.0);
        assert_eq!(
            (left.ground_contacts, left.uncertain, hull(&left)),
            (3, true, two.clone()),
            "a sphere left the ground"
        );
        // Rolled so that the two in the air rise faster than `rise` and the
        // two in the ground sink: what moves in the air says nothing of the support.
        let roll = [4e-3, -4e-3]
            .into_iter()
            .find(|&a| order[2..].iter().all(|&i| bottom_at(i, 0.0, a) - bottom(i, 0.0) > RISE))
            .expect("a roll lifting the two in the air");
        assert!(order[..2].iter().all(|&i| bottom_at(i, 0.0, roll) < bottom(i, 0.0)));
        read_rolled(0.0, 0.0);
        let rolled = read_rolled(0.0, roll);
        assert_eq!(
            (rolled.ground_contacts, rolled.uncertain, hull(&rolled)),
            (2, false, two)
        );
    }

    #[test]
    fn a_read_needs_the_chains_joints_and_a_base_that_is_a_rotation() {
        let r = rig([[0.0; 6]; 2]);
        let (nq, nv) = (r.model.nq(), r.model.nv());
        let on_bushes = r.contacts(bushes(nq, [mount(), mount()]), BUSH_TAU);
        assert_eq!(on_bushes.needs(), (12, nq + 12));
        let legs = ["RLEG", "LLEG"]
            .map(|side| [0, 1, 2, 3, 4, 5].map(|i| r.model.joint(&format!("{side}_JOINT{i}")).unwrap()));
        let on_legs = r.contacts(
            [Chain::Leg { joints: legs[0] }, Chain::Leg { joints: legs[1] }],
            legs.map(|j| j.map(|i| BASE_NV + i)),
        );
        let last_leg_velocity = BASE_NV + legs.iter().flatten().max().unwrap();
        assert!(last_leg_velocity < nv);
        assert_eq!(on_legs.needs(), (last_leg_velocity + 1, nq));
        assert!(on_legs.is_configuration(&r.q));
        let mut q = r.q.clone();
        q[3..7].copy_from_slice(&[0.0; 4]);
        assert!(!on_legs.is_configuration(&q), "a zero quaternion");
        q[3..7].copy_from_slice(&[1e-10, 0.0, 1e-10, 0.0]);
        assert!(!on_legs.is_configuration(&q), "a quaternion of 1e-10");
        q[3..7].copy_from_slice(&[0.0, 0.0, 0.6, 0.8]);
        assert!(on_legs.is_configuration(&q), "a unit quaternion about z");
    }

    #[test]
    fn on_a_slope_the_support_and_the_cop_are_where_the_ground_is() {
        // The ground tilted 0.2 rad about y: each support corner is midway
        // between its sphere's deepest point and the plane below it, and the
        // CoP is the same whichever of two points 1.2 m apart names the plane.
        let r = rig([[0.0; 6]; 2]);
        let nq = r.model.nq();
        let flat = flat_mount();
        let spheres = corner_spheres([0.0; 4]);
        let pad = pad_pose(&r.kin().pose(r.ankles[0]).compose(&flat), &[0.0; 6]);
        let centres: Vec<Vector3<f64>> = spheres.iter().map(|(c, _)| pad.transform_point(c)).collect();
        let normal = Vector3::new(0.2f64.sin(), 0.0, 0.2f64.cos());
        // The plane 8 mm above the lowest sphere bottom, along the normal: two spheres in.
        let lowest = centres.iter().map(|c| normal.dot(c)).fold(f64::INFINITY, f64::min) - 0.01;
        let on_plane = |along: Vector3<f64>| along - normal * normal.dot(&along) + normal * (lowest + 0.008);
        let mut tau = [0.0; 12];
        tau[2] = 500.0;
        let mut q = r.q.clone();
        q[nq + 2] = 0.0;
        let read_from = |point: Vector3<f64>| {
            let ground = GroundPlane { point, normal };
            let mut contacts = r.contacts_on(bushes(nq, [flat, flat]), BUSH_TAU, spheres.clone(), ground);
            contacts.update(&tau, &q)
        };
        let (here, there) = (
            read_from(on_plane(Vector3::zeros())),
            read_from(on_plane(Vector3::new(1.0, -0.5, 0.3))),
        );
        let (a, b) = (here.zmp.expect("loaded"), there.zmp.expect("loaded"));
        assert!((a.cop - b.cop).norm() < 1e-12, "{:?} against {:?}", a.cop, b.cop);
        assert_eq!(a.hull.len(), 2, "{:?}", a.hull);
        for corner in &a.hull {
            let expected = centres.iter().filter_map(|c| {
                let deepest = c - normal * 0.01;
                let below = deepest - normal * normal.dot(&(deepest - on_plane(Vector3::zeros())));
                ((deepest - below).dot(&normal) < 0.0).then(|| ((deepest + below) / 2.0).xy())
            });
            let nearest = expected.map(|e| (e - corner).norm()).fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-12,
                "corner {corner:?} is {nearest} m from any sphere's midpoint"
            );
        }
    }
}
