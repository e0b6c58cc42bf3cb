//! Playback of the clips: play and pause, step, scrub, loop, speed. Source and target play in
//! step (one frame index for both).

/// The playhead.
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    pub frame: usize,
    pub frames: usize,
    /// Frames per second of the clip.
    pub fps: f32,
    pub playing: bool,
    pub looping: bool,
    /// Playback speed (1: real time).
    pub speed: f32,
    /// Time since the current frame was shown (s).
    carry: f32,
}

impl Default for Playback {
    fn default() -> Self {
        Playback {
            frame: 0,
            frames: 1,
            fps: 30.0,
            playing: false,
            looping: true,
            speed: 1.0,
            carry: 0.0,
        }
    }
}

/// Slowest playback speed, times real time.
pub const MIN_SPEED: f32 = 0.01;

impl Playback {
    /// A new clip: keep the frame if it still exists.
    pub fn set_clip(&mut self, frames: usize, fps: f32) {
        self.frames = frames.max(1);
        self.fps = if fps.is_finite() && fps > 0.0 {
            fps
        } else {
            30.0
        };
        self.frame = self.frame.min(self.frames - 1);
        self.carry = 0.0;
    }

    /// Set the speed, held to `MIN_SPEED..=limits::PLAYBACK_SPEED`; a speed that is not a
    /// positive number is ignored.
    pub fn set_speed(&mut self, speed: f32) {
        if speed.is_finite() && speed > 0.0 {
            self.speed = speed.clamp(MIN_SPEED, tangent_core::limits::PLAYBACK_SPEED);
        }
    }

    /// Step by `delta` frames (wraps when looping, else stops at the ends).
    pub fn step(&mut self, delta: i64) {
        let n = self.frames.max(1) as i64;
        let f = (self.frame as i64).saturating_add(delta);
        self.frame = if self.looping {
            f.rem_euclid(n) as usize
        } else {
            f.clamp(0, n - 1) as usize
        };
    }

    /// Advance by `dt` seconds of wall time when playing; returns true while playing (the
    /// caller keeps repainting). The frames passed are counted by division, not one by one,
    /// so no speed, frame rate or time step can keep it busy: a speed or rate that is not a
    /// positive number plays at 1× or 30 fps, a speed past the limit at the limit.
    pub fn advance(&mut self, dt: f32) -> bool {
        if !self.playing {
            self.carry = 0.0;
            return false;
        }
        let speed = if self.speed.is_finite() && self.speed > 0.0 {
            self.speed
                .clamp(MIN_SPEED, tangent_core::limits::PLAYBACK_SPEED)
        } else {
            1.0
        };
        let fps = if self.fps.is_finite() && self.fps > 0.0 {
            self.fps
        } else {
            30.0
        };
        let dt = if dt.is_finite() {
            dt.clamp(0.0, 0.25)
        } else {
            0.0
        };
        if !self.carry.is_finite() || self.carry < 0.0 {
            self.carry = 0.0;
        }
        self.carry += dt * speed;
        let per_frame = 1.0 / fps;
        let passed = (self.carry as f64 / per_frame as f64).floor();
        if !(passed >= 1.0) {
            return true;
        }
        self.carry = (self.carry as f64 - passed * per_frame as f64).max(0.0) as f32;
        let n = self.frames.max(1);
        if self.looping {
            self.step((passed % n as f64) as i64);
        } else if self.frame as f64 + passed >= n as f64 {
            // Past the last frame: stop there.
            self.frame = n - 1;
            self.playing = false;
            self.carry = 0.0;
        } else {
            self.step(passed as i64);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn playing_advances_at_the_clip_rate_and_loops() {
        let mut p = Playback::default();
        p.set_clip(10, 10.0);
        p.playing = true;
        for _ in 0..5 {
            p.advance(0.1);
        }
        assert_eq!(p.frame, 5);
        p.speed = 2.0;
        for _ in 0..3 {
            p.advance(0.1);
        }
        assert_eq!(p.frame, 1, "wrapped past the end");
    }

    /// The hang: a session with speed 1e30 or inf made the frame loop run for ever.
    #[test]
    fn no_speed_or_rate_keeps_it_busy() {
        for speed in [1e30, f32::INFINITY, f32::NAN, -5.0, f32::MAX, 0.0] {
            for looping in [true, false] {
                let mut p = Playback {
                    looping,
                    speed,
                    ..Default::default()
                };
                p.set_clip(100, 30.0);
                p.playing = true;
                let t = std::time::Instant::now();
                for _ in 0..100 {
                    p.advance(0.25);
                    p.advance(f32::INFINITY);
                    p.advance(f32::NAN);
                }
                assert!(t.elapsed().as_secs_f32() < 0.5, "speed {speed}");
                assert!(p.frame < 100);
            }
        }
        // A frame rate set past `set_clip` is held too.
        let mut p = Playback {
            fps: 1e30,
            playing: true,
            ..Default::default()
        };
        p.frames = 7;
        p.advance(0.25);
        assert!(p.frame < 7);
        // At the limit, 16× of a 0.25 s step at 8 fps is 32 frames.
        let mut p = Playback::default();
        p.set_clip(1000, 8.0);
        p.set_speed(1e30);
        assert_eq!(p.speed, tangent_core::limits::PLAYBACK_SPEED);
        p.playing = true;
        p.advance(0.25);
        assert_eq!(p.frame, 32);
        p.set_speed(f32::NAN);
        assert_eq!(p.speed, tangent_core::limits::PLAYBACK_SPEED, "NaN ignored");
    }

    #[test]
    fn without_loop_it_stops_at_the_end() {
        let mut p = Playback {
            looping: false,
            ..Default::default()
        };
        p.set_clip(3, 10.0);
        p.playing = true;
        for _ in 0..10 {
            p.advance(0.1);
        }
        assert_eq!(p.frame, 2);
        assert!(!p.playing);
        p.step(-5);
        assert_eq!(p.frame, 0);
    }
}
