//! The six built-in motions. Times are seconds; positions are written in the slim body's rest
//! pose (metres, +Z forward, +X the body's left) and carried by an anchor.

use super::keys::{breath, eval, hold, pass, smooth, window, Key};
use super::{
    ik, planted_legs, Anchor, ArmFn, ArmGoal, ArmKey, Body, ContactSpan, Fingers, LegGoal, Spec,
    Torso, FPS, GAP_AIM,
};
use glam::{Quat, Vec3};

/// Mirror a vector for the other side (`s` = 1 mirrors X).
fn side(v: Vec3, s: usize) -> Vec3 {
    if s == 0 {
        v
    } else {
        Vec3::new(-v.x, v.y, v.z)
    }
}

fn frame(t: f32) -> usize {
    (t * FPS).round() as usize
}

fn span(t0: f32, t1: f32, a: &str, b: &str) -> ContactSpan {
    ContactSpan {
        frames: [frame(t0) + 1, frame(t1) - 1],
        a: a.into(),
        b: b.into(),
    }
}

fn chest(body: &Body) -> Anchor {
    Anchor::Joint(body.spine[2])
}

/// A key in the chest's frame.
fn chest_key(body: &Body, palm: Vec3, fingers: Vec3, normal: Vec3, pole: Vec3) -> ArmKey {
    ArmKey {
        anchor: chest(body),
        dir_anchor: chest(body),
        palm,
        fingers: fingers.normalize(),
        normal: normal.normalize(),
        pole: pole.normalize(),
    }
}

/// Arms hanging relaxed at the sides, palms towards the thighs, elbows a little back.
fn relaxed(body: &Body, s: usize) -> ArmKey {
    chest_key(
        body,
        side(Vec3::new(0.262, 0.885, 0.035), s),
        side(Vec3::new(0.0, -1.0, 0.14), s),
        side(Vec3::new(-1.0, 0.0, 0.12), s),
        side(Vec3::new(0.35, 0.0, -1.0), s),
    )
}

/// `k` moved `by` in its anchor's rest frame.
fn moved(k: ArmKey, by: Vec3) -> ArmKey {
    ArmKey {
        palm: k.palm + by,
        ..k
    }
}

fn keyed(keys: Vec<Key<ArmKey>>) -> ArmFn {
    Box::new(move |t, body, pose| body.keyed_goal(pose, &keys, t))
}

/// A contact key: the palm on a surface vertex (rest position `p`, normal `n`), facing it, the
/// fingers as near `fingers` as the palm allows; directions carried by `dir_anchor`.
fn touch(v: u32, p: Vec3, n: Vec3, fingers: Vec3, pole: Vec3, dir_anchor: Anchor) -> ArmKey {
    let normal = -n;
    ArmKey {
        anchor: Anchor::Vertex(v),
        dir_anchor,
        palm: p + n * GAP_AIM,
        fingers: ik::perpendicular(normal, fingers),
        normal,
        pole: pole.normalize(),
    }
}

/// Breathing, a soft stance and small head motion: the idle layer under every standing clip.
fn idle(t: f32, phase: f32) -> Torso {
    let b = breath(t, 3.4, phase);
    let mut o = Torso {
        pelvis: Vec3::new(0.004 * (0.7 * t + phase).sin(), -0.016 + 0.0015 * b, 0.0),
        ..Default::default()
    };
    o.pelvis_rot = Vec3::new(
        0.01 * (0.5 * t + phase).sin(),
        0.0,
        0.008 * (0.7 * t + phase).sin(),
    );
    o.spine[1] = Vec3::new(0.0, -0.008 * b, 0.0);
    o.spine[2] = Vec3::new(0.0, -0.012 * b, -0.006 * (0.7 * t + phase).sin());
    o.neck = Vec3::new(0.02 * (0.6 * t + 1.3 + phase).sin(), 0.01 * b, 0.0);
    o.head = Vec3::new(
        0.03 * (0.45 * t + 0.4 + phase).sin(),
        0.015 * (0.8 * t + phase).sin(),
        0.01 * (0.35 * t + 2.0).sin(),
    );
    for s in 0..2 {
        // The shoulders lift a touch with each breath.
        let r = 0.012 * b * if s == 0 { 1.0 } else { -1.0 };
        o.clav[s] = Vec3::new(0.0, 0.0, r);
    }
    o
}

