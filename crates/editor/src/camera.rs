//! The orbit camera of a 3D view: drag to orbit, right-drag or shift-drag to pan, wheel to
//! zoom, F to frame the body.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use tangent_render::raster::{Camera, Projection, DEFAULT_FOV_Y_DEG};

/// Orbit around `target`: `yaw` about +Y (radians, 0 looks along −Z, at the character's front),
/// `pitch` up from the horizon (radians), `distance` from the target (metres).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub yaw: f32,
    pub pitch: f32,
    pub distance: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Vec3::new(0.0, 0.9, 0.0),
            yaw: 0.5,
            pitch: 0.12,
            distance: 3.6,
        }
    }
}

/// Radians per dragged point.
const ORBIT_SPEED: f32 = 0.008;

impl OrbitCamera {
    /// Where the eye is.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(sy * cp, sp, cy * cp) * self.distance
    }

    /// The renderer's camera.
    pub fn camera(&self) -> Camera {
        Camera {
            eye: self.eye(),
            target: self.target,
            up: Vec3::Y,
            projection: Projection::Perspective {
                fov_y_deg: DEFAULT_FOV_Y_DEG,
            },
            near: (self.distance * 0.02).max(0.01),
            far: self.distance * 20.0 + 10.0,
        }
    }

    /// Orbit by a drag of `dx, dy` points.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * ORBIT_SPEED;
        self.pitch = (self.pitch + dy * ORBIT_SPEED).clamp(-1.45, 1.45);
    }

    /// Pan by a drag of `dx, dy` points in a view `view_height` points tall: the target moves
    /// with the pointer.
    pub fn pan(&mut self, dx: f32, dy: f32, view_height: f32) {
        let cam = self.camera();
        let (right, up, _) = cam.basis();
        let metres_per_point = 2.0 * self.distance * (DEFAULT_FOV_Y_DEG.to_radians() * 0.5).tan()
            / view_height.max(1.0);
        self.target += (-right * dx + up * dy) * metres_per_point;
    }

    /// Zoom by `steps` wheel notches (positive: closer).
    pub fn zoom(&mut self, steps: f32) {
        self.distance = (self.distance * 0.9f32.powf(steps)).clamp(0.2, 50.0);
    }

    /// Zoom by `steps` toward the point under the pointer: `at` is the pointer in the view,
    /// `-1..1` from left to right and bottom to top, `aspect` the view's width over height. The
    /// point of the focal plane (through the target, facing the camera) under the pointer
    /// stays under it.
    pub fn zoom_at(&mut self, steps: f32, at: glam::Vec2, aspect: f32) {
        let before = self.distance;
        self.zoom(steps);
        let k = self.distance / before;
        let (right, up, _) = self.camera().basis();
        let half_h = before * (DEFAULT_FOV_Y_DEG.to_radians() * 0.5).tan();
        let p = self.target + right * (at.x * half_h * aspect) + up * (at.y * half_h);
        self.target += (p - self.target) * (1.0 - k);
    }

    /// Look at the box `lo..hi` (metres) so it fills the view, keeping the direction.
    pub fn frame(&mut self, lo: Vec3, hi: Vec3) {
        if !(lo.x <= hi.x) {
            return;
        }
        self.target = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(0.1);
        self.distance = radius / (DEFAULT_FOV_Y_DEG.to_radians() * 0.5).sin() * 1.05;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eye_keeps_its_distance_and_pitch_is_limited() {
        let mut c = OrbitCamera::default();
        c.orbit(123.0, 10_000.0);
        assert!((c.eye().distance(c.target) - c.distance).abs() < 1e-4);
        assert!(c.pitch <= 1.45);
    }

    #[test]
    fn framing_puts_the_box_in_view() {
        let mut c = OrbitCamera::default();
        c.frame(Vec3::new(-0.3, 0.0, -0.2), Vec3::new(0.3, 1.8, 0.2));
        assert!((c.target - Vec3::new(0.0, 0.9, 0.0)).length() < 1e-5);
        let cam = c.camera();
        for p in [Vec3::new(-0.3, 0.0, 0.2), Vec3::new(0.3, 1.8, -0.2)] {
            let s = cam.project(p, 800, 800).expect("in front of the camera");
            assert!(
                s.x >= 0.0 && s.x <= 800.0 && s.y >= 0.0 && s.y <= 800.0,
                "{s}"
            );
        }
    }

    #[test]
    fn zooming_at_the_pointer_keeps_the_point_under_it() {
        let mut c = OrbitCamera::default();
        let at = glam::Vec2::new(0.5, -0.3);
        let aspect = 1.5;
        let (w, h) = (900u32, 600u32);
        let px = glam::Vec2::new((at.x * 0.5 + 0.5) * w as f32, (0.5 - at.y * 0.5) * h as f32);
        // The focal-plane point under the pointer before zooming.
        let (right, up, _) = c.camera().basis();
        let half_h = c.distance * (DEFAULT_FOV_Y_DEG.to_radians() * 0.5).tan();
        let p = c.target + right * (at.x * half_h * aspect) + up * (at.y * half_h);
        assert!(c.camera().project(p, w, h).unwrap().distance(px) < 0.5);
        c.zoom_at(3.0, at, aspect);
        let q = c.camera().project(p, w, h).unwrap();
        assert!(q.distance(px) < 0.5, "{q} vs {px}");
        assert!(c.distance < OrbitCamera::default().distance);
    }

    #[test]
    fn panning_moves_the_target_sideways() {
        let mut c = OrbitCamera {
            yaw: 0.0,
            ..Default::default()
        };
        let t0 = c.target;
        c.pan(100.0, 0.0, 500.0);
        let d = c.target - t0;
        assert!(d.x < 0.0 && d.y.abs() < 1e-6 && d.z.abs() < 1e-6, "{d}");
    }
}
