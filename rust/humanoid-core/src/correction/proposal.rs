//! A correction's proposal: the error of the filtered estimate against the
//! original plan, less its deadband and bounded in the waist frame, and the
//! future footsteps it rewrites (the frames are derived in the module above).

use super::uncertainty::Sigma;
use super::{CorrectionSettings, Deadband};
use crate::footstep::Footstep;
use crate::se2::Se2;

#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    /// e = x̂⁻¹·x in the waist frame, and its bounded e_b.
    pub raw: Se2,
    pub bounded: Se2,
    /// The estimated error of the uncorrected plan, in its waist frame: what
    /// open loop would be off by now, which the deadband applies to.
    pub drift: Se2,
    /// Every axis of `drift` is within the deadband: nothing the estimate
    /// can tell from its own error, so the walk heads back to open loop's
    /// plan, and `bounded` withdraws the correction in force.
    pub within: bool,
    /// The correction map own ← original this proposal puts in force.
    pub map: Se2,
    /// The rewritten footsteps from the proposal's step on.
    pub poses: Vec<Se2>,
}

/// The paper's bounds (§IV): forward, lateral, yaw, in the waist frame.
pub fn bound(s: &CorrectionSettings, e: &Se2) -> Se2 {
    Se2::new(
        e.x.clamp(-s.max_forward, s.max_forward),
        e.y.clamp(-s.max_lateral, s.max_lateral),
        e.theta.clamp(-s.max_yaw, s.max_yaw),
    )
}

/// SCAD's a: Fan & Li, "Variable selection via nonconcave penalized
/// likelihood and its oracle properties", JASA 96 (2001) 1348–1360, §2.1,
/// where a Bayes risk argument gives 3.7.
const SCAD_A: f64 = 3.7;

/// The part of the error `e` a deadband of `band` per axis lets through:
/// zero within it; beyond it, `e` less the band (`soft`), `e`·(1 −
/// (band/e)²) (`garrote`, Breiman's non-negative garrote), or `scad`
/// (Fan & Li's rule): soft up to twice the band, `e` itself beyond 3.7
/// times it, and linear between. The garrote and SCAD tend to `e` as the
/// error grows, so a large drift is corrected whole; SCAD is soft where
/// the error is near the band, where the garrote corrects more.
pub fn shrink(rule: Deadband, e: &Se2, band: &Sigma) -> Se2 {
    let axis = |v: f64, b: f64| match rule {
        Deadband::None => v,
        _ if v.abs() <= b => 0.0,
        Deadband::Soft => v.signum() * (v.abs() - b),
        Deadband::Garrote => v * (1.0 - (b / v).powi(2)),
        Deadband::Scad if v.abs() <= 2.0 * b => v.signum() * (v.abs() - b),
        Deadband::Scad if v.abs() <= SCAD_A * b => ((SCAD_A - 1.0) * v - v.signum() * SCAD_A * b) / (SCAD_A - 2.0),
        Deadband::Scad => v,
    };
    Se2::new(axis(e.x, band.x), axis(e.y, band.y), axis(e.theta, band.yaw))
}

/// `x_hat` the filtered estimate, `w` the own waist now, `map` the
/// correction in force, `original` the original footsteps from `step` on;
/// `fraction` of the bounded error is corrected. The deadband applies to
/// the whole estimated drift, not to what the corrections so far left of
/// it: the robot heads for where open loop would be (D̂·x, D̂ = x̂·w⁻¹ the
/// estimated drift, x the original plan's waist) moved by the part of open
/// loop's error the deadband lets through, so what it leaves uncorrected
/// does not pile up from one correction to the next. Within the deadband
/// that target is open loop's own plan, so what is needed there is the
/// inverse of the correction in force, whatever the estimate says.
pub fn propose(
    s: &CorrectionSettings,
    x_hat: &Se2,
    w: &Se2,
    map: &Se2,
    original: &[Footstep],
    deadband: &Sigma,
    fraction: f64,
) -> Proposal {
    let x = map.inverse().compose(w);
    let e = x_hat.relative(&x);
    let drift = x_hat.compose(&w.inverse());
    let open = drift.compose(&x).relative(&x);
    let kept = shrink(s.deadband, &open, deadband);
    let within = s.deadband != Deadband::None && kept == Se2::IDENTITY;
    let needed = match s.deadband {
        Deadband::None => e,
        _ => x_hat.relative(&drift.compose(&x).compose(&kept)),
    };
    let b = bound(s, &needed);
    let eb = Se2::new(b.x * fraction, b.y * fraction, b.theta * fraction);
    let map = w.compose(&eb).compose(&x.inverse());
    let poses = original.iter().map(|f| map.compose(&f.pose)).collect();
    Proposal {
        raw: e,
        bounded: eb,
        drift: open,
        within,
        map,
        poses,
    }
}
