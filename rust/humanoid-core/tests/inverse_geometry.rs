//! The QP inverse geometry on real walking targets, on unreachable ones, and
//! on random ones.

use humanoid_core::ik::{IkSettings, IkStatus, IkTargets, InverseGeometry, TaskErrors};
use humanoid_core::plan::WalkingPlan;
use humanoid_core::posture::{load_posture, StanceGeometry};
use humanoid_core::scenario::Scenario;
use humanoid_core::se3::{rotation_from_rpy, Se3};
use humanoid_core::{Kinematics, RobotModel};
use nalgebra::Vector3;
use proptest::prelude::*;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn setup() -> (RobotModel, Vec<f64>, StanceGeometry) {
    let model = humanoid_core::robot::Robot::load(&format!("{ROOT}/models/hrp2/robot.toml")).unwrap();
    let q = load_posture(&model, &format!("{ROOT}/models/hrp2/half_sitting.toml")).unwrap();
    let st = StanceGeometry::from_posture(&model, &q).unwrap();
    (model, q, st)
}

fn targets(plan: &WalkingPlan, t: f64) -> IkTargets {
    let r = plan.sample(t);
    IkTargets::of(&r)
}

fn check_limits(model: &RobotModel, prev: &[f64], next: &[f64], dt: f64) {
    for (j, joint) in model.joints.iter().enumerate() {
        let x = next[7 + j];
        assert!(x.is_finite(), "{} is NaN", joint.name);
        assert!(
            x >= joint.lower && x <= joint.upper,
            "{} = {x} outside [{}, {}]",
            joint.name,
            joint.lower,
            joint.upper
        );
        let v = (x - prev[7 + j]) / dt;
        assert!(
            v.abs() <= joint.velocity_limit * (1.0 + 1e-9),
            "{} moves at {v} rad/s",
            joint.name
        );
    }
}

#[test]
fn tracks_every_tick_of_the_paper_plan() {
    let (model, q0, st) = setup();
    let plan = Scenario::from_file(&format!("{ROOT}/models/scenarios/paper.toml"), &st)
        .unwrap()
        .plan(&st)
        .unwrap();
    let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
    let mut q = st.place(&q0, &plan.start_stance());
    let mut worst = TaskErrors::default();
    let mut qp_ticks = 0;
    for k in 0..plan.n_ticks() {
        let t = k as f64 * plan.gait.dt;
        let res = ik.solve(&q, &targets(&plan, t)).unwrap();
        assert!(
            matches!(res.status, IkStatus::Solved | IkStatus::SolvedLimitsActive),
            "tick {k}: {:?} {:?} {} {:?} it {} qp {}",
            res.status,
            res.errors,
            res.detail,
            res.active_limits,
            res.iterations,
            res.qp_solves
        );
        check_limits(&model, &q, &res.q, plan.gait.dt);
        let e = res.errors;
        worst = TaskErrors {
            com: worst.com.max(e.com),
            right_position: worst.right_position.max(e.right_position),
            left_position: worst.left_position.max(e.left_position),
            right_rotation: worst.right_rotation.max(e.right_rotation),
            left_rotation: worst.left_rotation.max(e.left_rotation),
            waist_rotation: worst.waist_rotation.max(e.waist_rotation),
        };
        qp_ticks += (res.qp_solves > 0) as usize;
        q = res.q;
    }
    println!(
        "paper: worst errors {worst:?}; ticks using Clarabel: {qp_ticks}/{}",
        plan.n_ticks()
    );
    assert!(worst.within(1e-4, 1e-3), "{worst:?}");
}

fn finite(e: &TaskErrors) -> bool {
    [
        e.com,
        e.right_position,
        e.left_position,
        e.right_rotation,
        e.left_rotation,
        e.waist_rotation,
    ]
    .iter()
    .all(|x| x.is_finite())
}

fn standing_targets(model: &RobotModel, q: &[f64]) -> IkTargets {
    let k = Kinematics::compute(model, q).unwrap();
    IkTargets {
        com: k.com(model),
        feet: [
            *k.pose(model.body("RLEG_SOLE").unwrap()),
            *k.pose(model.body("LLEG_SOLE").unwrap()),
        ],
        waist_yaw: 0.0,
        support: None,
    }
}

