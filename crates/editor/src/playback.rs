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

impl Playback {
    /// A new clip: keep the frame if it still exists.
    pub fn set_clip(&mut self, frames: usize, fps: f32) {
        self.frames = frames.max(1);
        self.fps = if fps > 0.0 { fps } else { 30.0 };
        self.frame = self.frame.min(self.frames - 1);
        self.carry = 0.0;
    }

    /// Step by `delta` frames (wraps when looping, else stops at the ends).
    pub fn step(&mut self, delta: i64) {
        let n = self.frames as i64;
        let f = self.frame as i64 + delta;
        self.frame = if self.looping {
            f.rem_euclid(n) as usize
        } else {
            f.clamp(0, n - 1) as usize
        };
    }

    /// Advance by `dt` seconds of wall time when playing; returns true while playing (the
    /// caller keeps repainting).
    pub fn advance(&mut self, dt: f32) -> bool {
        if !self.playing {
            self.carry = 0.0;
            return false;
        }
        self.carry += dt.clamp(0.0, 0.25) * self.speed;
        let per_frame = 1.0 / self.fps;
        while self.carry >= per_frame {
            self.carry -= per_frame;
            if !self.looping && self.frame + 1 >= self.frames {
                self.playing = false;
                self.carry = 0.0;
                break;
            }
            self.step(1);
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