const RELAXED_FINGERS: Fingers = Fingers {
    curl: 0.28,
    tip: 0.2,
    thumb: 0.25,
    spread: 0.03,
};

fn mix_fingers(a: Fingers, b: Fingers, w: f32) -> Fingers {
    let l = |x: f32, y: f32| x + (y - x) * w;
    Fingers {
        curl: l(a.curl, b.curl),
        tip: l(a.tip, b.tip),
        thumb: l(a.thumb, b.thumb),
        spread: l(a.spread, b.spread),
    }
}

/// Lerp of two goals (directions renormalised).
fn blend(a: &ArmGoal, b: &ArmGoal, w: f32) -> ArmGoal {
    let fingers = a.fingers.lerp(b.fingers, w).normalize();
    ArmGoal {
        palm: a.palm.lerp(b.palm, w),
        fingers,
        normal: ik::perpendicular(fingers, a.normal.lerp(b.normal, w)),
        pole: a.pole.lerp(b.pole, w).normalize(),
    }
}

// ---------------------------------------------------------------------------------------------
// clap

/// Frames where the palms meet (each clap is held two frames).
const CLAPS: [usize; 4] = [37, 50, 62, 75];
/// How far apart the palms open before each clap and after the last (metres).
const CLAP_OPEN: [f32; 5] = [0.33, 0.29, 0.25, 0.31, 0.30];
const CLAP_IN: f32 = 0.95;
const CLAP_OUT: f32 = 2.85;

/// Distance between the palms at `t`: a rebound after each clap, then a fast approach.
fn clap_separation(t: f32) -> f32 {
    let tc: Vec<(f32, f32)> = CLAPS
        .iter()
        .map(|&f| (f as f32 / FPS, (f + 1) as f32 / FPS))
        .collect();
    if t < tc[0].0 {
        let x = ((tc[0].0 - t) / (tc[0].0 - CLAP_IN)).clamp(0.0, 1.0);
        return CLAP_OPEN[0] * (x.powf(0.9) * std::f32::consts::FRAC_PI_2).sin();
    }
    for i in 0..tc.len() {
        if t <= tc[i].1 {
            return 0.0;
        }
        if i + 1 < tc.len() && t < tc[i + 1].0 {
            let x = (t - tc[i].1) / (tc[i + 1].0 - tc[i].1);
            return CLAP_OPEN[i + 1] * (x.powf(1.2) * std::f32::consts::PI).sin();
        }
    }
    let last = tc[tc.len() - 1].1;
    let x = ((t - last) / (CLAP_OUT - last)).clamp(0.0, 1.0);
    CLAP_OPEN[4] * (x.powf(0.8) * std::f32::consts::FRAC_PI_2).sin()
}

/// Follow-through after each clap (0..1, peaks just after the contact).
fn clap_pulse(t: f32) -> f32 {
    CLAPS
        .iter()
        .map(|&f| {
            let d = (t - (f as f32 + 1.5) / FPS) / 0.09;
            (-d * d).exp()
        })
        .sum()
}

