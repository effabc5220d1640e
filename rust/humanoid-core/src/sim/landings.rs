//! Touchdowns in the plant, from each foot's true normal force with
//! hysteresis: a foot that has carried less than `off` newtons for `air`
//! ticks in a row is in the air (a bounce at landing is shorter), and it
//! lands when it carries more than `on`. Each touchdown is paired with the
//! footstep that foot was last swinging to in the controller's plan, and
//! its footprint read `settle` ticks later (mid double support); a foot
//! that lifts and lands again on the same footstep is counted apart, as a
//! re-landing.

use std::collections::VecDeque;

/// A footprint: the plan's footstep `step` of foot `side` (0 right, 1
/// left), where the plan put it and where the sole was (x, y, yaw), read
/// at tick `tick`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    pub step: usize,
    pub side: usize,
    pub planned: [f64; 3],
    pub actual: [f64; 3],
    pub tick: usize,
}

/// The thresholds: N, N, ticks, ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hysteresis {
    pub on: f64,
    pub off: f64,
    pub air: usize,
    pub settle: usize,
}

impl Default for Hysteresis {
    fn default() -> Self {
        Hysteresis {
            on: 100.0,
            off: 20.0,
            air: 20,
            settle: 10,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Landings {
    /// The plan's footsteps as it started: side, (x, y, yaw).
    footsteps: Vec<(usize, [f64; 3])>,
    h: Hysteresis,
    airborne: [bool; 2],
    /// Consecutive ticks under `off`.
    unloaded: [usize; 2],
    /// The footstep each side is swinging to, and the one it last landed on.
    target: [Option<usize>; 2],
    landed: [Option<usize>; 2],
    /// (tick to read, step, side).
    pending: VecDeque<(usize, usize, usize)>,
    pub landings: Vec<Landing>,
    pub relandings: usize,
}

impl Landings {
    pub fn new(footsteps: Vec<(usize, [f64; 3])>, h: Hysteresis) -> Self {
        Landings {
            footsteps,
            h,
            airborne: [false; 2],
            unloaded: [0; 2],
            target: [None; 2],
            landed: [None; 2],
            pending: VecDeque::new(),
            landings: Vec::new(),
            relandings: 0,
        }
    }

    /// Tick `k`: whether the plan is in single support and on which of its
    /// footsteps, each foot's normal force (N) and the soles' (x, y, yaw).
    pub fn observe(
        &mut self,
        k: usize,
        single_support: bool,
        step: usize,
        normal_forces: [f64; 2],
        soles: &[[f64; 3]; 2],
    ) {
        if single_support {
            if let Some(&(side, _)) = self.footsteps.get(step) {
                self.target[side] = Some(step);
            }
        }
        for (side, &fz) in normal_forces.iter().enumerate() {
            self.unloaded[side] = if fz < self.h.off { self.unloaded[side] + 1 } else { 0 };
            if !self.airborne[side] && self.unloaded[side] >= self.h.air {
                self.airborne[side] = true;
            } else if self.airborne[side] && fz > self.h.on {
                self.airborne[side] = false;
                let Some(target) = self.target[side] else { continue };
                if Some(target) == self.landed[side] {
                    self.relandings += 1;
                    continue;
                }
                self.landed[side] = Some(target);
                self.pending.push_back((k + self.h.settle, target, side));
            }
        }
        self.read(Some(k), soles);
    }

    /// The footprints due by tick `until` (all, if None), read at `soles`.
    pub fn read(&mut self, until: Option<usize>, soles: &[[f64; 3]; 2]) {
        while let Some(&(tick, step, side)) = self.pending.front() {
            if until.is_some_and(|u| tick > u) {
                break;
            }
            self.pending.pop_front();
            self.landings.push(Landing {
                step,
                side,
                planned: self.footsteps[step].1,
                actual: soles[side],
                tick,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The right foot swings to footstep 2 and lands; a bounce shorter than
    /// `air` is no lift-off; a lift and a landing again on footstep 2 is a
    /// re-landing; the footprint is read `settle` ticks after the touchdown.
    #[test]
    fn a_touchdown_is_read_once_after_it_settles() {
        let steps = vec![(0, [0.0, -0.1, 0.0]), (1, [0.0, 0.1, 0.0]), (0, [0.2, -0.1, 0.0])];
        let mut l = Landings::new(steps, Hysteresis::default());
        let soles = [[0.21, -0.1, 0.0], [0.0, 0.1, 0.0]];
        let mut k = 0;
        let mut tick = |l: &mut Landings, single: bool, right: f64, n: usize| {
            for _ in 0..n {
                l.observe(k, single, 2, [right, 500.0], &soles);
                k += 1;
            }
        };
        tick(&mut l, false, 300.0, 5);
        tick(&mut l, true, 0.0, 30); // in the air from tick 24
        tick(&mut l, true, 300.0, 1); // touchdown at tick 35
        tick(&mut l, false, 300.0, 9);
        assert!(l.landings.is_empty(), "not settled yet");
        tick(&mut l, false, 300.0, 1);
        assert_eq!(l.landings.len(), 1);
        assert_eq!((l.landings[0].step, l.landings[0].side, l.landings[0].tick), (2, 0, 45));
        assert_eq!(l.landings[0].actual, soles[0]);
        tick(&mut l, false, 0.0, 10); // a bounce: not in the air
        tick(&mut l, false, 300.0, 1);
        tick(&mut l, false, 0.0, 25);
        tick(&mut l, false, 300.0, 1);
        assert_eq!((l.landings.len(), l.relandings), (1, 1));
    }
}
