//! Do no harm: the solved motion is never worse than the skeletal copy, on any of the clip's
//! measures, beyond a stated tolerance ([`DoNoHarm`]); frame by frame, harmed frames are
//! blended back towards the copy.
//!
//! After a solve, every frame of the result is measured against the same frame of the copy:
//! penetration (% of tested arm vertices), contact error, pose change, the lowest foot point,
//! the horizontal speed of the feet the source plants, and the joints' acceleration (the mean
//! over a window of `window_s` seconds). Where a frame is worse beyond its tolerance, the
//! solve's change there is scaled down, `x_f ← w_f x_f` (`x = 0` is the copy, so this is a blend
//! towards it), with smooth ramps of `ramp_s` seconds either side so that the blend itself adds
//! no jerk. The frames whose weight changed are measured again, and a harmed frame's weight is
//! halved each round until the frame holds; after a few halvings it is the copy itself.
//!
//! A single frame's measures are noisy, so frames are first held to 4× the tolerances (of
//! penetration, contact, skating and floor), and the clip's own measures (the means the report
//! gives) to the tolerances themselves. At the loose tolerances (4×, 2×) a frame that is
//! clearly better than the copy on penetration or contact keeps its losses on those noisy
//! measures (a frame that closed a contact is not taken back for a point of penetration);
//! only pose change and jitter, which are bounds, still take it back; while the clip misses, the frames' tolerances are
//! tightened to 2×, 1× and 0×. If the clip still misses then, the whole clip falls back to the
//! copy, and the report says why. What is guaranteed is the clip's measures within the
//! tolerances ([`clip_miss`] is the same test the benchmark's per-case targets use); a single
//! frame is held only as tightly as the clip needed (a ramp frame left between two rounds is
//! judged with the clip).

use super::problem::{apply_rig_solution, Prepared, Seen};
use super::report::{contact_pairs, contact_sums_per_frame, SourceSide};
use super::scene::Scene;
use crate::perception::measures::contact::arm_radius;
use crate::perception::measures::ground::{lowest_foot_cm, planted_foot_speeds, PlantRule};
use crate::perception::measures::penetration::ArmParts;
use crate::perception::measures::planted_feet;
use crate::perception::measures::pose::{acceleration_per_frame, pose_change_per_frame_deg};
use crate::perception::sensors::{PosedSensors, SensorSet};
use crate::retarget::kinematics::Rig;
use crate::rig::Clip;
use serde::{Deserialize, Serialize};

/// How much worse than the copy a result may be, per frame and per clip, before the solve's
/// change there is taken back. The same numbers are the benchmark's per-case targets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DoNoHarm {
    /// Off: the solve's result is kept as it is.
    pub enabled: bool,
    /// Penetration may exceed the copy's by this many percentage points.
    pub penetration_points: f32,
    /// The clip's contact error may exceed the copy's by this much (squared arm radii). A
    /// frame's may exceed it by [`CONTACT_FRAME_NOISE`] more (times the loosening): a single
    /// frame counts few pairs.
    pub contact: f32,
    /// Pose change from the copy at most this (degrees, mean over mapped joints).
    pub pose_deg: f32,
    /// Joint acceleration at most this times the copy's (over a window, and over the clip).
    pub jitter_ratio: f32,
    /// Planted feet may slide this much faster than the copy's (cm/s).
    pub skating_cm_s: f32,
    /// The lowest foot point may float above or sink below the copy's by this much (cm).
    pub floor_cm: f32,
    /// The window (s) over which acceleration and planted feet's speed are compared frame by
    /// frame.
    pub window_s: f32,
    /// The length (s) of the ramp from a blended frame back to the solve.
    pub ramp_s: f32,
    /// Before the check, the solve's change is low-passed over time with a Gaussian of this
    /// standard deviation (s; 0: not at all): the optimiser's frame-to-frame noise is jitter
    /// that no term asked for. Where the joints still accelerate more than the jitter bound
    /// allows, the deviation is raised step by step (×1.5) up to `smooth_max_s`.
    pub smooth_s: f32,
    pub smooth_max_s: f32,
}

impl Default for DoNoHarm {
    fn default() -> Self {
        DoNoHarm {
            enabled: true,
            penetration_points: 0.2,
            contact: 0.0,
            pose_deg: 10.0,
            jitter_ratio: 1.5,
            skating_cm_s: 1.0,
            floor_cm: 1.0,
            window_s: 0.25,
            ramp_s: 0.25,
            smooth_s: 0.04,
            smooth_max_s: 0.15,
        }
    }
}