fn clap(body: &Body) -> Spec {
    let frames = 121;
    let torso = Box::new(|t: f32| {
        let p = clap_pulse(t - 0.03);
        let up = window(t, 0.3, 1.0, CLAP_OUT, CLAP_OUT + 0.7);
        let mut o = idle(t, 0.4);
        o.spine[1].y += 0.02 * p;
        o.spine[2].y += 0.025 * p - 0.02 * up;
        o.neck.y += 0.03 * clap_pulse(t - 0.08);
        o.head.y += 0.05 * up * (1.0 - 0.4 * smooth((t - 1.2) / 1.2));
        o.head.x += 0.04 * up * (0.8 * t).sin();
        o.pelvis.y -= 0.004 * p;
        for s in 0..2 {
            let r = (0.03 * up + 0.015 * p) * if s == 0 { 1.0 } else { -1.0 };
            o.clav[s] += Vec3::new(0.06 * up * if s == 0 { -1.0 } else { 1.0 }, 0.0, r);
        }
        o
    });
    let arm = |s: usize| -> ArmFn {
        let rel = relaxed(body, s);
        Box::new(move |t: f32, body: &Body, pose: &super::Pose| {
            let skin = pose.skin(body);
            let rest = body.key_goal(pose, &skin, &rel);
            // Right hand leads a little and travels a bit more.
            let lead = if s == 0 { 0.0 } else { 0.06 };
            let w = window(
                t,
                0.25 + lead,
                CLAP_IN,
                CLAP_OUT - lead,
                CLAP_OUT + 0.75 - lead,
            );
            let sep = clap_separation(t);
            let p = clap_pulse(t);
            let share = if s == 0 { 0.45 } else { 0.55 };
            let drift = smooth((t - 1.0) / 1.6);
            let centre = Vec3::new(
                -0.01,
                1.165 + 0.025 * drift - 0.025 * p,
                0.33 + 0.015 * p - 0.02 * drift,
            );
            let palm = centre + side(Vec3::X, s) * sep * share;
            let fingers = side(Vec3::new(0.07 + 0.9 * sep, 0.62, 0.78), s)
                + Vec3::new(0.0, -0.1 * s as f32, 0.08 * s as f32);
            let normal = side(-Vec3::X, s);
            let pole = side(Vec3::new(0.7, -0.6, -0.35), s);
            let k = chest_key(body, palm, fingers, normal, pole);
            let mut g = body.key_goal(pose, &skin, &k);
            // On the way up and down the hands swing out in front of the hips.
            let arc = (w * std::f32::consts::PI).sin();
            g.palm += pose.grot[body.spine[2]] * Vec3::new(0.0, -0.02, 0.09) * arc;
            blend(&rest, &g, smooth(w))
        })
    };
    let fingers = Box::new(|t: f32| {
        let w = window(t, 0.3, 0.9, CLAP_OUT, CLAP_OUT + 0.6);
        // Flat hands, the thumb in the palm's plane.
        let flat = Fingers {
            curl: -0.18,
            tip: 0.0,
            thumb: -0.45,
            spread: 0.0,
        };
        [
            mix_fingers(RELAXED_FINGERS, flat, w),
            mix_fingers(RELAXED_FINGERS, flat, w * 0.95),
        ]
    });
    let contacts = CLAPS
        .iter()
        .map(|&f| ContactSpan {
            frames: [f, f + 1],
            a: "left_hand".into(),
            b: "right_hand".into(),
        })
        .collect();
    Spec {
        name: "clap",
        frames,
        torso,
        legs: planted_legs(),
        arms: [arm(0), arm(1)],
        fingers,
        contacts,
        coupled: false,
    }
}

// ---------------------------------------------------------------------------------------------
// hands on hips

fn hips(body: &Body) -> Spec {
    let frames = 136;
    let pelvis = body.part("pelvis");
    let arms = [0usize, 1].map(|s| {
        let (v, p, n) = body.surface_point(&pelvis, side(Vec3::X, s), |q| {
            (q.y - 0.975).abs() < 0.02 && q.z > -0.03 && q.z < 0.06
        });
        let k = touch(
            v,
            p,
            n,
            Vec3::new(0.0, -0.5, 1.0),
            side(Vec3::new(1.0, -0.1, -0.35), s),
            Anchor::Joint(body.pelvis),
        );
        let rel = relaxed(body, s);
        let (t_on, t_off) = if s == 0 { (1.2, 3.35) } else { (1.33, 3.25) };
        let off = |d: f32, up: f32| moved(k, n * d + Vec3::Y * up);
        keyed(vec![
            hold(0.0, rel),
            hold(0.3 + (t_on - 1.2), rel),
            pass(
                0.55 + (t_on - 1.2),
                moved(rel, side(Vec3::new(0.01, 0.01, -0.025), s)),
            ),
            pass(t_on - 0.3, off(0.07, 0.05)),
            pass(t_on - 0.1, off(0.012, 0.006)),
            hold(t_on, k),
            hold(t_off, k),
            pass(t_off + 0.3, off(0.06, 0.03)),
            hold(t_off + 0.85, rel),
            hold(4.5, rel),
        ])
    });
    let contacts = vec![
        span(1.2, 3.35, "left_hand", "pelvis"),
        span(1.33, 3.25, "right_hand", "pelvis"),
    ];
    let torso = Box::new(|t: f32| {
        let on = window(t, 0.6, 1.4, 3.2, 4.0);
        // Weight onto the left leg, then onto the right, while the hands are on the hips.
        let shift: [Key<f32>; 6] = [
            hold(0.0, 0.0),
            hold(1.5, 0.0),
            hold(2.2, 1.0),
            pass(2.6, 0.2),
            hold(3.0, -0.7),
            hold(3.8, 0.0),
        ];
        let w = eval(&shift, t);
        let mut o = idle(t, 1.1);
        o.pelvis.x += 0.025 * w;
        o.pelvis.y -= 0.006 * w.abs();
        o.pelvis_rot.z += 0.035 * w;
        o.spine[1].z -= 0.02 * w;
        o.spine[2].z -= 0.022 * w;
        o.spine[2].y -= 0.03 * on;
        o.head.x += 0.12
            * eval(
                &[
                    hold(1.6, 0.0),
                    hold(2.3, 0.8),
                    hold(2.9, -0.5),
                    hold(3.6, 0.0),
                ],
                t,
            );
        o.head.z += 0.05 * w;
        o.head.y -= 0.03 * on;
        for s in 0..2 {
            o.clav[s].x += 0.05 * on * if s == 0 { 1.0 } else { -1.0 };
        }
        o
    });
    let fingers = Box::new(|t: f32| {
        let hold_f = Fingers {
            curl: 0.05,
            tip: 0.08,
            thumb: -0.3,
            spread: 0.04,
        };
        [
            mix_fingers(RELAXED_FINGERS, hold_f, window(t, 0.8, 1.25, 3.35, 3.9)),
            mix_fingers(RELAXED_FINGERS, hold_f, window(t, 0.9, 1.35, 3.25, 3.8)),
        ]
    });
    Spec {
        name: "hips",
        frames,
        torso,
        legs: planted_legs(),
        arms,
        fingers,
        contacts,
        coupled: false,
    }
}

