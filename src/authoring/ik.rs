//! Inverse kinematics helpers: frame alignment, analytic two-bone IK, swing–twist.

use glam::{Mat3, Quat, Vec3};

/// The rotation that takes the frame spanned by `(u0, v0)` onto the frame of `(u, v)`: `u0`
/// goes exactly onto `u`, and `v0` onto `v` as far as the first constraint allows
/// (Gram–Schmidt on both pairs).
pub fn align(u0: Vec3, v0: Vec3, u: Vec3, v: Vec3) -> Quat {
    let basis = |a: Vec3, b: Vec3| {
        let x = a.normalize();
        let y = (b - x * b.dot(x)).normalize();
        Mat3::from_cols(x, y, x.cross(y))
    };
    let b0 = basis(u0, v0);
    let b1 = basis(u, v);
    Quat::from_mat3(&(b1 * b0.transpose())).normalize()
}

/// A unit vector perpendicular to `d`, as close to `hint` as possible.
pub fn perpendicular(d: Vec3, hint: Vec3) -> Vec3 {
    let p = hint - d * hint.dot(d);
    p.try_normalize()
        .unwrap_or_else(|| d.any_orthonormal_vector())
}

/// Two-bone IK result: the middle joint's position and the hinge axis.
#[derive(Clone, Copy, Debug)]
pub struct TwoBone {
    pub mid: Vec3,
    pub end: Vec3,
    /// Unit hinge axis `normalize(pole⊥ × dir)`; the middle joint bends about it.
    pub hinge: Vec3,
    /// How far the target was out of reach (metres, 0 when reached).
    pub miss: f32,
}

/// Place the middle joint of a chain `root → mid → end` with bone lengths `a` and `b` so the
/// end reaches `target`, the middle joint pointing towards `pole` (a direction).
pub fn two_bone(root: Vec3, a: f32, b: f32, target: Vec3, pole: Vec3) -> TwoBone {
    let to = target - root;
    let dist = to.length().max(1e-6);
    let dir = to / dist;
    let lo = (a - b).abs() * 1.001 + 1e-4;
    let hi = (a + b) * 0.9995;
    let d = dist.clamp(lo, hi);
    let cos_a = ((a * a + d * d - b * b) / (2.0 * a * d)).clamp(-1.0, 1.0);
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    let p = perpendicular(dir, pole);
    let mid = root + (dir * cos_a + p * sin_a) * a;
    let end = root + dir * d;
    TwoBone {
        mid,
        end,
        hinge: p.cross(dir).normalize(),
        miss: (dist - d).max(0.0),
    }
}

/// Split `q` into `swing * twist` with the twist about unit `axis`; returns the twist angle
/// (radians, in `(-π, π]`).
pub fn twist_angle(q: Quat, axis: Vec3) -> f32 {
    let v = Vec3::new(q.x, q.y, q.z);
    let p = axis * v.dot(axis);
    let t = Quat::from_xyzw(p.x, p.y, p.z, q.w);
    if t.length_squared() < 1e-12 {
        return 0.0;
    }
    let t = t.normalize();
    let (ax, ang) = t.to_axis_angle();
    let a = if ax.dot(axis) < 0.0 { -ang } else { ang };
    if a > std::f32::consts::PI {
        a - 2.0 * std::f32::consts::PI
    } else if a < -std::f32::consts::PI {
        a + 2.0 * std::f32::consts::PI
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_bone_reaches_and_bends_towards_the_pole() {
        let r = two_bone(
            Vec3::ZERO,
            0.3,
            0.25,
            Vec3::new(0.3, -0.2, 0.1),
            Vec3::NEG_Z,
        );
        assert!((r.mid.length() - 0.3).abs() < 1e-5);
        assert!((r.end.distance(r.mid) - 0.25).abs() < 1e-5);
        assert!(r.end.distance(Vec3::new(0.3, -0.2, 0.1)) < 1e-5);
        assert!(r.mid.z < 0.0);
    }

    #[test]
    fn align_maps_frames() {
        let q = align(Vec3::X, Vec3::Y, Vec3::Y, Vec3::NEG_X);
        assert!((q * Vec3::X).distance(Vec3::Y) < 1e-5);
        assert!((q * Vec3::Y).distance(Vec3::NEG_X) < 1e-5);
    }

    #[test]
    fn twist_of_a_pure_twist() {
        let q = Quat::from_axis_angle(Vec3::Y, 0.7) * Quat::IDENTITY;
        assert!((twist_angle(q, Vec3::Y) - 0.7).abs() < 1e-5);
        let s = Quat::from_axis_angle(Vec3::X, 0.3) * Quat::from_axis_angle(Vec3::Y, -0.4);
        assert!((twist_angle(s, Vec3::Y) + 0.4).abs() < 0.05);
    }
}