/// A reason a frame was blended towards the copy (bits of [`FrameHarm`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Harm {
    Penetration,
    Contact,
    PoseChange,
    Jitter,
    FootSkating,
    Floor,
}

impl Harm {
    pub const ALL: [Harm; 6] = [
        Harm::Penetration,
        Harm::Contact,
        Harm::PoseChange,
        Harm::Jitter,
        Harm::FootSkating,
        Harm::Floor,
    ];

    fn bit(self) -> u8 {
        1 << self as u8
    }

    /// As reports and the editor say it.
    pub fn describe(self) -> &'static str {
        match self {
            Harm::Penetration => "penetration rose over the copy's",
            Harm::Contact => "contact error rose over the copy's",
            Harm::PoseChange => "pose change over the bound",
            Harm::Jitter => "jitter over the bound",
            Harm::FootSkating => "planted feet slid",
            Harm::Floor => "feet floated or sank",
        }
    }
}

/// A set of [`Harm`]s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameHarm(u8);

impl FrameHarm {
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    pub fn contains(self, h: Harm) -> bool {
        self.0 & h.bit() != 0
    }
    fn insert(&mut self, h: Harm) {
        self.0 |= h.bit();
    }
    /// Only the bounds (pose change, jitter), which no gain elsewhere pays for.
    fn only_bounds(self) -> FrameHarm {
        FrameHarm(self.0 & (Harm::PoseChange.bit() | Harm::Jitter.bit()))
    }

    pub fn iter(self) -> impl Iterator<Item = Harm> {
        Harm::ALL.into_iter().filter(move |h| self.contains(*h))
    }
}

/// A run of frames whose solve was blended towards the copy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BlendedRange {
    /// First frame and one past the last.
    pub start: usize,
    pub end: usize,
    /// The smallest weight of the solve's change in the run (0: the copy itself).
    pub min_weight: f32,
    /// What was worse than the copy there, before the blend.
    pub why: Vec<Harm>,
}

/// What the check after the solve did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HarmReport {
    /// False when the check was off (`DoNoHarm::enabled`): nothing was compared.
    pub checked: bool,
    /// The frame runs blended towards the copy.
    pub blended: Vec<BlendedRange>,
    /// How many frames have a weight under 1.
    pub blended_frames: usize,
    /// Rounds of measuring and blending.
    pub rounds: usize,
    /// The smoothing the solve's change got over time (Gaussian standard deviation, s).
    pub smooth_s: f32,
    /// Set when the whole clip fell back to the copy: which clip measure still missed.
    pub whole_clip: Option<String>,
    /// Per frame, the weight of the solve's change (1: as solved, 0: the copy).
    pub weight: Vec<f32>,
    /// How long the check took (s).
    pub seconds: f64,
}

impl HarmReport {
    /// One line for the CLI, the report's notes and the editor.
    pub fn summary(&self, frames: usize) -> Option<String> {
        if !self.checked {
            return Some("not checked against the copy (do_no_harm is off)".into());
        }
        if let Some(why) = &self.whole_clip {
            return Some(format!("the whole clip fell back to the copy: {why}"));
        }
        if self.blended.is_empty() {
            return None;
        }
        let mut why: Vec<Harm> = Vec::new();
        for r in &self.blended {
            for h in &r.why {
                if !why.contains(h) {
                    why.push(*h);
                }
            }
        }
        let ranges: Vec<String> = self
            .blended
            .iter()
            .take(6)
            .map(|r| format!("{}–{}", r.start, r.end - 1))
            .collect();
        let more = if self.blended.len() > 6 { ", …" } else { "" };
        Some(format!(
            "{} of {frames} frames blended towards the copy (frames {}{more}): {}",
            self.blended_frames,
            ranges.join(", "),
            why.iter()
                .map(|h| h.describe())
                .collect::<Vec<_>>()
                .join("; ")
        ))
    }
}

/// The per-frame measures the check compares.
#[derive(Clone, Debug)]
struct Signals {
    penetration_pct: Vec<f32>,
    /// Per frame, the contact error's sum and count (a clip's error is Σ sum / Σ count).
    contact: Vec<(f64, usize)>,
    pose_deg: Vec<f32>,
    lowest_cm: Vec<f32>,
    foot_speed: Vec<[Option<f32>; 2]>,
    acceleration: Vec<f32>,
}

impl Signals {
    fn contact_at(&self, f: usize) -> f32 {
        let (s, n) = self.contact[f];
        if n == 0 {
            0.0
        } else {
            (s / n as f64) as f32
        }
    }
}