// ---------------------------------------------------------------------------------------------
// arms crossed

fn cross(body: &Body) -> Spec {
    let frames = 151;
    let arms = [0usize, 1].map(|s| {
        // This hand holds the other upper arm: front and a little outside, part way down.
        let o = 1 - s;
        let name = if o == 0 {
            "left_upper_arm"
        } else {
            "right_upper_arm"
        };
        let part = body.part(name);
        let sh = body.rest(body.upper[o]);
        let el = body.rest(body.fore[o]);
        let u = (el - sh).normalize();
        let out = ik::perpendicular(u, side(Vec3::X, o));
        let at = if s == 0 { 0.5 } else { 0.8 };
        let dir = (out * 0.25 + Vec3::Z).normalize();
        let (v, p, n) = body.surface_point(&part, dir, |q| {
            let l = (q - sh).dot(u) / el.distance(sh);
            (l - at).abs() < 0.06
        });
        let k = touch(
            v,
            p,
            n,
            side(Vec3::new(-1.0, 0.1 - 0.25 * s as f32, -0.1), s),
            side(Vec3::new(0.35, -0.5 - 0.3 * s as f32, 1.0), s),
            Anchor::Vertex(v),
        );
        let rel = relaxed(body, s);
        let lead = if s == 0 { 0.0 } else { 0.12 };
        let front = chest_key(
            body,
            side(Vec3::new(0.02, 1.08 - 0.04 * s as f32, 0.33), s),
            side(Vec3::new(-0.8, 0.1, 0.2), s),
            side(Vec3::new(0.0, 0.2, -1.0), s),
            side(Vec3::new(0.6, -0.6, 0.3), s),
        );
        keyed(vec![
            hold(0.0, rel),
            hold(0.4 + lead, rel),
            pass(0.95 + lead, front),
            pass(1.22 + lead, moved(k, n * 0.02)),
            hold(1.4 + lead, k),
            hold(3.9 - lead * 0.5, k),
            pass(4.25 - lead * 0.5, front),
            hold(4.75 - lead * 0.5, rel),
            hold(5.0, rel),
        ])
    });
    let contacts = vec![
        span(1.4, 3.9, "left_hand", "right_upper_arm"),
        span(1.52, 3.84, "right_hand", "left_upper_arm"),
    ];
    let torso = Box::new(|t: f32| {
        let on = window(t, 0.6, 1.5, 3.8, 4.6);
        let mut o = idle(t, 2.3);
        // A settling sigh when the arms close, and a slow weight shift.
        let sigh = window(t, 1.5, 2.0, 2.1, 2.9);
        o.spine[2].y += 0.025 * on - 0.02 * sigh;
        o.spine[1].y += 0.01 * on;
        o.pelvis.x += 0.02 * (smooth((t - 1.8) / 1.2) - smooth((t - 3.6) / 1.0));
        o.pelvis_rot.z += 0.03 * (smooth((t - 1.8) / 1.2) - smooth((t - 3.6) / 1.0));
        o.head.x += 0.1
            * eval(
                &[
                    hold(1.8, 0.0),
                    hold(2.6, -0.7),
                    hold(3.3, 0.4),
                    hold(4.0, 0.0),
                ],
                t,
            );
        o.head.y += 0.04 * on + 0.05 * sigh;
        for s in 0..2 {
            o.clav[s].x += 0.14 * on * if s == 0 { -1.0 } else { 1.0 };
        }
        o
    });
    let fingers = Box::new(|t: f32| {
        let grip = Fingers {
            curl: 0.4,
            tip: 0.25,
            thumb: 0.0,
            spread: 0.0,
        };
        [
            mix_fingers(RELAXED_FINGERS, grip, window(t, 0.9, 1.4, 3.9, 4.3)),
            mix_fingers(RELAXED_FINGERS, grip, window(t, 1.0, 1.52, 3.84, 4.2)),
        ]
    });
    Spec {
        name: "cross",
        frames,
        torso,
        legs: planted_legs(),
        arms,
        fingers,
        contacts,
        coupled: true,
    }
}

