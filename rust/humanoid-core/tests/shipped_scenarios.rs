//! Every shipped scenario's reference walk: ZMP inside the support polygon,
//! cart-table consistency, continuity, and exact landings.

use humanoid_core::footstep::Side;
use humanoid_core::gait::GRAVITY;
use humanoid_core::plan::{PhaseKind, WalkingPlan};
use humanoid_core::posture::{load_posture, StanceGeometry};
use humanoid_core::scenario::Scenario;
use humanoid_core::se2::Se2;
use humanoid_core::support::{convex_hull, signed_distance};
use nalgebra::Vector2;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const SCENARIOS: [&str; 4] = ["straight", "turn", "lateral", "paper"];

fn stance() -> StanceGeometry {
    let model = humanoid_core::robot::Robot::load(&format!("{ROOT}/models/hrp2/robot.toml")).unwrap();
    let q = load_posture(&model, &format!("{ROOT}/models/hrp2/half_sitting.toml")).unwrap();
    StanceGeometry::from_posture(&model, &q).unwrap()
}

fn plan(name: &str) -> WalkingPlan {
    let st = stance();
    Scenario::from_file(&format!("{ROOT}/models/scenarios/{name}.toml"), &st)
        .unwrap()
        .plan(&st)
        .unwrap()
}

fn sole_corners(side: Side, pose: &Se2) -> Vec<Vector2<f64>> {
    stance().sole.corners(side, pose).to_vec()
}

#[test]
fn zmp_reference_inside_support_polygon_every_tick() {
    for name in SCENARIOS {
        let p = plan(name);
        let mut worst = f64::INFINITY;
        for k in 0..p.n_ticks() {
            let r = p.sample(k as f64 * p.gait.dt);
            let mut pts = Vec::new();
            for side in [Side::Right, Side::Left] {
                let f = &r.feet[side.index()];
                if r.support.is_none() || r.support == Some(side) {
                    assert!(
                        f.pose.translation.z.abs() < 1e-12,
                        "{name}: support foot off the ground at tick {k}"
                    );
                    pts.extend(sole_corners(side, &Se2::from_se3(&f.pose)));
                }
            }
            let m = signed_distance(&r.zmp, &convex_hull(&pts));
            worst = worst.min(m);
            assert!(
                m >= 0.0,
                "{name}: ZMP outside the support polygon by {:.4} m at t = {:.3}",
                -m,
                r.t
            );
        }
        println!("{name}: smallest ZMP-reference margin {worst:.4} m");
    }
}

#[test]
fn cart_table_zmp_tracks_the_reference() {
    for name in SCENARIOS {
        let p = plan(name);
        let dt = p.gait.dt;
        let zc = p.com.height;
        let com: Vec<_> = (0..p.n_ticks()).map(|k| p.sample(k as f64 * dt)).collect();
        let (mut sum2, mut max, mut n) = (0.0, 0.0f64, 0usize);
        for k in 1..com.len() - 1 {
            if com[k].t < 0.1 {
                continue;
            }
            let acc = (com[k + 1].com - 2.0 * com[k].com + com[k - 1].com) / (dt * dt);
            let zmp = com[k].com.xy() - acc.xy() * (zc / GRAVITY);
            let e = (zmp - com[k].zmp).norm();
            sum2 += e * e;
            max = max.max(e);
            n += 1;
        }
        let rms = (sum2 / n as f64).sqrt();
        println!("{name}: cart-table ZMP error RMS {:.2e} m, max {:.2e} m", rms, max);
        assert!(rms <= 0.005 && max <= 0.02, "{name}: RMS {rms}, max {max}");
    }
}

#[test]
fn feet_and_com_are_continuous_and_land_exactly() {
    for name in SCENARIOS {
        let p = plan(name);
        let dt = p.gait.dt;
        let s: Vec<_> = (0..p.n_ticks()).map(|k| p.sample(k as f64 * dt)).collect();
        for k in 1..s.len() {
            let (a, b) = (&s[k - 1], &s[k]);
            // Trapezoid consistency: a jump in position or velocity breaks it.
            let dc = b.com - a.com - (a.com_velocity + b.com_velocity) * dt / 2.0;
            let dv = b.com_velocity - a.com_velocity - (a.com_acceleration + b.com_acceleration) * dt / 2.0;
            assert!(
                dc.norm() < 1e-6 && dv.norm() < 1e-4,
                "{name}: CoM jump at t = {:.3}: {:.2e} {:.2e}",
                b.t,
                dc.norm(),
                dv.norm()
            );
            for side in 0..2 {
                let (fa, fb) = (&a.feet[side], &b.feet[side]);
                let dp =
                    fb.pose.translation - fa.pose.translation - (fa.linear_velocity + fb.linear_velocity) * dt / 2.0;
                assert!(
                    dp.norm() < 2e-4,
                    "{name}: foot {side} jumps {:.2e} m at t = {:.3}",
                    dp.norm(),
                    b.t
                );
                assert!(
                    (fb.linear_velocity - fa.linear_velocity).norm() < 0.2,
                    "{name}: foot {side} velocity jump at t = {:.3}",
                    b.t
                );
            }
        }
        for ph in p.phases.iter().filter(|ph| ph.kind == PhaseKind::SingleSupport) {
            let landed = p.swing_of(ph).eval(ph.t1);
            let target = p.footsteps[ph.step].pose.to_se3(0.0);
            assert!(
                (landed.pose.translation - target.translation).norm() <= 1e-9,
                "{name}: step {} misses",
                ph.step
            );
            assert!((landed.pose.rotation.matrix() - target.rotation.matrix()).norm() <= 1e-9);
            assert!(landed.linear_velocity.norm() < 1e-12);
        }
    }
}

#[test]
fn paper_scenario_matches_the_paper_experiment() {
    let p = plan("paper");
    let first = Se2::from_se3(&p.sample(0.0).feet[0].pose);
    let n = p.footsteps.len();
    let end = p.footsteps[n - 1].pose;
    println!(
        "paper: {} footsteps, {:.1} s, {} step-overs",
        n,
        p.duration,
        p.footsteps.iter().filter(|f| f.swing_height.is_some()).count()
    );
    assert!((35.0..=45.0).contains(&p.duration), "duration {}", p.duration);
    assert!((end.y - first.y).abs() > 1.2 && end.x > 1.0);
    assert_eq!(p.footsteps.iter().filter(|f| f.swing_height.is_some()).count(), 4);
}