/// What the check measures a solve with: the target's solver rig (how variables pose the
/// copy), the sensors and pairs, and the source's sensors posed over the whole clip where
/// they are at hand (else posed a chunk of frames at a time, for a long take).
#[derive(Clone, Copy)]
pub struct CheckInput<'a> {
    pub rig: &'a Rig,
    pub seen: Seen<'a>,
    pub source_posed: Option<&'a PosedSensors>,
    /// Read between the check's rounds: once set, the check stops and answers the solve
    /// unchecked (`checked: false`, every weight 1).
    pub cancel: Option<&'a std::sync::atomic::AtomicBool>,
}

impl<'a> CheckInput<'a> {
    /// What a whole-clip problem holds.
    pub fn of(prepared: &'a Prepared) -> CheckInput<'a> {
        CheckInput {
            rig: &prepared.problem.rig,
            seen: prepared.seen(),
            source_posed: Some(&prepared.source_posed),
            cancel: None,
        }
    }
}

/// What measuring needs, built once per check.
struct Measurer<'a> {
    scene: &'a Scene,
    rig: &'a Rig,
    src: SourceSide<'a>,
    target_sensors: &'a SensorSet,
    parts: &'a ArmParts,
    hand_pairs: Vec<(u32, u32)>,
    target_radius: f32,
}

impl Measurer<'_> {
    /// `x` applied to the copy.
    fn apply(&self, x: &[f64]) -> Clip {
        apply_rig_solution(self.rig, &self.scene.copy, x)
    }

    /// The signals of `clip`; with `previous`, penetration is measured again only on the
    /// frames marked changed (the costly measure), the rest taken from it.
    fn signals(&self, clip: &Clip, previous: Option<(&Signals, &[bool])>) -> Signals {
        let scene = self.scene;
        let (target, map) = (&scene.target, &scene.target_map);
        let frames = clip.frame_count();
        let penetration_pct = match previous {
            Some((prev, changed)) => {
                let redo: Vec<usize> = (0..frames).filter(|&f| changed[f]).collect();
                let fresh = self.parts.frames_pct(target, clip, &redo);
                let mut pen = prev.penetration_pct.clone();
                for (&f, v) in redo.iter().zip(fresh) {
                    pen[f] = v;
                }
                pen
            }
            None => self.parts.clip(target, clip).per_frame_pct,
        };
        let (contact, _) = contact_sums_per_frame(
            &self.src,
            target,
            self.target_sensors,
            clip,
            &self.hand_pairs,
            self.target_radius,
        );
        Signals {
            penetration_pct,
            contact,
            pose_deg: pose_change_per_frame_deg(&target.skeleton, map, &scene.copy, clip),
            lowest_cm: lowest_foot_cm(target, map, clip),
            foot_speed: planted_foot_speeds(target, map, clip, &self.src.planted),
            acceleration: acceleration_per_frame(&target.skeleton, map, clip),
        }
    }
}

/// Mean of `v` over the frames within `half` of `f`, the clip's first and last frame left out
/// (their acceleration is not defined).
fn window_mean(v: &[f32], f: usize, half: usize) -> f32 {
    let n = v.len();
    if n < 3 {
        return 0.0;
    }
    let a = f.saturating_sub(half).max(1);
    let b = (f + half).min(n - 2);
    if a > b {
        return 0.0;
    }
    v[a..=b].iter().sum::<f32>() / (b - a + 1) as f32
}

/// Whether frame `f` of `s` is clearly better than the copy's on penetration or contact: by
/// more than the (loosened) tolerance `tol` allows it to be worse.
fn frame_gains(s: &Signals, c: &Signals, f: usize, tol: &DoNoHarm) -> bool {
    let penetration = c.penetration_pct[f] - s.penetration_pct[f] > tol.penetration_points;
    let contact = f < s.contact.len() && c.contact_at(f) - s.contact_at(f) > tol.contact;
    penetration || contact
}

