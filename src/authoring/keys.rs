//! Keys and curves: cubic Hermite through keys (Catmull–Rom tangents, zero tangents at keys
//! that stop), easing, and small periodic motions.

use std::ops::{Add, Mul, Sub};

/// Values a curve can pass through.
pub trait Value: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f32, Output = Self> {}
impl<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f32, Output = T>> Value for T {}

/// A key: time (seconds), value, and whether the motion comes to rest there (zero tangent:
/// ease in and out) or flows through it.
#[derive(Clone, Copy, Debug)]
pub struct Key<T> {
    pub t: f32,
    pub v: T,
    pub stop: bool,
}

/// A key where the motion comes to rest.
pub fn hold<T>(t: f32, v: T) -> Key<T> {
    Key { t, v, stop: true }
}

/// A key the motion flows through.
pub fn pass<T>(t: f32, v: T) -> Key<T> {
    Key { t, v, stop: false }
}

/// Index `i` of the segment `[t_i, t_{i+1}]` holding `t` and the local parameter in it.
pub fn segment<T>(keys: &[Key<T>], t: f32) -> (usize, f32) {
    assert!(!keys.is_empty());
    if keys.len() == 1 || t <= keys[0].t {
        return (0, 0.0);
    }
    let last = keys.len() - 1;
    if t >= keys[last].t {
        return (last.saturating_sub(1), 1.0);
    }
    let i = keys.windows(2).position(|w| t < w[1].t).unwrap_or(last - 1);
    let span = (keys[i + 1].t - keys[i].t).max(1e-6);
    (i, (t - keys[i].t) / span)
}

/// Tangent (value per second) at key `i`.
fn tangent<T: Value>(keys: &[Key<T>], i: usize) -> T {
    let k = &keys[i];
    if k.stop || i == 0 || i + 1 >= keys.len() {
        return k.v * 0.0;
    }
    let (a, b) = (&keys[i - 1], &keys[i + 1]);
    (b.v - a.v) * (1.0 / (b.t - a.t).max(1e-6))
}

/// The curve through `keys` at time `t` (held constant before the first and after the last).
pub fn eval<T: Value>(keys: &[Key<T>], t: f32) -> T {
    if keys.len() == 1 {
        return keys[0].v;
    }
    let (i, s) = segment(keys, t);
    if s <= 0.0 && t <= keys[0].t {
        return keys[0].v;
    }
    let (k0, k1) = (&keys[i], &keys[i + 1]);
    let h = k1.t - k0.t;
    let m0 = tangent(keys, i) * h;
    let m1 = tangent(keys, i + 1) * h;
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    k0.v * h00 + m0 * h10 + k1.v * h01 + m1 * h11
}

/// Smoothstep easing of `x` clamped to `[0, 1]`.
pub fn smooth(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// 0 before `a`, easing to 1 at `b`, holding 1 to `c`, easing back to 0 at `d`.
pub fn window(t: f32, a: f32, b: f32, c: f32, d: f32) -> f32 {
    if t < b {
        smooth((t - a) / (b - a).max(1e-6))
    } else if t <= c {
        1.0
    } else {
        1.0 - smooth((t - c) / (d - c).max(1e-6))
    }
}

/// A breath: slow sine, `period` seconds, phase in seconds.
pub fn breath(t: f32, period: f32, phase: f32) -> f32 {
    ((t + phase) / period * std::f32::consts::TAU).sin()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_passes_through_keys_and_eases() {
        let k = [hold(0.0, 0.0f32), pass(1.0, 1.0), hold(2.0, 0.0)];
        assert!((eval(&k, 0.0)).abs() < 1e-6);
        assert!((eval(&k, 1.0) - 1.0).abs() < 1e-6);
        assert!((eval(&k, 2.0)).abs() < 1e-6);
        // Eases out of the first key: slow start.
        assert!(eval(&k, 0.05) < 0.02);
        assert!((eval(&k, 5.0)).abs() < 1e-6);
    }
}
