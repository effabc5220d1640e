//! Support polygons: the convex hull of contact points and the signed
//! distance of a ZMP to its edge (positive inside).

use std::collections::VecDeque;

use nalgebra::{Vector2, Vector3};

/// The measured ZMP of one instant: centre of pressure on the ground plane,
/// support polygon and margin, in world x, y.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactZmp {
    pub cop: Vector2<f64>,
    pub normal_force: f64,
    pub hull: Vec<Vector2<f64>>,
    /// Signed distance from the CoP to the hull's edge, positive inside.
    pub margin: f64,
}

/// A ground plane: a point on it and its unit normal (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPlane {
    pub point: Vector3<f64>,
    pub normal: Vector3<f64>,
}

impl GroundPlane {
    pub const FLAT: GroundPlane = GroundPlane {
        point: Vector3::new(0.0, 0.0, 0.0),
        normal: Vector3::new(0.0, 0.0, 1.0),
    };
}

/// Centre of pressure of point contact forces (world frame) on `ground`:
/// the point p of the plane about which the contact moment has no
/// component along the plane, p = o + (n × M_o) / (n · f) for the total
/// force f and moment M_o about the plane's point o. On flat ground this is
/// p_x = −M_y / f_z, p_y = M_x / f_z. `None` when the force normal to the
/// plane is below `min_force` (airborne, or nearly).
pub fn contact_zmp(
    points: &[Vector3<f64>],
    forces: &[Vector3<f64>],
    ground: &GroundPlane,
    min_force: f64,
) -> Option<ContactZmp> {
    let mut f = Vector3::zeros();
    let mut m = Vector3::zeros();
    for (p, fi) in points.iter().zip(forces) {
        f += fi;
        m += (p - ground.point).cross(fi);
    }
    let n = ground.normal.normalize();
    let loaded: Vec<Vector2<f64>> = points
        .iter()
        .zip(forces)
        .filter(|(_, fi)| n.dot(fi) > 0.0)
        .map(|(p, _)| p.xy())
        .collect();
    centre_of_pressure(&f, &m, &loaded, ground, min_force)
}

/// The centre of pressure of a total force `f` and moment `m` about the
/// ground's point (world), as `contact_zmp` defines it, with the hull of
/// the `support` points and the margin to it.
pub fn centre_of_pressure(
    f: &Vector3<f64>,
    m: &Vector3<f64>,
    support: &[Vector2<f64>],
    ground: &GroundPlane,
    min_force: f64,
) -> Option<ContactZmp> {
    let n = ground.normal.normalize();
    let fn_ = n.dot(f);
    // A NaN force is no support either.
    if fn_.is_nan() || fn_ <= min_force {
        return None;
    }
    let cop = (ground.point + n.cross(m) / fn_).xy();
    let hull = convex_hull(support);
    let margin = signed_distance(&cop, &hull);
    Some(ContactZmp {
        cop,
        normal_force: fn_,
        hull,
        margin,
    })
}

/// The centre of pressure averaged over the last ticks, with the support
/// it is scored against: the hull of every contact point loaded over those
/// same ticks. Each tick's CoP lies in its own hull, so their mean lies in
/// the hull of them all; against the current tick's alone, the mean of a
/// CoP that has just left a foot reads as outside (up to 5 mm at each
/// lift-off on `lateral`, on the bush). Cleared when the robot
/// leaves the ground.
#[derive(Clone, Debug)]
pub struct CopWindow {
    ticks: usize,
    recent: VecDeque<(Vector2<f64>, Vec<Vector2<f64>>)>,
}

impl CopWindow {
    pub fn new(ticks: usize) -> Self {
        CopWindow {
            ticks: ticks.max(1),
            recent: VecDeque::new(),
        }
    }

    /// How many ticks the window holds now: what its mean is over.
    pub fn held(&self) -> usize {
        self.recent.len()
    }

    /// This tick's CoP and hull (None in the air): the mean CoP, the hull of
    /// the window and the mean's signed margin to it.
    pub fn update(
        &mut self,
        sample: Option<(Vector2<f64>, Vec<Vector2<f64>>)>,
    ) -> Option<(Vector2<f64>, Vec<Vector2<f64>>, f64)> {
        let Some(sample) = sample else {
            self.recent.clear();
            return None;
        };
        if self.recent.len() == self.ticks {
            self.recent.pop_front();
        }
        self.recent.push_back(sample);
        let n = self.recent.len() as f64;
        let sum = self.recent.iter().fold(Vector2::zeros(), |acc, (c, _)| acc + c);
        let mean = sum / n;
        let hull = if self.recent.len() == 1 {
            self.recent[0].1.clone()
        } else {
            convex_hull(
                &self
                    .recent
                    .iter()
                    .flat_map(|(_, h)| h.iter().copied())
                    .collect::<Vec<_>>(),
            )
        };
        let margin = signed_distance(&mean, &hull);
        Some((mean, hull, margin))
    }
}