/// What is worse at frame `f` of `s` than of the copy `c`, beyond `tol`; `jitter_floor` (m/s²)
/// keeps the acceleration test from firing on a copy that stands still.
fn frame_harm(
    s: &Signals,
    c: &Signals,
    f: usize,
    tol: &DoNoHarm,
    half: usize,
    jitter_floor: f32,
) -> FrameHarm {
    let mut h = FrameHarm::default();
    if s.penetration_pct[f] > c.penetration_pct[f] + tol.penetration_points {
        h.insert(Harm::Penetration);
    }
    if f < s.contact.len() && s.contact_at(f) > c.contact_at(f) + tol.contact {
        h.insert(Harm::Contact);
    }
    if s.pose_deg.get(f).is_some_and(|&p| p > tol.pose_deg) {
        h.insert(Harm::PoseChange);
    }
    if let (Some(a), Some(b)) = (s.lowest_cm.get(f), c.lowest_cm.get(f)) {
        if (a - b).abs() > tol.floor_cm {
            h.insert(Harm::Floor);
        }
    }
    // Foot speed by central differences is noisy at high frame rates: compared as the mean
    // over the same window as acceleration, on the frames where the foot is planted.
    for k in 0..2 {
        if s.foot_speed.get(f).and_then(|v| v[k]).is_none() {
            continue;
        }
        let (a, b) = (
            f.saturating_sub(half),
            (f + half).min(s.foot_speed.len() - 1),
        );
        let (mut x, mut y, mut n) = (0.0f32, 0.0f32, 0usize);
        for g in a..=b {
            if let (Some(p), Some(q)) = (s.foot_speed[g][k], c.foot_speed.get(g).and_then(|v| v[k]))
            {
                x += p;
                y += q;
                n += 1;
            }
        }
        if n > 0 && x / n as f32 > y / n as f32 + tol.skating_cm_s {
            h.insert(Harm::FootSkating);
        }
    }
    let (js, jc) = (
        window_mean(&s.acceleration, f, half),
        window_mean(&c.acceleration, f, half),
    );
    if js > tol.jitter_ratio * jc + jitter_floor {
        h.insert(Harm::Jitter);
    }
    h
}

impl DoNoHarm {
    /// The clip-level tests, on the clip's measures (`ours` against the copy's): the check
    /// ends on them and the benchmark's per-case targets are them.
    pub fn penetration_over(&self, ours: f64, copy: f64) -> bool {
        !(ours <= copy + self.penetration_points as f64)
    }
    /// Contact error: within 5e-4 (under the reports' three decimals) is the same.
    pub fn contact_over(&self, ours: f64, copy: f64) -> bool {
        !(ours <= copy + self.contact as f64 + 5e-4)
    }
    pub fn pose_over(&self, ours: f64) -> bool {
        !(ours <= self.pose_deg as f64)
    }
    pub fn jitter_over(&self, ours: f64, copy: f64) -> bool {
        !(ours <= self.jitter_ratio as f64 * copy + 1e-6)
    }
    pub fn skating_over(&self, ours: f64, copy: f64) -> bool {
        !(ours <= copy + self.skating_cm_s as f64)
    }
    /// Floating or sinking (cm against the copy).
    pub fn floor_over(&self, cm: f64) -> bool {
        !(cm <= self.floor_cm as f64)
    }
}

/// The clip measures of `s` against the copy's `c`, as the report computes them: the first one
/// that misses beyond `tol`, described.
fn clip_miss(s: &Signals, c: &Signals, tol: &DoNoHarm) -> Option<String> {
    let mean = |v: &[f32]| {
        if v.is_empty() {
            0.0
        } else {
            v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64
        }
    };
    let inner = |v: &[f32]| {
        if v.len() < 3 {
            0.0
        } else {
            mean(&v[1..v.len() - 1])
        }
    };
    let contact = |v: &[(f64, usize)]| {
        let (sum, n) = v
            .iter()
            .fold((0.0, 0usize), |(a, m), (s, k)| (a + s, m + k));
        if n == 0 {
            0.0
        } else {
            sum / n as f64
        }
    };
    let skating = |v: &[[Option<f32>; 2]]| {
        let all: Vec<f32> = v.iter().flatten().flatten().copied().collect();
        (!all.is_empty()).then(|| mean(&all))
    };
    let (ps, pc) = (mean(&s.penetration_pct), mean(&c.penetration_pct));
    if tol.penetration_over(ps, pc) {
        return Some(format!(
            "penetration {ps:.2} % against the copy's {pc:.2} %"
        ));
    }
    let (cs, cc) = (contact(&s.contact), contact(&c.contact));
    if tol.contact_over(cs, cc) {
        return Some(format!("contact error {cs:.3} against the copy's {cc:.3}"));
    }
    let pose = mean(&s.pose_deg);
    if tol.pose_over(pose) {
        return Some(format!("pose change {pose:.1}° over {}°", tol.pose_deg));
    }
    let (js, jc) = (inner(&s.acceleration), inner(&c.acceleration));
    if tol.jitter_over(js, jc) {
        return Some(format!(
            "jitter {js:.2} m/s² against the copy's {jc:.2} (at most {}×)",
            tol.jitter_ratio
        ));
    }
    if let (Some(a), Some(b)) = (skating(&s.foot_speed), skating(&c.foot_speed)) {
        if tol.skating_over(a, b) {
            return Some(format!(
                "foot skating {a:.1} cm/s against the copy's {b:.1}"
            ));
        }
    }
    let n = s.lowest_cm.len().min(c.lowest_cm.len());
    if n > 0 {
        let d: Vec<f32> = (0..n).map(|f| s.lowest_cm[f] - c.lowest_cm[f]).collect();
        let up = d.iter().map(|x| x.max(0.0) as f64).sum::<f64>() / n as f64;
        let down = d.iter().map(|x| (-x).max(0.0) as f64).sum::<f64>() / n as f64;
        if tol.floor_over(up) || tol.floor_over(down) {
            return Some(format!(
                "the feet float {up:.2} cm and sink {down:.2} cm against the copy"
            ));
        }
    }
    None
}

