//! The motion capture's delivery of the waist's SE(2) pose to the
//! controller: frames taken on the cameras' clock, each reading the waist
//! where it was at that instant (linear between the controller's ticks),
//! carrying its errors, in flight for its latency, and delivered at the
//! first tick after it lands, the newest of those landed, an older one
//! overtaken in transit dropped. Each frame's errors do not depend on the
//! pose, so the harness draws them ahead (`harness/sim/mocap.py` holds
//! the figures and the random streams) and queues them here.

use std::collections::VecDeque;
use std::f64::consts::TAU;

/// One frame's errors, drawn ahead: the Gauss-Markov `drift` and the
/// `white` noise (x, y m; yaw rad), an `outlier`'s offset if it is one,
/// and when it lands (s, the controller's clock).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameError {
    pub drift: [f64; 3],
    pub white: [f64; 3],
    pub outlier: Option<[f64; 3]>,
    pub arrival: f64,
}

/// A delivered frame: stamped `t` (the tick's time less the nominal
/// latency, all the controller knows), the waist's x, y, yaw as measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub t: f64,
    pub pose: [f64; 3],
}

#[derive(Clone, Debug)]
pub struct Delivery {
    t_first: f64,
    period: f64,
    latency: f64,
    /// The marker-to-waist offset, waist frame (x, y m; yaw rad).
    bias: [f64; 3],
    /// The true waist (t, x, y, yaw) at the last ticks.
    history: VecDeque<[f64; 4]>,
    capacity: usize,
    /// Errors of frames `frame`, `frame + 1`, …; None for a lost frame.
    queued: VecDeque<Option<FrameError>>,
    /// (arrival, capture time, pose) of the frames taken and not yet landed.
    in_flight: Vec<(f64, f64, [f64; 3])>,
    last_delivered: f64,
    frame: u64,
}

impl Delivery {
    /// Frames from `t_first` s every `period` s, stamped `latency` s
    /// before their tick, through `bias`; `capacity` ticks of the waist kept.
    pub fn new(t_first: f64, period: f64, latency: f64, bias: [f64; 3], capacity: usize) -> Self {
        Delivery {
            t_first,
            period,
            latency,
            bias,
            history: VecDeque::with_capacity(capacity + 1),
            capacity: capacity.max(2),
            queued: VecDeque::new(),
            in_flight: Vec::new(),
            last_delivered: f64::NEG_INFINITY,
            frame: 0,
        }
    }

    pub fn queue(&mut self, errors: impl IntoIterator<Item = Option<FrameError>>) {
        self.queued.extend(errors);
    }

    /// Frames whose errors are queued and not yet taken.
    pub fn queued(&self) -> usize {
        self.queued.len()
    }

    /// The controller's tick at `t` with the true waist at `pose`: takes
    /// the frames due by then, and gives the newest that has landed since
    /// the last tick. Fails if a frame is due whose errors are not queued.
    pub fn observe(&mut self, t: f64, pose: [f64; 3]) -> Result<Option<Frame>, String> {
        self.history.push_back([t, pose[0], pose[1], pose[2]]);
        if self.history.len() > self.capacity {
            self.history.pop_front();
        }
        let due = t + 1e-9;
        loop {
            let tc = self.t_first + self.frame as f64 * self.period;
            if tc > due {
                break;
            }
            let e = self
                .queued
                .pop_front()
                .ok_or_else(|| format!("frame {} is due at {tc} s and no errors are queued for it", self.frame))?;
            if let Some(e) = e {
                self.capture(tc, &e);
            }
            self.frame += 1;
        }
        // Most ticks nothing lands: a frame is in flight for the latency.
        if !self.in_flight.iter().any(|f| f.0 <= due) {
            return Ok(None);
        }
        let last = self.last_delivered;
        let newest = self
            .in_flight
            .iter()
            .filter(|f| f.0 <= due && f.1 > last)
            .fold(None, |best: Option<&(f64, f64, [f64; 3])>, f| match best {
                Some(b) if b.1 >= f.1 => Some(b),
                _ => Some(f),
            })
            .copied();
        self.in_flight.retain(|f| f.0 > due);
        Ok(newest.map(|(_, tc, pose)| {
            self.last_delivered = tc;
            Frame {
                t: t - self.latency,
                pose,
            }
        }))
    }