// ---------------------------------------------------------------------------------------------
// hand on the head

fn head(body: &Body) -> Spec {
    let frames = 136;
    let headp = body.part("head");
    let (v, p, n) = body.surface_point(&headp, Vec3::new(-0.15, 0.6, -0.78).normalize(), |_| true);
    let k = touch(
        v,
        p,
        n,
        Vec3::new(1.0, 0.45, 0.1),
        Vec3::new(-1.0, 0.25, 0.25),
        Anchor::Joint(body.head),
    );
    let (t_on, t_off) = (1.3, 3.3);
    let rel_r = relaxed(body, 1);
    let up = chest_key(
        body,
        Vec3::new(-0.3, 1.62, 0.02),
        Vec3::new(0.5, 0.8, 0.0),
        Vec3::new(0.3, -0.2, -0.9),
        Vec3::new(-1.0, 0.1, 0.2),
    );
    let right = keyed(vec![
        hold(0.0, rel_r),
        hold(0.3, rel_r),
        pass(0.5, moved(rel_r, Vec3::new(-0.01, 0.02, -0.03))),
        pass(0.95, up),
        pass(t_on - 0.12, moved(k, n * 0.015)),
        hold(t_on, k),
        hold(t_off, k),
        pass(t_off + 0.3, moved(up, Vec3::new(0.0, -0.05, 0.0))),
        hold(t_off + 0.9, rel_r),
        hold(4.5, rel_r),
    ]);
    let rel_l = relaxed(body, 0);
    let left = keyed(vec![
        hold(0.0, rel_l),
        hold(0.8, rel_l),
        hold(1.6, moved(rel_l, Vec3::new(0.01, 0.02, 0.02))),
        hold(3.4, moved(rel_l, Vec3::new(0.01, 0.02, 0.02))),
        hold(4.2, rel_l),
        hold(4.5, rel_l),
    ]);
    let contacts = vec![span(t_on, t_off, "right_hand", "head")];
    let torso = Box::new(move |t: f32| {
        let on = window(t, 0.6, t_on + 0.1, t_off - 0.1, t_off + 0.7);
        let mut o = idle(t, 0.7);
        // Head down and towards the hand, a slow "oh no" shake while it is there.
        let shake =
            0.07 * ((t - t_on) * 3.2).sin() * window(t, t_on, t_on + 0.4, t_off - 0.5, t_off);
        o.head.y += 0.16 * on;
        o.head.z += 0.06 * on;
        o.head.x += shake;
        o.neck.y += 0.08 * on;
        o.spine[2].z -= 0.03 * on;
        o.spine[1].z -= 0.02 * on;
        o.spine[2].y += 0.03 * on;
        o.pelvis.x += 0.015 * on;
        o.pelvis_rot.z += 0.02 * on;
        o.clav[1] += Vec3::new(0.1 * on, 0.0, -0.14 * on);
        o
    });
    let fingers = Box::new(move |t: f32| {
        let cup = Fingers {
            curl: 0.1,
            tip: 0.1,
            thumb: -0.25,
            spread: 0.05,
        };
        [
            RELAXED_FINGERS,
            mix_fingers(
                RELAXED_FINGERS,
                cup,
                window(t, 0.9, t_on, t_off, t_off + 0.5),
            ),
        ]
    });
    Spec {
        name: "head",
        frames,
        torso,
        legs: planted_legs(),
        arms: [left, right],
        fingers,
        contacts,
        coupled: false,
    }
}