/// `x` scaled per frame by `weight`.
fn weighted(x: &[f64], weight: &[f32], vpf: usize) -> Vec<f64> {
    x.chunks(vpf)
        .zip(weight)
        .flat_map(|(xf, &w)| xf.iter().map(move |v| v * w as f64))
        .collect()
}

/// `x` (frame-major, `vpf` per frame) low-passed over frames by a Gaussian of `sigma` frames,
/// each variable on its own; the ends are held (the kernel is renormalised where it runs past
/// them), so a constant stays constant.
pub fn smooth_over_frames(x: &[f64], vpf: usize, sigma: f64) -> Vec<f64> {
    let frames = x.len().checked_div(vpf).unwrap_or(0);
    if !(sigma > 0.0) || frames < 3 {
        return x.to_vec();
    }
    // The kernel reaches 3σ, and never past the clip (a wider one is a mean of it all).
    let half = ((3.0 * sigma).ceil() as usize).clamp(1, frames);
    if half >= frames {
        let mut mean = vec![0.0; vpf];
        for xf in x.chunks(vpf) {
            for (m, v) in mean.iter_mut().zip(xf) {
                *m += v / frames as f64;
            }
        }
        return mean.iter().copied().cycle().take(x.len()).collect();
    }
    let kernel: Vec<f64> = (0..=half)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let mut out = vec![0.0; x.len()];
    for f in 0..frames {
        let (a, b) = (f.saturating_sub(half), (f + half).min(frames - 1));
        let norm: f64 = (a..=b).map(|g| kernel[g.abs_diff(f)]).sum();
        let o = &mut out[f * vpf..(f + 1) * vpf];
        for g in a..=b {
            let w = kernel[g.abs_diff(f)] / norm;
            for (o, v) in o.iter_mut().zip(&x[g * vpf..(g + 1) * vpf]) {
                *o += w * v;
            }
        }
    }
    out
}

/// The weights that keep every frame under its `cap` and change smoothly in time: the caps'
/// minimum over `radius` frames either side (so every frame within `radius` of a capped frame
/// is at most its cap), then a mean over the same radius with a smooth kernel (a blend that
/// varies smoothly adds little acceleration of its own). A frame's weight is never above its
/// cap: the mean at it reads only values at most its cap.
fn weight_profile(cap: &[f32], radius: usize) -> Vec<f32> {
    let n = cap.len();
    let eroded: Vec<f32> = (0..n)
        .map(|f| {
            let (a, b) = (
                f.saturating_sub(radius),
                (f + radius).min(n.saturating_sub(1)),
            );
            cap[a..=b].iter().copied().fold(1.0, f32::min)
        })
        .collect();
    let kernel: Vec<f32> = (0..=radius)
        .map(|k| {
            let t = k as f32 / (radius as f32 + 1.0);
            let c = (std::f32::consts::PI * t).cos();
            0.5 * (1.0 + c)
        })
        .collect();
    (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(radius), (f + radius).min(n - 1));
            let (mut sum, mut norm) = (0.0f32, 0.0f32);
            for (g, e) in eroded.iter().enumerate().take(b + 1).skip(a) {
                let k = kernel[g.abs_diff(f)];
                sum += k * e;
                norm += k;
            }
            (sum / norm).min(cap[f])
        })
        .collect()
}

/// The most rounds of measuring and blending per tolerance: 1, ½, ¼, ⅛, then 0, with room for
/// the ramps' own frames to be taken down too.
const ROUNDS: usize = 10;

