//! When a correction may be decided (paper §IV, Algorithm 1): in a double
//! support, at most once per `period` (two steps), and each phase decides
//! at most once.

use crate::plan::{PhaseKind, WalkingPlan};

#[derive(Clone, Debug, Default)]
pub struct Gate {
    /// No correction before this time (the last applied one plus the period).
    t_next: f64,
    /// Phase index already decided, so each phase logs once.
    decided_phase: Option<usize>,
}

/// What the gate says at one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Opening {
    /// Nothing to decide or log at this tick.
    Closed,
    /// This phase is settled without looking at the estimates.
    NotDoubleSupport,
    InProgress,
    /// A correction may be decided in the double support before `step`;
    /// `last_tick` is whether this is the phase's last control tick.
    Open {
        phase: usize,
        step: usize,
        last_tick: bool,
    },
}

impl Gate {
    pub fn check(&mut self, t: f64, plan: &WalkingPlan) -> Opening {
        let p = plan.phase_index(t);
        if self.decided_phase == Some(p) {
            return Opening::Closed;
        }
        let phase = plan.phases[p];
        let correctable = phase.kind == PhaseKind::DoubleSupport && phase.step < plan.footsteps.len();
        // Tick times are k·dt and t_next is t + 2·T_step: without the
        // tolerance 17.6 + 1.6 > 19.2 in floating point and a due double
        // support is skipped.
        if t + 1e-9 < self.t_next {
            if correctable {
                self.decided_phase = Some(p);
                return Opening::InProgress;
            }
            return Opening::Closed;
        }
        if !correctable {
            self.decided_phase = Some(p);
            return Opening::NotDoubleSupport;
        }
        Opening::Open {
            phase: p,
            step: phase.step,
            last_tick: t + plan.gait.dt >= phase.t1,
        }
    }

    /// The phase has been decided (whatever the verdict).
    pub fn settle(&mut self, phase: usize) {
        self.decided_phase = Some(phase);
    }

    /// A correction was applied at `t`: the next waits `period` seconds.
    pub fn applied(&mut self, t: f64, period: f64) {
        self.t_next = t + period;
    }

    #[cfg(test)]
    pub(crate) fn set_next(&mut self, t: f64) {
        self.t_next = t;
    }
}