// ---------------------------------------------------------------------------------------------
// squat with the hands on the knees

fn squat(body: &Body) -> Spec {
    let frames = 151;
    let (t_on, t_off) = (1.75, 2.95);
    let arms = [0usize, 1].map(|s| {
        let name = if s == 0 { "left_knee" } else { "right_knee" };
        let part = body.part(name);
        let knee = body.rest(body.calf[s]);
        let (v, p, n) =
            body.surface_point(&part, Vec3::Z, |q| (q.y - (knee.y + 0.05)).abs() < 0.02);
        let k = touch(
            v,
            p,
            n,
            side(Vec3::new(-0.3, -1.0, 0.0), s),
            side(Vec3::new(1.0, 0.1, -0.4), s),
            Anchor::Vertex(v),
        );
        let rel = relaxed(body, s);
        let d = if s == 0 { 0.0 } else { 0.07 };
        keyed(vec![
            hold(0.0, rel),
            hold(0.45 + d, rel),
            pass(1.2 + d, moved(k, n * 0.09 + Vec3::Y * 0.05)),
            pass(t_on - 0.12 + d * 0.5, moved(k, n * 0.012)),
            hold(t_on + d * 0.5, k),
            hold(t_off, k),
            pass(t_off + 0.45, moved(k, n * 0.08 + Vec3::Y * 0.08)),
            hold(4.25 + d, rel),
            hold(5.0, rel),
        ])
    });
    let contacts = vec![
        span(t_on, t_off, "left_hand", "left_knee"),
        span(t_on + 0.035, t_off, "right_hand", "right_knee"),
    ];
    // Down with a small overshoot at the bottom, up with a small rise past standing.
    let depth: Vec<Key<Vec3>> = vec![
        hold(0.0, Vec3::new(0.0, 0.0, 0.0)),
        hold(0.4, Vec3::new(0.0, 0.0, 0.0)),
        pass(0.6, Vec3::new(0.0, 0.006, 0.004)),
        pass(1.2, Vec3::new(0.0, -0.27, -0.1)),
        pass(1.6, Vec3::new(0.004, -0.395, -0.148)),
        hold(1.85, Vec3::new(0.006, -0.385, -0.142)),
        hold(t_off, Vec3::new(-0.004, -0.383, -0.14)),
        pass(3.6, Vec3::new(0.0, -0.2, -0.07)),
        pass(4.1, Vec3::new(0.0, 0.008, 0.006)),
        hold(4.55, Vec3::new(0.0, 0.0, 0.0)),
        hold(5.0, Vec3::new(0.0, 0.0, 0.0)),
    ];
    let lean: Vec<Key<f32>> = vec![
        hold(0.0, 0.0),
        hold(0.45, 0.0),
        pass(1.25, 0.75),
        pass(1.65, 1.04),
        hold(1.9, 1.0),
        hold(t_off, 0.98),
        pass(3.55, 0.6),
        pass(4.15, -0.03),
        hold(4.6, 0.0),
        hold(5.0, 0.0),
    ];
    let torso = Box::new(move |t: f32| {
        let mut o = idle(t, 1.9);
        let d = eval(&depth, t);
        let l = eval(&lean, t);
        o.pelvis += d;
        o.pelvis_rot.y += 0.42 * l;
        o.spine[0].y += 0.1 * l;
        o.spine[1].y += 0.1 * l;
        o.spine[2].y += 0.06 * l;
        o.neck.y -= 0.2 * l;
        o.head.y -= 0.22 * l;
        // A breath out at the bottom.
        o.spine[2].y += 0.02 * window(t, 2.0, 2.4, 2.5, 2.9);
        o
    });
    let fingers = Box::new(move |t: f32| {
        let cup = Fingers {
            curl: 0.2,
            tip: 0.15,
            thumb: -0.1,
            spread: 0.04,
        };
        [
            mix_fingers(
                RELAXED_FINGERS,
                cup,
                window(t, 1.2, t_on, t_off, t_off + 0.5),
            ),
            mix_fingers(
                RELAXED_FINGERS,
                cup,
                window(t, 1.3, t_on + 0.03, t_off, t_off + 0.5),
            ),
        ]
    });
    Spec {
        name: "squat",
        frames,
        torso,
        legs: planted_legs(),
        arms,
        fingers,
        contacts,
        coupled: false,
    }
}

