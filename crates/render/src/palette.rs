//! Colours shared by the editor's views and the PNGs: body colours, the contact heatmap ramp
//! and the penetration red. Inputs are linear-ish `0..1` RGB; outputs sRGB-encoded RGBA8.

/// The source body, the copy, the solved motion.
pub const SOURCE: [f32; 3] = [0.55, 0.68, 0.85];
pub const COPY: [f32; 3] = [0.85, 0.62, 0.50];
pub const SOLVED: [f32; 3] = [0.55, 0.80, 0.55];

/// Penetrating vertices.
pub const PENETRATION: [u8; 4] = [230, 25, 25, 255];

/// The heatmap's stops, weak to strong contact: violet, then pink, then yellow. Unlike the body
/// colours (blue, orange, green) and the penetration red.
const RAMP: [[f32; 3]; 3] = [[0.55, 0.25, 0.90], [0.95, 0.40, 0.75], [1.00, 0.92, 0.20]];

fn to_u8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// `base` blended toward the heat ramp by contact strength `s` (`0..1`): 0 keeps the body
/// colour, small values tint it violet, 1 is yellow.
pub fn heat(base: [f32; 3], s: f32) -> [u8; 4] {
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if s <= 0.0 {
        return [to_u8(base[0]), to_u8(base[1]), to_u8(base[2]), 255];
    }
    // Position on the ramp, and how much of the ramp shows over the base.
    let t = s * (RAMP.len() - 1) as f32;
    let k = (t.floor() as usize).min(RAMP.len() - 2);
    let u = t - k as f32;
    let mix = (s * 3.0).min(1.0);
    let mut out = [0u8; 4];
    for c in 0..3 {
        let ramp = RAMP[k][c] * (1.0 - u) + RAMP[k + 1][c] * u;
        out[c] = to_u8(base[c] * (1.0 - mix) + ramp * mix);
    }
    out[3] = 255;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_contact_keeps_the_body_colour_and_full_contact_is_yellow() {
        assert_eq!(heat([0.5, 0.5, 0.5], 0.0), [128, 128, 128, 255]);
        assert_eq!(heat([0.5, 0.5, 0.5], f32::NAN), [128, 128, 128, 255]);
        assert_eq!(heat([0.5, 0.5, 0.5], 1.0), [255, 235, 51, 255]);
        assert_eq!(heat([0.5, 0.5, 0.5], 7.0), heat([0.5, 0.5, 0.5], 1.0));
        // Never red: red means penetration.
        for i in 0..=20 {
            let c = heat(SOURCE, i as f32 / 20.0);
            assert!(!(c[0] > 200 && c[1] < 80), "{c:?}");
        }
    }
}
