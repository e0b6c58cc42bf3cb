//! Small rotation helpers the reference pose and the fidelity measure share: the swing-twist
//! split, a rotation given by two frames, a rotation between two directions that stays defined
//! when they are opposite, and the circular mean of angles.

use glam::{Quat, Vec3};

/// The twist of `q` about the unit `axis`, in radians in (−π, π]: `q = swing · twist` with
/// `twist` a rotation about `axis` and `swing` about an axis perpendicular to it. When `q` turns
/// `axis` (almost) onto its opposite the twist is not defined and 0 is returned.
pub fn twist_angle(q: Quat, axis: Vec3) -> f32 {
    let v = Vec3::new(q.x, q.y, q.z);
    let p = v.dot(axis);
    if p.abs() < 1e-7 && q.w.abs() < 1e-7 {
        return 0.0;
    }
    let a = 2.0 * p.atan2(q.w);
    wrap_angle(a)
}

/// The swing angle of `q` about `axis` (radians, 0..π): how far `q` turns `axis` away.
pub fn swing_angle(q: Quat, axis: Vec3) -> f32 {
    (q * axis).dot(axis).clamp(-1.0, 1.0).acos()
}

/// An angle wrapped into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    let mut a = a % tau;
    if a <= -std::f32::consts::PI {
        a += tau;
    } else if a > std::f32::consts::PI {
        a -= tau;
    }
    a
}

/// The rotation taking the frame (`from_dir`, `from_side`) onto (`to_dir`, `to_side`): the
/// directions exactly, the sides as near as they can go once made perpendicular to them.
/// `None` when a side is (almost) parallel to its direction.
pub fn frame_rotation(
    from_dir: Vec3,
    from_side: Vec3,
    to_dir: Vec3,
    to_side: Vec3,
) -> Option<Quat> {
    let basis = |d: Vec3, s: Vec3| -> Option<glam::Mat3> {
        let d = d.try_normalize()?;
        let s = (s - d * s.dot(d)).try_normalize()?;
        Some(glam::Mat3::from_cols(d, s, d.cross(s)))
    };
    let a = basis(from_dir, from_side)?;
    let b = basis(to_dir, to_side)?;
    Some(Quat::from_mat3(&(b * a.transpose())).normalize())
}

/// The shortest rotation from unit `from` onto unit `to`; when they are (almost) opposite, the
/// half turn about `fallback` made perpendicular to `from` (so the choice is not left to
/// rounding).
pub fn arc(from: Vec3, to: Vec3, fallback: Vec3) -> Quat {
    if from.dot(to) > -0.999 {
        return Quat::from_rotation_arc(from, to);
    }
    let axis = (fallback - from * fallback.dot(from))
        .try_normalize()
        .unwrap_or_else(|| from.any_orthonormal_vector());
    Quat::from_axis_angle(axis, std::f32::consts::PI)
}

/// Circular mean of angles (radians) with weights, and the mean resultant length (0..1: how
/// well they agree). `None` when the weights sum to nothing.
pub fn circular_mean(angles: impl Iterator<Item = (f32, f32)>) -> Option<(f32, f32)> {
    let (mut s, mut c, mut w) = (0.0f64, 0.0f64, 0.0f64);
    for (a, wt) in angles {
        s += (a.sin() * wt) as f64;
        c += (a.cos() * wt) as f64;
        w += wt as f64;
    }
    if w <= 0.0 {
        return None;
    }
    let r = (s * s + c * c).sqrt() / w;
    Some((s.atan2(c) as f32, r as f32))
}

/// The angle between two directions, in degrees (0 when either is zero).
pub fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    match (a.try_normalize(), b.try_normalize()) {
        (Some(a), Some(b)) => a.dot(b).clamp(-1.0, 1.0).acos().to_degrees(),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn twist_of_a_swing_times_a_twist_is_the_twist() {
        let axis = Vec3::new(1.0, 2.0, -0.5).normalize();
        let perp = axis.any_orthonormal_vector();
        for t in [-2.5f32, -0.3, 0.0, 0.7, 3.0] {
            for s in [0.0f32, 0.4, 1.2, 2.0] {
                let q = Quat::from_axis_angle(perp, s) * Quat::from_axis_angle(axis, t);
                assert!((twist_angle(q, axis) - t).abs() < 1e-4, "t {t} s {s}");
                assert!((swing_angle(q, axis) - s).abs() < 1e-3, "t {t} s {s}");
            }
        }
    }

    #[test]
    fn frames_map_onto_each_other() {
        let q = frame_rotation(Vec3::X, Vec3::Y, Vec3::Y, Vec3::Z).unwrap();
        assert!((q * Vec3::X).distance(Vec3::Y) < 1e-6);
        assert!((q * Vec3::Y).distance(Vec3::Z) < 1e-6);
        // The side is made perpendicular first.
        let q = frame_rotation(Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::X, Vec3::Z).unwrap();
        assert!((q * Vec3::Y).distance(Vec3::Z) < 1e-6);
        assert!(frame_rotation(Vec3::X, Vec3::X, Vec3::Y, Vec3::Z).is_none());
    }

    #[test]
    fn opposite_directions_turn_about_the_fallback() {
        let q = arc(Vec3::Y, -Vec3::Y, Vec3::X);
        assert!((q * Vec3::Y).distance(-Vec3::Y) < 1e-6);
        assert!(
            (q * Vec3::X).distance(Vec3::X) < 1e-6,
            "the fallback axis stays"
        );
        let q = arc(Vec3::X, Vec3::Y, Vec3::Z);
        assert!((q * Vec3::X).distance(Vec3::Y) < 1e-6);
    }

    #[test]
    fn circular_mean_wraps() {
        let (m, r) = circular_mean([(PI - 0.1, 1.0), (-PI + 0.1, 1.0)].into_iter()).unwrap();
        assert!((m.abs() - PI).abs() < 1e-5 && r > 0.99);
        let (m, _) = circular_mean([(FRAC_PI_2, 1.0), (0.0, 1.0)].into_iter()).unwrap();
        assert!((m - FRAC_PI_4).abs() < 1e-6);
        assert!(circular_mean(std::iter::empty()).is_none());
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
    }
}