/// The per-frame tolerances, as multiples of the rule's, tried in turn while the clip's
/// measures miss the rule's own; the last holds every frame to no worse than the copy at all.
const LOOSER: [f32; 4] = [4.0, 2.0, 1.0, 0.0];

/// How much a single frame's contact error may exceed the copy's beyond the clip's tolerance
/// (squared arm radii: 0.05 is a gap 0.22 arm radii wider, about 1 cm on an adult's forearm).
pub const CONTACT_FRAME_NOISE: f32 = 0.05;

impl DoNoHarm {
    /// The per-frame tolerances of penetration, contact, foot skating and floor times `scale`
    /// (pose change and jitter keep their bounds: they are bounds, not noise).
    fn loosened(&self, scale: f32) -> DoNoHarm {
        // Plus what rounding alone moves (a frame the check leaves at the copy's pose comes
        // back through a quaternion normalisation).
        DoNoHarm {
            penetration_points: self.penetration_points * scale + 1e-3,
            contact: (self.contact + CONTACT_FRAME_NOISE) * scale + 5e-4,
            skating_cm_s: self.skating_cm_s * scale + 1e-2,
            floor_cm: self.floor_cm * scale + 1e-2,
            ..*self
        }
    }
}

/// Check the solve `x` of `prepared` (all frames' variables; zeros are the copy) against the
/// copy under `rule` and blend it towards the copy where it does harm; returns the variables to
/// use and what was done. `parts` are the target's [`ArmParts`].
pub fn check(
    scene: &Scene,
    prepared: &Prepared,
    parts: &ArmParts,
    x: &[f64],
    rule: &DoNoHarm,
) -> (Vec<f64>, HarmReport) {
    check_input(scene, CheckInput::of(prepared), parts, x, rule)
}