    /// The true waist at capture time `tc`, linear between ticks.
    fn pose_at(&self, tc: f64) -> [f64; 3] {
        let h = &self.history;
        for k in (1..h.len()).rev() {
            let [t0, x0, y0, a0] = h[k - 1];
            if t0 <= tc + 1e-12 {
                let [t1, x1, y1, a1] = h[k];
                // As Python's min(max(s, 0), 1), to the bit.
                let s = if t1 <= t0 {
                    0.0
                } else {
                    let s = (tc - t0) / (t1 - t0);
                    let s = if 0.0 > s { 0.0 } else { s };
                    if 1.0 < s {
                        1.0
                    } else {
                        s
                    }
                };
                return [
                    x0 + s * (x1 - x0),
                    y0 + s * (y1 - y0),
                    a0 + s * libm::remainder(a1 - a0, TAU),
                ];
            }
        }
        [h[0][1], h[0][2], h[0][3]]
    }

    fn capture(&mut self, tc: f64, e: &FrameError) {
        let [mut x, mut y, mut yaw] = self.pose_at(tc);
        let [bx, by, byaw] = self.bias;
        let (ca, sa) = (yaw.cos(), yaw.sin());
        x += ca * bx - sa * by + e.drift[0] + e.white[0];
        y += sa * bx + ca * by + e.drift[1] + e.white[1];
        yaw += byaw + e.drift[2] + e.white[2];
        if let Some([ox, oy, oyaw]) = e.outlier {
            x += ox;
            y += oy;
            yaw += oyaw;
        }
        self.in_flight.push((e.arrival, tc, [x, y, libm::remainder(yaw, TAU)]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(arrival: f64) -> Option<FrameError> {
        Some(FrameError {
            drift: [0.0; 3],
            white: [0.0; 3],
            outlier: None,
            arrival,
        })
    }

    /// Frames every 10 ms, 20 ms late, on 5 ms ticks of a waist moving at
    /// 1 m/s: each delivered frame reads the waist of its capture instant,
    /// stamped by the nominal latency.
    #[test]
    fn a_frame_reads_the_waist_of_its_instant_and_lands_after_its_latency() {
        let mut d = Delivery::new(0.0025, 0.01, 0.02, [0.0; 3], 16);
        d.queue((0..100).map(|k| exact(0.0025 + k as f64 * 0.01 + 0.02)));
        let mut got = Vec::new();
        for k in 0..40 {
            let t = k as f64 * 0.005;
            if let Some(f) = d.observe(t, [t, 0.0, 0.0]).unwrap() {
                got.push((t, f));
            }
        }
        assert_eq!(got.len(), 18, "frames 0 to 17 land by 195 ms");
        for (t, f) in got {
            assert!((f.t - (t - 0.02)).abs() < 1e-15);
            let taken = f.pose[0];
            assert!(t - taken > 0.02 - 1e-9 && t - taken < 0.025 + 1e-9, "{t}: {taken}");
        }
    }

    /// Of two frames landing in one tick the newer is delivered; an older
    /// one landing after it is stale and dropped; a lost frame never lands.
    #[test]
    fn the_newest_landed_frame_wins_and_a_stale_one_is_dropped() {
        let mut d = Delivery::new(0.0, 0.01, 0.02, [0.0; 3], 16);
        d.queue([exact(0.031), exact(0.029), None, exact(0.05), None, None]);
        let seen: Vec<_> = (0..12)
            .map(|k| {
                let t = k as f64 * 0.005;
                d.observe(t, [t, 0.0, 0.0]).unwrap().map(|f| f.pose[0])
            })
            .collect();
        assert_eq!(seen[6], Some(0.01), "frame 1 lands first, at 29 ms");
        assert_eq!(seen[7], None, "frame 0 lands at 31 ms, older than frame 1: stale");
        assert_eq!(seen[10], Some(0.03), "frame 2 was lost; frame 3 lands at 50 ms");
        assert_eq!(seen.iter().flatten().count(), 2);
        let e = d.observe(0.06, [0.06, 0.0, 0.0]).unwrap_err();
        assert!(e.contains("frame 6 is due"), "{e}");
    }

    /// The marker offset turns with the waist; an outlier adds its offset;
    /// the yaw stays within ±π across the wrap.
    #[test]
    fn the_errors_are_applied_in_the_waists_frame() {
        let mut d = Delivery::new(0.0, 0.01, 0.0, [0.01, 0.0, 0.02], 16);
        let mut e = exact(0.0).unwrap();
        e.outlier = Some([0.3, 0.0, 0.1]);
        d.queue([Some(e)]);
        let yaw = std::f64::consts::PI - 0.05;
        let f = d.observe(0.0, [1.0, 2.0, yaw]).unwrap().unwrap();
        assert!((f.pose[0] - (1.0 + 0.01 * yaw.cos() + 0.3)).abs() < 1e-15);
        assert!((f.pose[1] - (2.0 + 0.01 * yaw.sin())).abs() < 1e-15);
        assert!((f.pose[2] - (yaw + 0.12 - TAU)).abs() < 1e-12, "{}", f.pose[2]);
    }
}
