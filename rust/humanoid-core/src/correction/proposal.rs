//! A correction's proposal: the error of the filtered estimate against the
//! original plan, bounded in the waist frame, and the future footsteps it
//! rewrites (the frames are derived in the module above).

use super::CorrectionSettings;
use crate::footstep::Footstep;
use crate::se2::Se2;

#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    /// e = x̂⁻¹·x in the waist frame, and its bounded e_b.
    pub raw: Se2,
    pub bounded: Se2,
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

/// `x_hat` the filtered estimate, `w` the own waist now, `map` the
/// correction in force, `original` the original footsteps from `step` on;
/// `fraction` of the bounded error is corrected.
pub fn propose(
    s: &CorrectionSettings,
    x_hat: &Se2,
    w: &Se2,
    map: &Se2,
    original: &[Footstep],
    fraction: f64,
) -> Proposal {
    let x = map.inverse().compose(w);
    let e = x_hat.relative(&x);
    let b = bound(s, &e);
    let eb = Se2::new(b.x * fraction, b.y * fraction, b.theta * fraction);
    let map = w.compose(&eb).compose(&x.inverse());
    let poses = original.iter().map(|f| map.compose(&f.pose)).collect();
    Proposal {
        raw: e,
        bounded: eb,
        map,
        poses,
    }
}