// ---------------------------------------------------------------------------------------------
// walk

/// Seconds per stride (two steps).
const STRIDE: f32 = 1.06;
/// Stride length (metres).
const STRIDE_LEN: f32 = 1.0;
const STANCE: f32 = 0.61;
/// Half the distance between the feet across.
const FOOT_X: f32 = 0.12;

fn speed() -> f32 {
    STRIDE_LEN / STRIDE
}

fn phase(t: f32, s: usize) -> (f32, f32) {
    let x = t / STRIDE + if s == 0 { 0.0 } else { 0.5 } + 0.15;
    (x.fract(), x.floor())
}

/// The rest points of the legs the walk needs.
#[derive(Clone, Copy)]
struct LegRig {
    ankle: [Vec3; 2],
    ball: [Vec3; 2],
    hip: [Vec3; 2],
    pelvis: Vec3,
    length: f32,
}

impl LegRig {
    fn new(body: &Body) -> LegRig {
        let r = |j: usize| body.rest(j);
        LegRig {
            ankle: [0, 1].map(|s| r(body.foot[s])),
            ball: [0, 1].map(|s| r(body.ball[s])),
            hip: [0, 1].map(|s| r(body.thigh[s])),
            pelvis: r(body.pelvis),
            length: (0..2)
                .map(|s| {
                    r(body.thigh[s]).distance(r(body.calf[s]))
                        + r(body.calf[s]).distance(r(body.foot[s]))
                })
                .fold(f32::INFINITY, f32::min),
        }
    }
}

/// Polynomial smooth minimum (blends over `k`).
fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// The foot of side `s` at `t`: ankle position, pitch (radians; positive = heel up) and toe
/// bend.
fn foot_track(rig: &LegRig, s: usize, t: f32) -> (Vec3, f32, f32) {
    let a0 = rig.ankle[s];
    let b0 = rig.ball[s];
    let heel0 = Vec3::new(a0.x, 0.0, a0.z - 0.06);
    let ball0 = Vec3::new(b0.x, 0.0, b0.z);
    let x = side(Vec3::new(FOOT_X, 0.0, 0.0), s).x;
    let (ph, cycle) = phase(t, s);
    // Where the foot is planted in the stance of cycle `c` (its ankle under the hip at
    // mid-stance).
    let plant = |c: f32| {
        let t_mid = (c - if s == 0 { 0.0 } else { 0.5 } - 0.15 + STANCE * 0.5) * STRIDE;
        speed() * t_mid
    };
    let rot =
        |p: f32, pivot: Vec3, target: Vec3| pivot + Quat::from_rotation_x(p) * (target - pivot);
    let stance = |c: f32, ph: f32| -> (Vec3, f32, f32) {
        let z = plant(c);
        let off = Vec3::new(x - a0.x, 0.0, z);
        if ph < 0.12 {
            let p = -0.26 * (1.0 - smooth(ph / 0.12));
            (rot(p, heel0, a0) + off, p, 0.0)
        } else if ph < 0.38 {
            (a0 + off, 0.0, 0.0)
        } else {
            let u = (ph - 0.38) / (STANCE - 0.38);
            let p = 0.62 * u * u * (1.5 - 0.5 * u);
            (rot(p, ball0, a0) + off, p, p * 0.85)
        }
    };
    if ph < STANCE {
        return stance(cycle, ph);
    }
    let u = (ph - STANCE) / (1.0 - STANCE);
    let (from, p0, _) = stance(cycle, STANCE - 1e-4);
    let (to, p1, _) = stance(cycle + 1.0, 0.0);
    let e = smooth(u.powf(0.9));
    let mut pos = from.lerp(to, e);
    pos.y += 0.075 * (std::f32::consts::PI * u.powf(0.75)).sin();
    let pitch = eval(&[hold(0.0, p0), pass(0.45, 0.05), hold(1.0, p1)], u);
    let toe = 0.55 * (1.0 - smooth(u / 0.5));
    (pos, pitch, toe)
}