/// [`check`] of the variables `x` of the whole of `scene`'s clip, measured with `input`: a long
/// take's windows, joined, are checked as one clip.
pub fn check_input(
    scene: &Scene,
    input: CheckInput,
    parts: &ArmParts,
    x: &[f64],
    rule: &DoNoHarm,
) -> (Vec<f64>, HarmReport) {
    let start = std::time::Instant::now();
    let frames = scene.copy.frame_count();
    let vpf = input.rig.vars_per_frame();
    if !rule.enabled || frames == 0 || x.len() != frames * vpf {
        return (
            x.to_vec(),
            HarmReport {
                checked: rule.enabled && frames == 0,
                weight: vec![1.0; frames],
                ..HarmReport::default()
            },
        );
    }
    // A solve that is not a number anywhere is no solve: every comparison with NaN is false,
    // so it would pass every test below.
    if x.iter().any(|v| !v.is_finite()) {
        return (
            vec![0.0; x.len()],
            HarmReport {
                checked: true,
                blended: vec![BlendedRange {
                    start: 0,
                    end: frames,
                    min_weight: 0.0,
                    why: Vec::new(),
                }],
                blended_frames: frames,
                whole_clip: Some("the solve is not finite".into()),
                weight: vec![0.0; frames],
                seconds: start.elapsed().as_secs_f64(),
                ..HarmReport::default()
            },
        );
    }
    let m = Measurer {
        scene,
        rig: input.rig,
        src: SourceSide {
            character: &scene.source,
            map: &scene.source_map,
            clip: &scene.source_clip,
            sensors: input.seen.source_sensors,
            posed: input.source_posed,
            radius: arm_radius(&scene.source, &scene.source_map),
            planted: planted_feet(
                &scene.source,
                &scene.source_map,
                &scene.source_clip,
                PlantRule::default(),
            ),
        },
        target_sensors: input.seen.target_sensors,
        parts,
        hand_pairs: contact_pairs(input.seen.source_sensors, input.seen.pairs),
        target_radius: arm_radius(&scene.target, &scene.target_map),
    };
    let fps = scene.copy.fps.max(1.0);
    let half = ((rule.window_s * fps / 2.0).round() as usize).max(1);
    let ramp = ((rule.ramp_s * fps).round() as usize).max(2);
    let copy = m.signals(&scene.copy, None);
    let copy_jitter = {
        let a = &copy.acceleration;
        if a.len() < 3 {
            0.0
        } else {
            a[1..a.len() - 1].iter().sum::<f32>() / (a.len() - 2) as f32
        }
    };
    let jitter_floor = 0.1 * copy_jitter + 1e-3;

    // The least smoothing under which no window's acceleration is over the bound (or, failing
    // that, the one with the fewest such frames); acceleration alone is cheap to measure.
    let (target, map) = (&scene.target, &scene.target_map);
    let jitter_harmed = |acc: &[f32]| {
        (0..frames)
            .filter(|&f| {
                window_mean(acc, f, half)
                    > rule.jitter_ratio * window_mean(&copy.acceleration, f, half) + jitter_floor
            })
            .count()
    };
    let cancelled = || {
        input
            .cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    };
    let unchecked = || {
        (
            x.to_vec(),
            HarmReport {
                checked: false,
                weight: vec![1.0; frames],
                seconds: start.elapsed().as_secs_f64(),
                ..HarmReport::default()
            },
        )
    };
    let mut sigma_s = rule.smooth_s;
    let mut best: Option<(usize, f32)> = None;
    loop {
        if cancelled() {
            return unchecked();
        }
        let xs = smooth_over_frames(x, vpf, (sigma_s * fps) as f64);
        let acc = acceleration_per_frame(&target.skeleton, map, &m.apply(&xs));
        let harmed = jitter_harmed(&acc);
        if best.is_none_or(|(h, _)| harmed < h) {
            best = Some((harmed, sigma_s));
        }
        if harmed == 0 || sigma_s <= 0.0 || sigma_s >= rule.smooth_max_s {
            break;
        }
        sigma_s = (sigma_s * 1.5).min(rule.smooth_max_s);
    }
    let smooth_s = best.map_or(rule.smooth_s, |b| b.1);
    let smoothed = smooth_over_frames(x, vpf, (smooth_s * fps) as f64);
    let x = &smoothed[..];
    let mut weight = vec![1.0f32; frames];
    // Per frame, the most weight it may keep: lowered where a round finds harm, never raised.
    let mut cap = vec![1.0f32; frames];
    let mut why = vec![FrameHarm::default(); frames];
    let mut clip = m.apply(x);
    let mut now = m.signals(&clip, None);
    let mut rounds = 0;
    // Frame by frame the measures are noisy (a frame's penetration is a few vertices), so the
    // frames are first held to looser tolerances, which keeps most of the solve; only while
    // the clip's own measures still miss are they tightened, down to the rule's.
    'tolerance: for scale in LOOSER {
        let tol = rule.loosened(scale);
        for round in 0..ROUNDS {
            if cancelled() {
                return unchecked();
            }
            rounds += 1;
            let harmed: Vec<(usize, FrameHarm)> = (0..frames)
                .map(|f| (f, frame_harm(&now, &copy, f, &tol, half, jitter_floor)))
                .map(|(f, h)| {
                    // While the clip holds at a loose tolerance, a frame that gains clearly on
                    // penetration or contact keeps its small losses on the noisy measures.
                    if scale > 1.0 && frame_gains(&now, &copy, f, &tol) {
                        (f, h.only_bounds())
                    } else {
                        (f, h)
                    }
                })
                .filter(|(f, h)| !h.is_empty() && weight[*f] > 0.0)
                .collect();
            if harmed.is_empty() {
                break;
            }
            let old = weight.clone();
            let last = round + 1 == ROUNDS;
            for &(f, h) in &harmed {
                why[f].0 |= h.0;
                // Pose change is about proportional to the weight: take it straight to the
                // bound (a little under); anything else is halved.
                let mut factor = 0.5f32;
                if h.contains(Harm::PoseChange) && h.0 == Harm::PoseChange.bit() {
                    factor = (0.95 * tol.pose_deg / now.pose_deg[f].max(1e-6)).clamp(0.05, 0.9);
                }
                cap[f] = if last || old[f] * factor <= 0.1 {
                    0.0
                } else {
                    old[f] * factor
                };
            }
            weight = weight_profile(&cap, (ramp / 2).max(1));
            // Weights under 1 % are the copy.
            for w in weight.iter_mut() {
                if *w < 0.01 {
                    *w = 0.0;
                }
            }
            // Only the frames whose weight changed are measured again (penetration).
            let changed: Vec<bool> = (0..frames).map(|f| weight[f] != old[f]).collect();
            clip = m.apply(&weighted(x, &weight, vpf));
            now = m.signals(&clip, Some((&now, &changed)));
        }
        if clip_miss(&now, &copy, rule).is_none() {
            break 'tolerance;
        }
    }
    let mut whole_clip = clip_miss(&now, &copy, rule);
    if whole_clip.is_some() {
        weight.fill(0.0);
    }
    let blended = ranges(&weight, &why);
    let report = HarmReport {
        checked: true,
        blended_frames: weight.iter().filter(|&&w| w < 1.0).count(),
        blended,
        rounds,
        smooth_s,
        whole_clip: whole_clip.take(),
        weight: weight.clone(),
        seconds: start.elapsed().as_secs_f64(),
    };
    (weighted(x, &weight, vpf), report)
}

