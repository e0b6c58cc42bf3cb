//! The same performance written as a BVH in another spelling: rotation order, unit, up axis,
//! a turn about the vertical, the root moved, other joint names. The invariance tests read it
//! back and check that the copy does not change.

use glam::{EulerRot, Quat, Vec3};
use std::fmt::Write;
use tangent_core::rig::{Clip, Skeleton};

/// How a BVH spells a performance.
#[derive(Clone, Debug)]
pub struct BvhSpelling {
    /// The rotation channels' order, as listed (`"ZXY"`: `Zrotation Xrotation Yrotation`).
    pub order: &'static str,
    /// Metres per file unit.
    pub metres_per_unit: f32,
    /// The turn from Tangent's world (Y up) to the file's (`Quat::IDENTITY`: Y up; a quarter
    /// turn about X: Z up).
    pub up: Quat,
    /// A turn about the vertical (radians) applied to the whole performance first.
    pub turn: f32,
    /// Added to the root's position every frame (metres, after the turn).
    pub shift: Vec3,
    /// A name for each joint (`None`: the skeleton's own).
    pub names: Option<Vec<String>>,
}

impl Default for BvhSpelling {
    fn default() -> Self {
        BvhSpelling {
            order: "ZXY",
            metres_per_unit: 0.01,
            up: Quat::IDENTITY,
            turn: 0.0,
            shift: Vec3::ZERO,
            names: None,
        }
    }
}

/// The six Euler orders of three rotation channels.
pub const ORDERS: [&str; 6] = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"];

fn euler(order: &str) -> EulerRot {
    match order {
        "XYZ" => EulerRot::XYZ,
        "XZY" => EulerRot::XZY,
        "YXZ" => EulerRot::YXZ,
        "YZX" => EulerRot::YZX,
        "ZXY" => EulerRot::ZXY,
        _ => EulerRot::ZYX,
    }
}

/// Whether a joint is written as an `End Site`: a leaf the file does not animate whose name
/// is its parent's with `_End` (how the importer names end sites).
fn is_end_site(skeleton: &Skeleton, clip: &Clip, j: usize) -> bool {
    let Some(p) = skeleton.parents[j] else {
        return false;
    };
    skeleton.children(j).next().is_none()
        && !clip.animated_translation[j]
        && skeleton.names[j] == format!("{}_End", skeleton.names[p])
}

/// `skeleton` and `clip` (metres, Y up, rest rotations the identity as a BVH has them) as BVH
/// text in `spelling`.
pub fn write_bvh(skeleton: &Skeleton, clip: &Clip, spelling: &BvhSpelling) -> String {
    let world = spelling.up * Quat::from_rotation_y(spelling.turn);
    let unit = 1.0 / spelling.metres_per_unit;
    let name = |j: usize| -> String {
        match &spelling.names {
            Some(n) => n[j].clone(),
            None => skeleton.names[j].clone(),
        }
    };
    let axes: Vec<char> = spelling.order.chars().collect();
    let mut out = String::from("HIERARCHY\n");
    // Channels in hierarchy order, with the joints that have position channels.
    let mut written: Vec<(usize, bool)> = Vec::new();
    fn emit(
        j: usize,
        depth: usize,
        skeleton: &Skeleton,
        clip: &Clip,
        out: &mut String,
        written: &mut Vec<(usize, bool)>,
        ctx: &(&dyn Fn(usize) -> String, Quat, f32, &[char]),
    ) {
        let (name, world, unit, axes) = ctx;
        let pad = "  ".repeat(depth);
        let offset = *world * skeleton.rest_local[j].translation * *unit;
        if is_end_site(skeleton, clip, j) {
            let _ = writeln!(
                out,
                "{pad}End Site\n{pad}{{\n{pad}  OFFSET {:.6} {:.6} {:.6}\n{pad}}}",
                offset.x, offset.y, offset.z
            );
            return;
        }
        let kind = if skeleton.parents[j].is_none() {
            "ROOT"
        } else {
            "JOINT"
        };
        let position = skeleton.parents[j].is_none() || clip.animated_translation[j];
        let rot: Vec<String> = axes.iter().map(|a| format!("{a}rotation")).collect();
        let channels = if position {
            format!("CHANNELS 6 Xposition Yposition Zposition {}", rot.join(" "))
        } else {
            format!("CHANNELS 3 {}", rot.join(" "))
        };
        let _ = writeln!(
            out,
            "{pad}{kind} {}\n{pad}{{\n{pad}  OFFSET {:.6} {:.6} {:.6}\n{pad}  {channels}",
            name(j),
            offset.x,
            offset.y,
            offset.z
        );
        written.push((j, position));
        let kids: Vec<usize> = skeleton.children(j).collect();
        if kids.is_empty() {
            let _ = writeln!(
                out,
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET 0 0 0\n{pad}  }}"
            );
        }
        for k in kids {
            emit(k, depth + 1, skeleton, clip, out, written, ctx);
        }
        let _ = writeln!(out, "{pad}}}");
    }
    let ctx: (&dyn Fn(usize) -> String, Quat, f32, &[char]) = (&name, world, unit, &axes);
    for root in (0..skeleton.len()).filter(|j| skeleton.parents[*j].is_none()) {
        emit(root, 0, skeleton, clip, &mut out, &mut written, &ctx);
    }
    let frames = clip.frame_count();
    let _ = writeln!(
        out,
        "MOTION\nFrames: {frames}\nFrame Time: {:.8}",
        1.0 / clip.fps
    );
    for f in 0..frames {
        let mut line = String::new();
        for &(j, position) in &written {
            if position {
                let mut t = world * clip.translations_at(f)[j];
                if skeleton.parents[j].is_none() {
                    t += spelling.up * spelling.shift;
                }
                let t = t * unit;
                let _ = write!(line, "{:.6} {:.6} {:.6} ", t.x, t.y, t.z);
            }
            let q = (world * clip.rotations_at(f)[j] * world.inverse()).normalize();
            let (a, b, c) = q.to_euler(euler(spelling.order));
            let _ = write!(
                line,
                "{:.6} {:.6} {:.6} ",
                a.to_degrees(),
                b.to_degrees(),
                c.to_degrees()
            );
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// glam's intrinsic orders compose as a BVH lists its channels: ZXY is Rz · Rx · Ry.
    #[test]
    fn euler_orders_are_the_channel_orders() {
        let (a, b, c) = (0.3f32, -0.7f32, 1.1f32);
        let q = Quat::from_rotation_z(a) * Quat::from_rotation_x(b) * Quat::from_rotation_y(c);
        let (x, y, z) = q.to_euler(EulerRot::ZXY);
        assert!((x - a).abs() < 1e-5 && (y - b).abs() < 1e-5 && (z - c).abs() < 1e-5);
    }
}
