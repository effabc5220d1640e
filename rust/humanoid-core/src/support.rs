//! Support polygons: the convex hull of contact points and the signed
//! distance of a ZMP to its edge (positive inside).

use nalgebra::{Vector2, Vector3};

/// The measured ZMP of one instant: centre of pressure on the ground plane
/// z = 0, support polygon and margin.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactZmp {
    pub cop: Vector2<f64>,
    pub normal_force: f64,
    pub hull: Vec<Vector2<f64>>,
    /// Signed distance from the CoP to the hull's edge, positive inside.
    pub margin: f64,
}

/// Centre of pressure of point contact forces (world frame), from the total
/// moment about the origin: p_x = −M_y / f_z, p_y = M_x / f_z. `None` when
/// the total normal force is below `min_force` (airborne, or nearly).
pub fn contact_zmp(points: &[Vector3<f64>], forces: &[Vector3<f64>], min_force: f64) -> Option<ContactZmp> {
    let mut f = Vector3::zeros();
    let mut m = Vector3::zeros();
    for (p, fi) in points.iter().zip(forces) {
        f += fi;
        m += p.cross(fi);
    }
    if !(f.z > min_force) {
        return None;
    }
    let cop = Vector2::new(-m.y / f.z, m.x / f.z);
    let xy: Vec<Vector2<f64>> = points.iter().zip(forces).filter(|(_, fi)| fi.z > 0.0).map(|(p, _)| p.xy()).collect();
    let hull = convex_hull(&xy);
    let margin = signed_distance(&cop, &hull);
    Some(ContactZmp { cop, normal_force: f.z, hull, margin })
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
        let iter: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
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

/// Signed distance from `p` to the boundary of a counter-clockwise convex
/// polygon: positive inside, negative outside. Degenerate hulls (a point or
/// a segment) give minus the distance to them.
pub fn signed_distance(p: &Vector2<f64>, hull: &[Vector2<f64>]) -> f64 {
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
                let side = e.perp(&(p - a)) / e.norm();
                if side < 0.0 {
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

fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let e = b - a;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 { ((p - a).dot(&e) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + e * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_of_pressure_of_two_unequal_forces() {
        let pts = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.2, 0.1, 0.0), Vector3::new(0.2, 0.0, 0.0), Vector3::new(0.0, 0.1, 0.0)];
        let f = [Vector3::new(1.0, 0.0, 300.0), Vector3::new(0.0, 2.0, 100.0), Vector3::zeros(), Vector3::zeros()];
        let z = contact_zmp(&pts, &f, 1.0).unwrap();
        // Weighted mean of the points by normal force; tangential forces at z = 0 add no moment.
        assert!((z.cop - Vector2::new(0.05, 0.025)).norm() < 1e-12);
        assert_eq!(z.hull.len(), 2, "unloaded points are not support");
        assert!(contact_zmp(&pts, &[Vector3::zeros(); 4], 1.0).is_none());
        let all = [Vector3::new(0.0, 0.0, 100.0); 4];
        let z = contact_zmp(&pts, &all, 1.0).unwrap();
        assert!((z.margin - 0.05).abs() < 1e-12);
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
}