/// Convex hull, counter-clockwise, without collinear points (monotone chain).
pub fn convex_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut p: Vec<Vector2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup_by(|a, b| (*a - *b).norm() < 1e-12);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in iter {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 1e-15 {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
}

/// Twice the signed area of a polygon: positive when counter-clockwise.
fn signed_area2(poly: &[Vector2<f64>]) -> f64 {
    (0..poly.len()).map(|i| poly[i].perp(&poly[(i + 1) % poly.len()])).sum()
}

/// Signed distance from `p` to the boundary of a convex polygon of either
/// orientation: positive inside, negative outside. Degenerate hulls (a
/// point or a segment) give minus the distance to them.
pub fn signed_distance(p: &Vector2<f64>, hull: &[Vector2<f64>]) -> f64 {
    let orientation = if signed_area2(hull) < 0.0 { -1.0 } else { 1.0 };
    match hull.len() {
        0 => f64::NEG_INFINITY,
        1 => -(p - hull[0]).norm(),
        2 => -segment_distance(p, &hull[0], &hull[1]),
        n => {
            let mut inside = true;
            let mut edge_min = f64::INFINITY;
            for i in 0..n {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let e = b - a;
                // Only the side's sign counts; the distance is the segment's.
                if orientation * e.perp(&(p - a)) < 0.0 {
                    inside = false;
                }
                edge_min = edge_min.min(segment_distance(p, &a, &b));
            }
            if inside {
                edge_min
            } else {
                -edge_min
            }
        }
    }
}

fn segment_closest(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
    let e = b - a;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&e) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + e * t
}

fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (p - segment_closest(p, a, b)).norm()
}