fn walk(body: &Body) -> Spec {
    let frames = 96;
    let rig = LegRig::new(body);
    let torso = Box::new(move |t: f32| {
        let (pl, _) = phase(t, 0);
        let c = |k: f32, o: f32| (std::f32::consts::TAU * (k * pl - o)).cos();
        let mut o = idle(t, 0.2);
        let yaw = -0.07 * c(1.0, 0.0);
        let mut pelvis = Vec3::new(
            0.016 * c(1.0, 0.3),
            -0.022 + 0.01 * c(2.0, 0.3 * 2.0),
            speed() * t,
        );
        // No higher than both legs reach with the knees a little bent.
        for s in 0..2 {
            let (ankle, _, _) = foot_track(&rig, s, t);
            let hip = rig.pelvis + pelvis + Quat::from_rotation_y(yaw) * (rig.hip[s] - rig.pelvis);
            let flat = Vec3::new(hip.x - ankle.x, 0.0, hip.z - ankle.z).length();
            let reach = ((rig.length * 0.985).powi(2) - flat * flat).max(0.0).sqrt();
            pelvis.y = smin(pelvis.y, ankle.y + reach - rig.hip[s].y, 0.03);
        }
        o.pelvis = pelvis;
        o.pelvis_rot = Vec3::new(yaw, 0.06, 0.035 * c(1.0, 0.12));
        for k in 0..3 {
            o.spine[k] += Vec3::new(0.045 * c(1.0, 0.02), 0.0, -0.012 * c(1.0, 0.12));
        }
        o.neck += Vec3::new(-0.02 * c(1.0, 0.05), -0.012 * c(2.0, 0.7), 0.0);
        o.head += Vec3::new(
            -0.02 * c(1.0, 0.05),
            -0.02 * c(2.0, 0.75),
            0.004 * c(1.0, 0.1),
        );
        o
    });
    let legs = Box::new(move |t: f32, _body: &Body, _pose: &super::Pose| {
        [0usize, 1].map(|s| {
            let (ankle, pitch, toe) = foot_track(&rig, s, t);
            LegGoal {
                ankle,
                foot: Quat::from_rotation_x(pitch),
                pole: side(Vec3::new(0.05, 0.0, 1.0), s).normalize(),
                toe,
            }
        })
    });
    let arm = |s: usize| -> ArmFn {
        Box::new(move |t: f32, body: &Body, pose: &super::Pose| {
            // Opposite to the legs, lagging a little; the left swings a touch more.
            let (pl, _) = phase(t, 0);
            let amp = if s == 0 { 0.3 } else { 0.26 };
            let sw = (std::f32::consts::TAU * (pl - 0.5 * (1 - s) as f32 - 0.07)).cos();
            let a = amp * sw;
            let fwd = a.max(0.0) / amp;
            let sh = body.rest(body.upper[s]);
            let hang = Quat::from_rotation_x(-a)
                * Vec3::new(
                    side(Vec3::X, s).x * 0.068,
                    -0.5 + 0.05 * fwd,
                    0.03 + 0.02 * fwd,
                );
            let palm = sh + hang;
            let fingers = Quat::from_rotation_x(-1.3 * a - 0.1 * fwd) * Vec3::new(0.0, -1.0, 0.1);
            let normal = side(Vec3::new(-1.0, 0.0, -0.25), s);
            let k = chest_key(
                body,
                palm,
                fingers,
                normal,
                side(Vec3::new(0.3, -0.1, -1.0), s),
            );
            let skin = pose.skin(body);
            body.key_goal(pose, &skin, &k)
        })
    };
    let fingers = Box::new(|t: f32| {
        let f = |s: f32| Fingers {
            curl: 0.3 + 0.04 * (t * 2.0 + s).sin(),
            tip: 0.22,
            thumb: 0.22,
            spread: 0.02,
        };
        [f(0.0), f(1.7)]
    });
    Spec {
        name: "walk",
        frames,
        torso,
        legs,
        arms: [arm(0), arm(1)],
        fingers,
        contacts: Vec::new(),
        coupled: false,
    }
}

/// The names of the built-in motions, in the order [`all`] builds them.
pub const NAMES: [&str; 6] = ["clap", "hips", "cross", "head", "squat", "walk"];

/// The spec of built-in motion `name`.
pub fn spec(body: &Body, name: &str) -> Option<Spec> {
    Some(match name {
        "clap" => clap(body),
        "hips" => hips(body),
        "cross" => cross(body),
        "head" => head(body),
        "squat" => squat(body),
        "walk" => walk(body),
        _ => return None,
    })
}
