//! Every tick of the `paper` plan through the inverse geometry. Prints the
//! per-tick median and p99 (criterion reports means over whole replays), for
//! the default solver (Clarabel only when a bound could bind) and with
//! Clarabel forced on every iteration.

use criterion::{criterion_group, criterion_main, Criterion};
use humanoid_core::ik::{IkSettings, IkTargets, InverseGeometry};
use humanoid_core::posture::{load_posture, StanceGeometry};
use humanoid_core::scenario::Scenario;
use std::time::Instant;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

struct Replay {
    ik: InverseGeometry,
    q0: Vec<f64>,
    targets: Vec<IkTargets>,
}

fn replay(always_qp: bool) -> Replay {
    let model = humanoid_core::robot::Robot::load(&format!("{ROOT}/models/hrp2/robot.toml")).unwrap();
    let q = load_posture(&model, &format!("{ROOT}/models/hrp2/half_sitting.toml")).unwrap();
    let st = StanceGeometry::from_posture(&model, &q).unwrap();
    let plan = Scenario::from_file(&format!("{ROOT}/models/scenarios/paper.toml"), &st)
        .unwrap()
        .plan(&st)
        .unwrap();
    let q0 = st.place(&q, &plan.start_stance());
    let targets = (0..plan.n_ticks())
        .map(|k| {
            let r = plan.sample(k as f64 * plan.gait.dt);
            IkTargets::of(&r)
        })
        .collect();
    let ik = InverseGeometry::new(
        model,
        &q,
        IkSettings {
            always_qp,
            ..IkSettings::default()
        },
    )
    .unwrap();
    Replay { ik, q0, targets }
}

fn run(r: &mut Replay, times: Option<&mut Vec<f64>>) -> f64 {
    let mut q = r.q0.clone();
    let mut worst = 0.0f64;
    let mut times = times;
    for t in &r.targets {
        let start = Instant::now();
        let res = r.ik.solve(&q, t).unwrap();
        if let Some(v) = times.as_deref_mut() {
            v.push(start.elapsed().as_secs_f64() * 1e6);
        }
        worst = worst.max(res.errors.com).max(res.errors.worst_foot_position());
        q = res.q;
    }
    worst
}

fn percentiles(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[(v.len() as f64 * 0.99) as usize])
}

fn bench_ik(c: &mut Criterion) {
    println!(
        "\n{:<34} {:>10} {:>10} {:>12}",
        "inverse geometry, paper plan", "median µs", "p99 µs", "worst err m"
    );
    for (label, always) in [
        ("default (Clarabel when bound binds)", false),
        ("Clarabel every iteration", true),
    ] {
        let mut r = replay(always);
        let mut times = Vec::new();
        let mut worst = 0.0;
        for _ in 0..3 {
            worst = run(&mut r, Some(&mut times));
        }
        let (med, p99) = percentiles(times);
        println!("{label:<34} {med:>10.1} {p99:>10.1} {worst:>12.1e}");
    }
    let mut r = replay(false);
    c.bench_function("ik replay paper plan (default)", |b| b.iter(|| run(&mut r, None)));
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = bench_ik }
criterion_main!(benches);