/// The point of a polygon's boundary closest to `p` (`p` itself for an empty polygon).
pub fn closest_point(p: &Vector2<f64>, poly: &[Vector2<f64>]) -> Vector2<f64> {
    let n = poly.len();
    (0..n)
        .map(|i| segment_closest(p, &poly[i], &poly[(i + 1) % n]))
        .min_by(|a, b| (a - p).norm_squared().total_cmp(&(b - p).norm_squared()))
        .unwrap_or(*p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_on_a_square() {
        let sq = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
        ];
        assert!((closest_point(&Vector2::new(2.0, 0.5), &sq) - Vector2::new(1.0, 0.5)).norm() < 1e-12);
        assert!((closest_point(&Vector2::new(-1.0, -2.0), &sq) - Vector2::new(0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn centre_of_pressure_of_two_unequal_forces() {
        let pts = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.2, 0.1, 0.0),
            Vector3::new(0.2, 0.0, 0.0),
            Vector3::new(0.0, 0.1, 0.0),
        ];
        let f = [
            Vector3::new(1.0, 0.0, 300.0),
            Vector3::new(0.0, 2.0, 100.0),
            Vector3::zeros(),
            Vector3::zeros(),
        ];
        let z = contact_zmp(&pts, &f, &GroundPlane::FLAT, 1.0).unwrap();
        // Weighted mean of the points by normal force; tangential forces at z = 0 add no moment.
        assert!((z.cop - Vector2::new(0.05, 0.025)).norm() < 1e-12);
        assert_eq!(z.hull.len(), 2, "unloaded points are not support");
        assert!(contact_zmp(&pts, &[Vector3::zeros(); 4], &GroundPlane::FLAT, 1.0).is_none());
        let all = [Vector3::new(0.0, 0.0, 100.0); 4];
        let z = contact_zmp(&pts, &all, &GroundPlane::FLAT, 1.0).unwrap();
        assert!((z.margin - 0.05).abs() < 1e-12);
    }

    #[test]
    fn centre_of_pressure_on_a_slope_is_on_the_slope() {
        // A plane through (0, 0, 0.1) rising 10° along +x; two contacts on
        // it carrying forces along its normal in the ratio 3:1: the CoP is
        // their weighted mean, on the plane, whatever the tangential forces.
        let a = 10f64.to_radians();
        let n = Vector3::new(-a.sin(), 0.0, a.cos());
        let along = Vector3::new(a.cos(), 0.0, a.sin());
        let o = Vector3::new(0.0, 0.0, 0.1);
        let ground = GroundPlane { point: o, normal: n };
        let (p1, p2) = (o + along * 0.2 + Vector3::new(0.0, 0.05, 0.0), o - along * 0.1);
        let f = [n * 300.0 + along * 20.0, n * 100.0 - along * 5.0];
        let z = contact_zmp(&[p1, p2], &f, &ground, 1.0).unwrap();
        let want = (p1 * 3.0 + p2) / 4.0;
        assert!((z.cop - want.xy()).norm() < 1e-12, "{:?} vs {:?}", z.cop, want);
        // The flat-ground formula puts it elsewhere: the slope matters.
        let flat = contact_zmp(&[p1, p2], &f, &GroundPlane::FLAT, 1.0).unwrap();
        assert!((flat.cop - want.xy()).norm() > 1e-3);
    }

    #[test]
    fn margin_is_the_same_for_either_orientation() {
        let ccw = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
        ];
        let cw: Vec<_> = ccw.iter().rev().copied().collect();
        for p in [Vector2::new(0.5, 0.4), Vector2::new(1.5, 0.5)] {
            assert_eq!(signed_distance(&p, &ccw), signed_distance(&p, &cw));
        }
        assert!((signed_distance(&Vector2::new(0.5, 0.4), &cw) - 0.4).abs() < 1e-12);
    }

    #[test]
    fn square_hull_and_distances() {
        let pts: Vec<_> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5), (0.5, 0.0)]
            .iter()
            .map(|&(x, y)| Vector2::new(x, y))
            .collect();
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!((signed_distance(&Vector2::new(0.5, 0.4), &h) - 0.4).abs() < 1e-12);
        assert!((signed_distance(&Vector2::new(1.5, 0.5), &h) + 0.5).abs() < 1e-12);
        assert!((signed_distance(&Vector2::new(2.0, 2.0), &h) + 2f64.sqrt()).abs() < 1e-12);
        assert!((signed_distance(&Vector2::new(0.0, 2.0), &h[..2]) + 2.0).abs() < 1e-12);
    }

    fn square(x0: f64, y0: f64, side: f64) -> Vec<Vector2<f64>> {
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(x, y)| Vector2::new(x0 + side * x, y0 + side * y))
            .collect()
    }

    #[test]
    fn the_cop_window_averages_its_last_ticks_and_forgets_them_in_the_air() {
        let foot = square(0.0, 0.0, 1.0);
        let mut w = CopWindow::new(3);
        let at = |x: f64| Some((Vector2::new(x, 0.5), foot.clone()));
        for (x, mean) in [(0.1, 0.1), (0.4, 0.25), (0.7, 0.4), (0.9, 2.0 / 3.0)] {
            let (m, hull, margin) = w.update(at(x)).unwrap();
            assert!((m - Vector2::new(mean, 0.5)).norm() < 1e-12, "after {x}: {m:?}");
            assert_eq!(hull.len(), 4);
            // The margin is the mean's, not the newest CoP's.
            assert!(
                (margin - (1.0 - mean).min(mean).min(0.5)).abs() < 1e-12,
                "after {x}: {margin}"
            );
        }
        // Airborne: nothing to score, and the next landing starts afresh.
        assert!(w.update(None).is_none());
        let (m, _, _) = w.update(at(0.2)).unwrap();
        assert!((m.x - 0.2).abs() < 1e-12);
        // A window of none is a window of one.
        let mut one = CopWindow::new(0);
        one.update(at(0.1));
        assert!((one.update(at(0.3)).unwrap().0.x - 0.3).abs() < 1e-12);
    }

    /// A CoP moving from one foot to the other: the mean of the window lies
    /// between the feet, outside the newest foot's own hull, but inside the
    /// hull of every point the window's ticks loaded.
    #[test]
    fn the_cop_window_scores_its_mean_against_the_hull_of_all_its_ticks() {
        let (right, left) = (square(0.0, -0.2, 0.1), square(0.0, 0.1, 0.1));
        let mut w = CopWindow::new(2);
        w.update(Some((Vector2::new(0.05, -0.11), right)));
        let (m, hull, margin) = w.update(Some((Vector2::new(0.05, 0.11), left.clone()))).unwrap();
        assert!((m - Vector2::new(0.05, 0.0)).norm() < 1e-12);
        assert_eq!(hull.len(), 4, "{hull:?}");
        assert!(
            hull.iter().any(|p| (p - Vector2::new(0.0, -0.2)).norm() < 1e-12)
                && hull.iter().any(|p| (p - Vector2::new(0.1, 0.2)).norm() < 1e-12)
        );
        // Inside the union: 0.05 from its front and back edges.
        assert!((margin - 0.05).abs() < 1e-12, "{margin}");
        assert!(signed_distance(&m, &left) < 0.0);
    }

    #[test]
    fn the_hull_drops_duplicates_and_collinear_points_and_keeps_a_segment() {
        let pts = [
            Vector2::new(0.0, 0.0),
            Vector2::new(0.5, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, 0.0),
        ];
        assert_eq!(convex_hull(&pts), vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)]);
        let tri = [
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, 1.0),
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
        ];
        let h = convex_hull(&tri);
        assert_eq!(h.len(), 3);
        assert!(signed_area2(&h) > 0.0, "counter-clockwise: {h:?}");
        // A point (the same contact twice, or within 1e-12 m), and nothing.
        assert_eq!(convex_hull(&[Vector2::new(0.3, 0.2)]).len(), 1);
        assert_eq!(
            convex_hull(&[
                Vector2::new(0.3, 0.2),
                Vector2::new(0.3, 0.2 + 1e-13),
                Vector2::new(0.3, 0.2)
            ])
            .len(),
            1
        );
        assert!((signed_distance(&Vector2::new(0.3, 0.6), &[Vector2::new(0.3, 0.2)]) + 0.4).abs() < 1e-12);
        assert_eq!(signed_distance(&Vector2::zeros(), &[]), f64::NEG_INFINITY);
        // A segment of no length is its point, not a NaN.
        let a = Vector2::new(0.3, 0.2);
        assert!((signed_distance(&Vector2::new(0.3, 0.6), &[a, a]) + 0.4).abs() < 1e-12);
        assert!((closest_point(&Vector2::new(0.3, 0.6), &[a, a, Vector2::new(1.3, 0.2)]) - a).norm() < 1e-12);
    }

    /// Inside a long thin rectangle the margin is the distance to the
    /// nearest edge, whichever it is; outside beside an edge, minus the
    /// distance to that edge, not to a corner.
    #[test]
    fn the_margin_is_the_nearest_edge() {
        let r = [
            Vector2::new(0.0, 0.0),
            Vector2::new(0.24, 0.0),
            Vector2::new(0.24, 0.14),
            Vector2::new(0.0, 0.14),
        ];
        for (p, want) in [
            ((0.12, 0.03), 0.03),
            ((0.12, 0.12), 0.02),
            ((0.01, 0.07), 0.01),
            ((0.22, 0.07), 0.02),
            ((0.12, -0.01), -0.01),
            ((0.26, 0.07), -0.02),
            ((0.27, 0.18), -0.05),
        ] {
            let d = signed_distance(&Vector2::new(p.0, p.1), &r);
            assert!((d - want).abs() < 1e-12, "{p:?}: {d}, want {want}");
        }
    }

    #[test]
    fn a_cop_needs_more_than_the_minimum_force_and_a_number() {
        let (f, m) = (Vector3::new(0.0, 0.0, 10.0), Vector3::new(0.5, -1.0, 0.0));
        let sq = square(-0.5, -0.5, 1.0);
        let z = centre_of_pressure(&f, &m, &sq, &GroundPlane::FLAT, 9.0).unwrap();
        // p_x = −M_y / f_z, p_y = M_x / f_z.
        assert!((z.cop - Vector2::new(0.1, 0.05)).norm() < 1e-12 && z.normal_force == 10.0);
        assert!((z.margin - 0.4).abs() < 1e-12);
        assert!(centre_of_pressure(&f, &m, &sq, &GroundPlane::FLAT, 10.0).is_none());
        assert!(centre_of_pressure(&Vector3::new(0.0, 0.0, f64::NAN), &m, &sq, &GroundPlane::FLAT, 1.0).is_none());
        // Forces pulling away from the ground are no support points.
        let pts = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(0.0, 0.1, 0.0),
        ];
        let z = contact_zmp(
            &pts,
            &[
                Vector3::new(0.0, 0.0, 50.0),
                Vector3::new(0.0, 0.0, -1.0),
                Vector3::new(0.0, 0.0, 50.0),
            ],
            &GroundPlane::FLAT,
            1.0,
        )
        .unwrap();
        assert_eq!(z.hull.len(), 2);
    }
}