/// The runs of frames with weight under 1, with what harmed them.
fn ranges(weight: &[f32], why: &[FrameHarm]) -> Vec<BlendedRange> {
    super::runs::runs(weight.len(), |f| weight[f] < 1.0)
        .into_iter()
        .map(|r| BlendedRange {
            min_weight: weight[r.clone()].iter().copied().fold(1.0, f32::min),
            why: FrameHarm(why[r.clone()].iter().fold(0, |a, h| a | h.0))
                .iter()
                .collect(),
            start: r.start,
            end: r.end,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_join_runs_and_union_their_reasons() {
        let mut a = FrameHarm::default();
        a.insert(Harm::Penetration);
        let mut b = FrameHarm::default();
        b.insert(Harm::Jitter);
        let none = FrameHarm::default();
        let w = [1.0, 0.5, 0.0, 0.7, 1.0, 1.0, 0.9];
        let why = [none, a, b, none, none, none, b];
        let r = ranges(&w, &why);
        assert_eq!(r.len(), 2);
        assert_eq!((r[0].start, r[0].end, r[0].min_weight), (1, 4, 0.0));
        assert_eq!(r[0].why, vec![Harm::Penetration, Harm::Jitter]);
        assert_eq!((r[1].start, r[1].end), (6, 7));
    }

    #[test]
    fn weights_stay_under_their_caps_and_ramp_smoothly() {
        let mut cap = vec![1.0f32; 40];
        cap[20] = 0.0;
        cap[21] = 0.5;
        let w = weight_profile(&cap, 5);
        assert_eq!(w[20], 0.0);
        assert!(w[21] <= 0.5);
        // Every frame within the radius of the zero cap is held at 0 by the erosion… the
        // mean of zeros is zero; farther out it rises to 1, without a step.
        assert_eq!(w[0], 1.0);
        assert_eq!(w[39], 1.0);
        for f in 1..40 {
            assert!((w[f] - w[f - 1]).abs() <= 0.35, "step at {f}: {w:?}");
            assert!(w[f] <= cap[f]);
        }
        // A uniform cap is a uniform weight.
        let u = weight_profile(&[0.5; 12], 4);
        assert!(u.iter().all(|&v| (v - 0.5).abs() < 1e-6), "{u:?}");
    }

    #[test]
    fn smoothing_keeps_constants_and_lowers_noise() {
        let x: Vec<f64> = (0..50)
            .flat_map(|f| [1.0, if f % 2 == 0 { 1.0 } else { -1.0 }])
            .collect();
        let s = smooth_over_frames(&x, 2, 2.0);
        for f in 0..50 {
            assert!((s[2 * f] - 1.0).abs() < 1e-12);
            assert!(s[2 * f + 1].abs() < 0.2, "frame {f}: {}", s[2 * f + 1]);
        }
        assert_eq!(smooth_over_frames(&x, 2, 0.0), x);
        // A kernel wider than the clip is the clip's mean.
        let wide = smooth_over_frames(&x, 2, 1000.0);
        for f in 0..50 {
            assert!((wide[2 * f] - 1.0).abs() < 1e-12 && wide[2 * f + 1].abs() < 1e-12);
        }
    }

    #[test]
    fn a_gain_elsewhere_pays_for_noisy_losses_but_never_for_the_bounds() {
        let mut h = FrameHarm::default();
        for r in [
            Harm::Penetration,
            Harm::FootSkating,
            Harm::PoseChange,
            Harm::Jitter,
        ] {
            h.insert(r);
        }
        let kept: Vec<Harm> = h.only_bounds().iter().collect();
        assert_eq!(kept, vec![Harm::PoseChange, Harm::Jitter]);
        let mut noisy = FrameHarm::default();
        noisy.insert(Harm::Contact);
        noisy.insert(Harm::Floor);
        assert!(noisy.only_bounds().is_empty());
    }

    #[test]
    fn the_window_leaves_out_the_ends() {
        let v = [100.0, 1.0, 2.0, 3.0, 100.0];
        assert_eq!(window_mean(&v, 0, 1), 1.0);
        assert_eq!(window_mean(&v, 2, 1), 2.0);
        assert_eq!(window_mean(&v, 4, 5), 2.0);
    }
}
