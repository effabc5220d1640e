//! Planning the `paper` scenario (about 37 s at 5 ms): parse, plan, and
//! sample every tick, as the harness does once per run.

use criterion::{criterion_group, criterion_main, Criterion};
use humanoid_core::posture::{load_posture, StanceGeometry};
use humanoid_core::scenario::Scenario;
use std::hint::black_box;

const PAPER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/scenarios/paper.toml");

fn bench_plan(c: &mut Criterion) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let model = humanoid_core::robot::Robot::load(&format!("{root}/models/hrp2/robot.toml")).unwrap();
    let q = load_posture(&model, &format!("{root}/models/hrp2/half_sitting.toml")).unwrap();
    let stance = StanceGeometry::from_posture(&model, &q).unwrap();
    let text = std::fs::read_to_string(PAPER).unwrap();
    c.bench_function("plan paper (parse + plan)", |b| {
        b.iter(|| {
            Scenario::from_str(black_box(&text), PAPER, &stance)
                .unwrap()
                .plan(&stance)
                .unwrap()
        })
    });
    let plan = Scenario::from_str(&text, PAPER, &stance)
        .unwrap()
        .plan(&stance)
        .unwrap();
    c.bench_function("plan paper (sample every tick)", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..plan.n_ticks() {
                acc += plan.sample(k as f64 * plan.gait.dt).com.x;
            }
            black_box(acc)
        })
    });
}

criterion_group!(benches, bench_plan);
criterion_main!(benches);