#[test]
fn targets_beyond_reach_are_reported_unreachable() {
    let (model, q0, _) = setup();
    let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
    let base = standing_targets(&model, &q0);
    let cases = [
        (
            "CoM 0.2 m above full leg extension",
            false,
            IkTargets {
                com: base.com + Vector3::new(0.0, 0.0, 0.2),
                ..base
            },
        ),
        (
            "left sole 0.2 m beyond reach",
            false,
            IkTargets {
                feet: [
                    base.feet[0],
                    Se3::new(
                        base.feet[1].rotation,
                        base.feet[1].translation + Vector3::new(0.55, 0.0, 0.0),
                    ),
                ],
                support: Some(humanoid_core::footstep::Side::Right),
                ..base
            },
        ),
        (
            "right sole yawed past the hip-yaw limit",
            true,
            IkTargets {
                feet: [
                    Se3::new(rotation_from_rpy(0.0, 0.0, -1.4), base.feet[0].translation),
                    base.feet[1],
                ],
                ..base
            },
        ),
    ];
    for (what, needs_limit, t) in cases {
        let mut q = q0.clone();
        let mut last = None;
        for _ in 0..400 {
            let r = ik.solve(&q, &t).unwrap();
            check_limits(&model, &q, &r.q, 0.005);
            q = r.q.clone();
            last = Some(r);
        }
        let r = last.unwrap();
        assert_eq!(r.status, IkStatus::Unreachable, "{what}: {:?}", r.errors);
        assert_eq!(
            r.iterations,
            IkSettings::default().max_iterations,
            "{what}: an unmet tick takes every iteration it is allowed, and no more"
        );
        assert!(finite(&r.errors), "{what}");
        if needs_limit {
            assert!(!r.active_limits.is_empty(), "{what}: a limit should bind");
        }
    }
    // Control: a reachable displacement converges to Solved within the same time.
    let t = IkTargets {
        com: base.com + Vector3::new(0.02, 0.01, -0.03),
        ..base
    };
    let mut q = q0.clone();
    let mut status = IkStatus::Unreachable;
    for _ in 0..100 {
        let r = ik.solve(&q, &t).unwrap();
        q = r.q;
        status = r.status;
    }
    assert_eq!(status, IkStatus::Solved);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (model, q0, _) = setup();
    let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
    let base = standing_targets(&model, &q0);
    let e = ik
        .solve(
            &q0,
            &IkTargets {
                com: Vector3::new(f64::NAN, 0.0, 0.8),
                ..base
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("CoM"), "{e}");
    let mut nan_sole = base.feet[0];
    nan_sole.translation.x = f64::NAN;
    for (feet, what) in [
        ([nan_sole, base.feet[1]], "right sole pose"),
        ([base.feet[1], nan_sole], "left sole pose"),
    ] {
        let e = ik.solve(&q0, &IkTargets { feet, ..base }).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }
    let e = ik
        .solve(
            &q0,
            &IkTargets {
                waist_yaw: f64::INFINITY,
                ..base
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("waist yaw"), "{e}");
    let e = ik.solve(&q0[..30], &base).unwrap_err().to_string();
    assert!(e.contains("length 30, expected 37"), "{e}");
    let mut bad = q0.clone();
    bad[20] = f64::INFINITY;
    assert!(ik.solve(&bad, &base).unwrap_err().to_string().contains("index 20"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn random_targets_never_break_limits(
        seed_joints in proptest::collection::vec(0.0f64..1.0, 30),
        com in (-0.3f64..0.3, -0.3f64..0.3, 0.3f64..1.2),
        dr in (-0.4f64..0.4, -0.4f64..0.4, -0.2f64..0.2, -1.5f64..1.5),
        dl in (-0.4f64..0.4, -0.4f64..0.4, -0.2f64..0.2, -1.5f64..1.5),
        yaw in -3.0f64..3.0,
        support in 0usize..3,
    ) {
        let (model, q0, _) = setup();
        let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
        let joints: Vec<f64> = model.joints.iter().zip(&seed_joints).map(|(j, u)| j.lower + 0.02 + (j.upper - j.lower - 0.04) * u).collect();
        let q = model.make_q(&Se3::new(rotation_from_rpy(0.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.65)), &joints).unwrap();
        let foot = |d: (f64, f64, f64, f64), y: f64| Se3::new(rotation_from_rpy(0.0, 0.0, d.3), Vector3::new(d.0, y + d.1, d.2.abs()));
        let t = IkTargets {
            com: Vector3::new(com.0, com.1, com.2),
            feet: [foot(dr, -0.095), foot(dl, 0.095)],
            waist_yaw: yaw,
            support: [None, Some(humanoid_core::footstep::Side::Right), Some(humanoid_core::footstep::Side::Left)][support],
        };
        let mut prev = q;
        for _ in 0..3 {
            let r = ik.solve(&prev, &t).unwrap();
            check_limits(&model, &prev, &r.q, 0.005);
            prop_assert!(finite(&r.errors));
            prop_assert!(r.joint_velocities.iter().all(|v| v.is_finite()));
            prev = r.q;
        }
    }
}

/// The right sole asked 0.6 m forward, beyond reach: the foot that carries
/// the robot is held (weight 1e4) and the swing foot gives way (1e2); in
/// double support both hold. Errors after 2 s of ticks.
#[test]
fn the_support_foot_is_held_and_the_swing_foot_gives_way() {
    use humanoid_core::footstep::Side;
    let (model, q0, _) = setup();
    let base = standing_targets(&model, &q0);
    let far = Se3::new(
        base.feet[0].rotation,
        base.feet[0].translation + Vector3::new(0.6, 0.0, 0.0),
    );
    let errors = |support| {
        let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
        let t = IkTargets {
            feet: [far, base.feet[1]],
            support,
            ..base
        };
        let mut q = q0.clone();
        let mut e = TaskErrors::default();
        for _ in 0..400 {
            let r = ik.solve(&q, &t).unwrap();
            q = r.q;
            e = r.errors;
        }
        e
    };
    let (right, left, both) = (errors(Some(Side::Right)), errors(Some(Side::Left)), errors(None));
    assert!(
        right.left_position > 5.0 * right.right_position,
        "right support: {right:?}"
    );
    assert!(
        left.right_position > 100.0 * left.left_position,
        "left support: {left:?}"
    );
    assert!(
        both.left_position < right.left_position / 10.0 && both.right_position < left.right_position / 10.0,
        "double support: {both:?}"
    );
}

#[test]
fn a_tick_stops_iterating_once_the_tasks_are_met() {
    let (model, q0, _) = setup();
    let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
    let base = standing_targets(&model, &q0);
    let r = ik.solve(&q0, &base).unwrap();
    assert_eq!((r.status, r.iterations, r.qp_solves), (IkStatus::Solved, 0, 0));
    assert!(r.joint_velocities.iter().all(|v| *v == 0.0));
    // 5 mm of CoM: met well before the cap of 6 iterations.
    let r = ik
        .solve(
            &q0,
            &IkTargets {
                com: base.com + Vector3::new(0.005, 0.0, 0.0),
                ..base
            },
        )
        .unwrap();
    assert!(
        r.status == IkStatus::Solved && r.iterations <= 3,
        "{:?} after {}",
        r.status,
        r.iterations
    );
    assert!(r.errors.within(1e-6, 1e-5), "{:?}", r.errors);
}

/// One iteration from half-sitting towards targets 2 mm off: short of the
/// 1e-6 m convergence tolerance, but within the tracking tolerance, so
/// still solved, not unreachable.
#[test]
fn a_tick_stopped_at_its_cap_just_short_of_convergence_still_tracks() {
    let (model, q0, _) = setup();
    let base = standing_targets(&model, &q0);
    let mut ik = InverseGeometry::new(
        model.clone(),
        &q0,
        IkSettings {
            max_iterations: 1,
            ..IkSettings::default()
        },
    )
    .unwrap();
    let r = ik
        .solve(
            &q0,
            &IkTargets {
                com: base.com + Vector3::new(0.002, 0.0, 0.0),
                ..base
            },
        )
        .unwrap();
    assert!(
        !r.errors.within(1e-6, 1e-5) && r.errors.within(1e-5, 1e-4),
        "{:?}",
        r.errors
    );
    assert_eq!((r.status, r.iterations), (IkStatus::Solved, 1));
    // The velocities sent with the targets are the targets' change over the tick.
    for j in 0..model.njoints() {
        assert!(
            (r.joint_velocities[j] * 0.005 - (r.joint_targets[j] - q0[7 + j])).abs() < 1e-12,
            "joint {j}"
        );
    }
    assert!(r.joint_velocities.iter().any(|v| v.abs() > 1e-3));
}

/// The Levenberg-Marquardt damping λ = damping + damping_error·Σ w‖e‖²
/// shortens a Gauss-Newton step far from the solution, and, being
/// proportional to the weighted error, leaves the step unchanged when every
/// task weight is scaled alike.
#[test]
fn the_damping_shortens_the_step_in_proportion_to_the_weighted_error() {
    let (model, q0, _) = setup();
    let base = standing_targets(&model, &q0);
    let t = IkTargets {
        feet: [
            base.feet[0],
            Se3::new(
                base.feet[1].rotation,
                base.feet[1].translation + Vector3::new(0.15, 0.05, 0.05),
            ),
        ],
        support: Some(humanoid_core::footstep::Side::Right),
        ..base
    };
    let one = IkSettings {
        max_iterations: 1,
        dt: 10.0,
        ..IkSettings::default()
    };
    let step = |s: IkSettings| {
        let mut ik = InverseGeometry::new(model.clone(), &q0, s).unwrap();
        let r = ik.solve(&q0, &t).unwrap();
        assert_eq!((r.iterations, r.qp_solves), (1, 0), "no bound may bind here");
        r.q.iter().zip(&q0).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
    };
    let (damped, undamped) = (
        step(one),
        step(IkSettings {
            damping_error: 0.0,
            ..one
        }),
    );
    assert!(damped < undamped * (1.0 - 1e-4), "damped {damped}, undamped {undamped}");
    let scaled = IkSettings {
        weight_support_foot: 10.0 * one.weight_support_foot,
        weight_swing_foot: 10.0 * one.weight_swing_foot,
        weight_com: 10.0 * one.weight_com,
        weight_waist: 10.0 * one.weight_waist,
        ..one
    };
    let s = step(scaled);
    assert!(
        (s - damped).abs() < 1e-9 * damped,
        "scaled weights {s}, default {damped}"
    );
}

/// A CoM 10 cm lower within one tick needs the knees to bend faster than
/// their velocity limit: Clarabel solves that iteration, and both knees end
/// the tick on their velocity bound, reported as such.
#[test]
fn a_step_past_the_velocity_limits_is_solved_on_them() {
    use humanoid_core::ik::limits::LimitKind;
    let (model, q0, _) = setup();
    let base = standing_targets(&model, &q0);
    let mut ik = InverseGeometry::new(model.clone(), &q0, IkSettings::default()).unwrap();
    let r = ik
        .solve(
            &q0,
            &IkTargets {
                com: base.com - Vector3::new(0.0, 0.0, 0.1),
                ..base
            },
        )
        .unwrap();
    assert!(r.qp_solves >= 1, "{r:?}");
    let knees: Vec<usize> = ["RLEG_JOINT3", "LLEG_JOINT3"]
        .iter()
        .map(|n| model.joints.iter().position(|j| j.name == *n).unwrap())
        .collect();
    let mut active = r.active_limits.clone();
    active.sort_by_key(|(j, _)| *j);
    assert_eq!(
        active,
        knees.iter().map(|&j| (j, LimitKind::VelocityUpper)).collect::<Vec<_>>()
    );
    for &j in &knees {
        let reach = q0[7 + j] + model.joints[j].velocity_limit * 0.005;
        assert!(
            (r.joint_targets[j] - reach).abs() < 1e-6,
            "{}: {} against {reach}",
            model.joints[j].name,
            r.joint_targets[j]
        );
    }
}
