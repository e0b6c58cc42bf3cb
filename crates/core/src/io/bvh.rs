//! BVH (Biovision hierarchy) import: a skeleton from `HIERARCHY` and a clip from `MOTION`.
//!
//! Conventions of the result:
//! - Units are metres. The file's unit (metres, centimetres, millimetres or inches) is decided
//!   from the skeleton's size: the longest path through it, end sites included, is a person's
//!   (`io::conventions`); every offset and position channel is scaled to metres.
//!   [`BvhOptions::scale`] overrides the decision.
//! - Y is up. A file whose body stands along another axis (a Z-up file: its T-pose, or its
//!   clip where the zero pose is none, stands along +Z) is turned to Y up: every offset and
//!   position turned, every rotation conjugated (`io::conventions`).
//! - The rest pose is the BVH zero pose: every rest rotation is the identity and every rest
//!   translation is the joint's `OFFSET`, whether or not that is a standing body (Character
//!   Creator points every offset up; MotionBuilder-style files lay each along the joint's X).
//!   The standing reference a copy measures from is built later, from the skeleton
//!   (`rig::reference`), never taken from a frame.
//! - Rotation channels compose in the order listed, intrinsically, in degrees:
//!   `Zrotation Xrotation Yrotation` gives `Rz * Rx * Ry`.
//! - `End Site`s become joints named `<parent>_End` without channels.
//! - Position channels (on the root or any other joint) animate that joint's local translation
//!   and mark it in [`Clip::animated_translation`]. How they combine with `OFFSET` is set by
//!   [`PositionMode`]; the default decides per joint from the first frame.

use super::{conventions, read, FileError, ImportError};
use crate::limits;
use crate::rig::{Character, Clip, Skeleton, Transform};
use glam::{Quat, Vec3};
use std::path::Path;

/// How a joint's position channels combine with its `OFFSET`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PositionMode {
    /// Per joint: [`PositionMode::Replace`] when the first frame's position values lie nearer
    /// the offset than zero, [`PositionMode::Add`] otherwise (they are the same when the offset
    /// is zero). Files exported by Character Creator / iClone store the root's position as a
    /// displacement from its offset; files from other tools often store the full position.
    #[default]
    Auto,
    /// Local translation = channel values (the offset is ignored where a channel exists).
    Replace,
    /// Local translation = offset + channel values.
    Add,
}

/// Options for [`parse_bvh_with_options`].
#[derive(Clone, Copy, Debug, Default)]
pub struct BvhOptions {
    /// Factor from file units to metres; `None` guesses centimetres or metres.
    pub scale: Option<f32>,
    pub positions: PositionMode,
}

/// Which quantity a channel drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Channel {
    Pos(usize),
    Rot(usize),
}

/// A joint as the hierarchy describes it, in file units.
struct BvhJoint {
    name: String,
    parent: Option<usize>,
    offset: Vec3,
    channels: Vec<Channel>,
    /// Index of this joint's first value in a frame line.
    first_value: usize,
    /// An `End Site` (no channels, no children).
    end_site: bool,
}

/// Read and parse a BVH file; the character and clip take the file stem as their name.
pub fn load_bvh(path: &Path) -> Result<(Character, Clip, Decided), FileError> {
    load_bvh_in(path, None)
}

/// [`load_bvh`] in the given units (`None`: decided from the skeleton).
pub fn load_bvh_in(
    path: &Path,
    units: Option<conventions::Units>,
) -> Result<(Character, Clip, Decided), FileError> {
    let text = read::read_text_bounded(path, limits::FILE_BYTES)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "bvh".to_string());
    let options = BvhOptions {
        scale: units.map(|u| u.metres()),
        ..BvhOptions::default()
    };
    parse_bvh_with_options(&text, path, &name, options)
}

/// Parse BVH text (`path` is used only in error messages), guessing the units.
pub fn parse_bvh(text: &str, path: &Path, name: &str) -> Result<(Character, Clip), FileError> {
    parse_bvh_with_options(text, path, name, BvhOptions::default()).map(|(c, k, _)| (c, k))
}

/// Parse BVH text with an explicit factor from file units to metres (`None`: guess).
pub fn parse_bvh_with_scale(
    text: &str,
    path: &Path,
    name: &str,
    scale: Option<f32>,
) -> Result<(Character, Clip), FileError> {
    parse_bvh_with_options(
        text,
        path,
        name,
        BvhOptions {
            scale,
            ..BvhOptions::default()
        },
    )
    .map(|(c, k, _)| (c, k))
}

/// Parse BVH text with all options; also says what it decided of the units and the up axis.
pub fn parse_bvh_with_options(
    text: &str,
    path: &Path,
    name: &str,
    options: BvhOptions,
) -> Result<(Character, Clip, Decided), FileError> {
    let err = |e: ImportError| FileError::new(path, e);
    let mut lines = lines_of(text)
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .peekable();

    // ---- HIERARCHY ----
    let joints = parse_hierarchy(&mut lines).map_err(err)?;
    let value_count: usize = joints.iter().map(|j| j.channels.len()).sum();

    // ---- MOTION header ----
    let (frames, frame_time, _) = parse_motion_header(&mut lines).map_err(err)?;

    // ---- frame data ----
    // Bounded before anything is allocated: the declared count may be absurd (2^64 - 1), and
    // even a possible one is reserved only as far as the text can hold (a value takes at least
    // two bytes), so `Frames: 100000000` over ten lines costs nothing.
    let n = joints.len();
    let declared = frames
        .checked_mul(value_count)
        .filter(|v| *v <= limits::BVH_VALUES);
    if frames > limits::FRAMES
        || frames.saturating_mul(n) > limits::JOINT_FRAMES
        || declared.is_none()
    {
        return Err(err(ImportError::over_limit(
            format!("'Frames: {frames}' with {n} joints and {value_count} channels: frames"),
            frames,
            limits::FRAMES
                .min(limits::JOINT_FRAMES / n.max(1))
                .min(limits::BVH_VALUES / value_count.max(1)),
        )));
    }
    let mut values: Vec<f32> = Vec::with_capacity(declared.unwrap_or(0).min(text.len() / 2));
    let mut frame = 0usize;
    let mut last_line = 0usize;
    let mut decided = Decided::default();
    // Lines after the declared frames (QAvimator appends its key-frame table; some exporters
    // miscount): ignored, counted for a note.
    let mut trailing = 0usize;
    let mut trailing_from = 0usize;
    // … of which lines that hold one frame's worth of numbers (a miscount, not a table).
    let mut trailing_frames = 0usize;
    for (ln, line) in lines.by_ref() {
        last_line = ln;
        if line.trim().is_empty() {
            continue;
        }
        if frame == frames {
            if trailing == 0 {
                trailing_from = ln;
            }
            trailing += 1;
            let mut tokens = line.split_ascii_whitespace();
            let numbers = tokens
                .by_ref()
                .take(value_count + 1)
                .take_while(|t| t.parse::<f32>().is_ok_and(f32::is_finite))
                .count();
            if numbers == value_count && tokens.next().is_none() {
                trailing_frames += 1;
            }
            continue;
        }
        let start = values.len();
        for tok in line.split_ascii_whitespace() {
            let v: f32 = tok.parse().map_err(|_| {
                err(bad(format!(
                    "line {ln}: frame {frame}: '{tok}' is not a number"
                )))
            })?;
            if !v.is_finite() {
                return Err(err(bad(format!(
                    "line {ln}: frame {frame}: non-finite value '{tok}'"
                ))));
            }
            values.push(v);
        }
        let found = values.len() - start;
        if found != value_count {
            return Err(err(bad(format!(
                "line {ln}: frame {frame} has the wrong number of values: expected {value_count} (one per channel), found {found}"
            ))));
        }
        frame += 1;
    }
    if trailing_frames > 0 && trailing_frames == trailing {
        decided.notes.push(format!(
            "{trailing} line{} after the {frames} frames 'Frames:' declares (from line {trailing_from}) hold a frame's {value_count} values each: the file may miscount its frames; only the {frames} declared are read",
            if trailing == 1 { "" } else { "s" }
        ));
    } else if trailing > 0 {
        decided.notes.push(format!(
            "{trailing} line{} after the {frames} frames 'Frames:' declares (from line {trailing_from}) ignored: not frames of this take (QAvimator writes its key-frame table there)",
            if trailing == 1 { "" } else { "s" }
        ));
    }
    if frame < frames {
        return Err(err(bad(format!(
            "file truncated: 'Frames:' declares {frames} frames but only {frame} frame lines are present (last line {last_line})"
        ))));
    }

    // ---- units ----
    let scale = match options.scale {
        Some(s) if s.is_finite() && s > 0.0 => {
            decided.units = match conventions::Units::ALL
                .into_iter()
                .find(|u| u.metres() == s)
            {
                Some(u) => format!("{}, as asked", u.name()),
                None => format!("{s} m per unit, as asked"),
            };
            s
        }
        Some(s) => {
            return Err(err(ImportError::Unsupported(format!(
                "scale {s} is not a positive number"
            ))))
        }
        None => {
            let parents: Vec<Option<usize>> = joints.iter().map(|j| j.parent).collect();
            let offsets: Vec<Vec3> = joints.iter().map(|j| j.offset).collect();
            let (units, why) =
                conventions::decide_units(conventions::longest_path(&parents, &offsets));
            decided.units = format!("{}: {why}", units.name());
            units.metres()
        }
    };
    decided.scaled = scale != 1.0;

    // ---- skeleton ----
    let names: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
    let parents: Vec<Option<usize>> = joints.iter().map(|j| j.parent).collect();
    let rest_local: Vec<Transform> = joints
        .iter()
        .map(|j| Transform::from_translation_rotation(j.offset * scale, Quat::IDENTITY))
        .collect();
    let skeleton = Skeleton::new(names, parents, rest_local);

    // ---- clip ----
    // Per joint: whether position channels replace the offset.
    let replace: Vec<bool> = joints
        .iter()
        .map(|j| match options.positions {
            PositionMode::Replace => true,
            PositionMode::Add => false,
            PositionMode::Auto => {
                if frames == 0 || !j.channels.iter().any(|c| matches!(c, Channel::Pos(_))) {
                    return false;
                }
                let mut p = j.offset;
                for (k, c) in j.channels.iter().enumerate() {
                    if let Channel::Pos(a) = c {
                        p[*a] = values[j.first_value + k];
                    }
                }
                (p - j.offset).length() < p.length()
            }
        })
        .collect();
    let animated_translation: Vec<bool> = joints
        .iter()
        .map(|j| j.parent.is_none() || j.channels.iter().any(|c| matches!(c, Channel::Pos(_))))
        .collect();

    let mut rotations = Vec::with_capacity(frames * n);
    let mut translations = Vec::with_capacity(frames * n);
    for f in 0..frames {
        let row = &values[f * value_count..(f + 1) * value_count];
        for (ji, j) in joints.iter().enumerate() {
            let mut rot = Quat::IDENTITY;
            let mut pos = if replace[ji] { j.offset } else { Vec3::ZERO };
            let mut delta = Vec3::ZERO;
            for (k, c) in j.channels.iter().enumerate() {
                let v = row[j.first_value + k];
                match *c {
                    Channel::Rot(a) => {
                        let angle = v.to_radians();
                        let q = match a {
                            0 => Quat::from_rotation_x(angle),
                            1 => Quat::from_rotation_y(angle),
                            _ => Quat::from_rotation_z(angle),
                        };
                        rot *= q;
                    }
                    Channel::Pos(a) => {
                        if replace[ji] {
                            pos[a] = v;
                        } else {
                            delta[a] = v;
                        }
                    }
                }
            }
            let t = if replace[ji] { pos } else { j.offset + delta };
            rotations.push(rot.normalize());
            translations.push(t * scale);
        }
    }

    let fps = fps_from_frame_time(frame_time);
    let clip = Clip {
        name: name.to_string(),
        fps,
        joint_count: n,
        rotations,
        translations,
        animated_translation,
    };

    skeleton.validate().map_err(|e| err(e.into()))?;
    clip.validate(n).map_err(|e| err(e.into()))?;

    // ---- up axis ----
    let (mut skeleton, mut clip) = (skeleton, clip);
    (decided.up, decided.turned) = stand_up(&mut skeleton, &mut clip);

    let character = Character {
        name: name.to_string(),
        skeleton,
        meshes: vec![],
        materials: vec![],
    };
    Ok((character, clip, decided))
}

/// What the importer decided about a file's conventions, in words (for `inspect` and the
/// scene's notes).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Decided {
    /// The units and why.
    pub units: String,
    /// The up axis and why, and what was done about it.
    pub up: String,
    /// What else the importer skipped or changed (lines after the frames).
    pub notes: Vec<String>,
    /// The file was read in units other than metres.
    pub scaled: bool,
    /// The file was turned to Y up.
    pub turned: bool,
}

impl Decided {
    /// The decisions as notes for a report, where they changed the file (units other than
    /// metres, an up axis other than +Y).
    pub fn notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.scaled {
            out.push(format!("units: {}", self.units));
        }
        if self.turned {
            out.push(format!("up: {}", self.up));
        }
        out.extend(self.notes.iter().cloned());
        out
    }
}

/// Decide the skeleton's up axis from its rest pose or its clip (`io::conventions`) and turn
/// the file to Y up when it is another: every offset and position turned, every rotation
/// conjugated (a BVH's rest rotations are the identity, and stay so). Returns the decision in
/// words, and whether the file was turned.
fn stand_up(skeleton: &mut Skeleton, clip: &mut Clip) -> (String, bool) {
    // Names map any orientation; the topology needs Y up, so it is tried on each turn.
    let Some(map) = conventions::standing_map(skeleton) else {
        return (
            "+Y, as the file has it: no torso and legs to tell by".into(),
            false,
        );
    };
    match conventions::decide_up(skeleton, &map, Some(clip)) {
        None => (
            "+Y, as the file has it: neither the rest pose nor the clip stands along an axis"
                .into(),
            false,
        ),
        Some((conventions::Axis::PosY, why)) => (format!("+Y: {why}"), false),
        Some((axis, why)) => {
            turn(skeleton, clip, axis.to_y_up());
            (format!("{}: {why}; turned to Y up", axis.name()), true)
        }
    }
}

/// Turn a skeleton and its clip by `r` about the origin: offsets and positions turned,
/// rotations conjugated.
fn turn(skeleton: &mut Skeleton, clip: &mut Clip, r: Quat) {
    *skeleton = conventions::turned_copy(skeleton, r);
    for q in &mut clip.rotations {
        *q = (r * *q * r.inverse()).normalize();
    }
    for t in &mut clip.translations {
        *t = r * *t;
    }
}

/// The lines of a text ended by LF, CR LF or a lone CR (old Mac exporters write CR only).
fn lines_of(text: &str) -> impl Iterator<Item = &str> {
    let mut rest = text;
    std::iter::from_fn(move || {
        if rest.is_empty() {
            return None;
        }
        match rest.find(['\n', '\r']) {
            Some(i) => {
                let line = &rest[..i];
                let skip = if rest[i..].starts_with("\r\n") { 2 } else { 1 };
                rest = &rest[i + skip..];
                Some(line)
            }
            None => {
                let line = rest;
                rest = "";
                Some(line)
            }
        }
    })
}

/// Frames per second from a frame time; snapped to a whole number when the frame time is that
/// number's reciprocal printed with limited precision (0.016667 s gives 60), otherwise rounded
/// to 3 decimals.
fn fps_from_frame_time(frame_time: f64) -> f32 {
    let fps = 1.0 / frame_time;
    let whole = fps.round();
    if whole > 0.0 && ((fps - whole) / whole).abs() < 2e-4 {
        whole as f32
    } else {
        ((fps * 1000.0).round() / 1000.0) as f32
    }
}

/// Next non-empty line, split into tokens.
fn next_tokens<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
) -> Option<(usize, Vec<&'a str>)> {
    for (ln, line) in lines.by_ref() {
        let toks: Vec<&str> = line.split_ascii_whitespace().collect();
        if !toks.is_empty() {
            return Some((ln, toks));
        }
    }
    None
}

/// A file that breaks the BVH format: the message says where and how.
fn bad(message: impl Into<String>) -> ImportError {
    ImportError::Malformed(message.into())
}

fn parse_f32(tok: &str, ln: usize, what: &str) -> Result<f32, ImportError> {
    let v: f32 = tok
        .parse()
        .map_err(|_| bad(format!("line {ln}: {what}: '{tok}' is not a number")))?;
    if !v.is_finite() {
        return Err(bad(format!("line {ln}: {what}: non-finite value '{tok}'")));
    }
    Ok(v)
}

/// Parse from the start of the file through the `HIERARCHY`; stops, at brace depth zero,
/// before a `MOTION` line (left for the caller) or at the end of the text.
fn parse_hierarchy<'a>(
    lines: &mut std::iter::Peekable<impl Iterator<Item = (usize, &'a str)>>,
) -> Result<Vec<BvhJoint>, ImportError> {
    // Skip leading blank lines, expect HIERARCHY.
    let (ln, toks) = loop {
        match lines.peek() {
            None => return Err(bad("empty file: expected 'HIERARCHY'")),
            Some((_, l)) if l.trim().is_empty() => {
                lines.next();
            }
            Some(_) => {
                let (ln, l) = lines.next().unwrap();
                break (ln, l.split_ascii_whitespace().collect::<Vec<_>>());
            }
        }
    };
    if toks[0] != "HIERARCHY" {
        return Err(bad(format!(
            "line {ln}: expected 'HIERARCHY', found '{}' (not a BVH file?)",
            toks[0]
        )));
    }
    let mut rest_toks: Vec<&str> = toks[1..].to_vec();
    let mut rest_ln = ln;

    let mut joints: Vec<BvhJoint> = Vec::new();
    // Stack of open blocks: Some(joint index) for ROOT/JOINT/End Site blocks.
    let mut stack: Vec<usize> = Vec::new();
    // A joint declared but whose '{' has not been seen yet.
    let mut pending: Option<usize> = None;
    let mut value_count = 0usize;
    let mut last_ln = ln;

    loop {
        // Tokens of the current line (the remainder of the HIERARCHY line first).
        let (ln, toks) = if !rest_toks.is_empty() {
            (rest_ln, std::mem::take(&mut rest_toks))
        } else {
            // At depth zero, stop before MOTION.
            if stack.is_empty() && pending.is_none() {
                while lines.peek().is_some_and(|(_, l)| l.trim().is_empty()) {
                    lines.next();
                }
                match lines.peek() {
                    Some((_, l)) if l.split_ascii_whitespace().next() == Some("MOTION") => break,
                    _ => {}
                }
            }
            match next_tokens(lines) {
                Some(t) => t,
                None => {
                    if !stack.is_empty() || pending.is_some() {
                        return Err(bad(format!(
                            "file truncated: end of file inside the HIERARCHY after line {last_ln} ({} unclosed '{{')",
                            stack.len() + pending.is_some() as usize
                        )));
                    }
                    break;
                }
            }
        };
        rest_ln = ln;
        last_ln = ln;
        let mut i = 0;
        while i < toks.len() {
            let tok = toks[i];
            match tok {
                "ROOT" | "JOINT" => {
                    if pending.is_some() {
                        return Err(bad(format!("line {ln}: expected '{{' before '{tok}'")));
                    }
                    if tok == "ROOT" && !stack.is_empty() {
                        return Err(bad(format!(
                            "line {ln}: ROOT inside another joint (unbalanced braces?)"
                        )));
                    }
                    if tok == "JOINT" && stack.is_empty() {
                        return Err(bad(format!(
                            "line {ln}: JOINT outside any ROOT (unbalanced braces?)"
                        )));
                    }
                    // The name is the rest of the line, except a trailing '{'.
                    let mut end = toks.len();
                    if end > i + 1 && toks[end - 1] == "{" {
                        end -= 1;
                    }
                    if end <= i + 1 {
                        return Err(bad(format!("line {ln}: {tok} without a name")));
                    }
                    let name = toks[i + 1..end].join(" ");
                    let parent = stack.last().copied();
                    if let Some(p) = parent {
                        if joints[p].end_site {
                            return Err(bad(format!("line {ln}: JOINT inside an End Site")));
                        }
                    }
                    if joints.len() >= limits::JOINTS {
                        return Err(ImportError::over_limit(
                            format!("line {ln}: joints and end sites"),
                            format!("more than {}", limits::JOINTS),
                            limits::JOINTS,
                        ));
                    }
                    joints.push(BvhJoint {
                        name,
                        parent,
                        offset: Vec3::ZERO,
                        channels: Vec::new(),
                        first_value: value_count,
                        end_site: false,
                    });
                    pending = Some(joints.len() - 1);
                    i = end;
                }
                "End" => {
                    if toks.get(i + 1) != Some(&"Site") {
                        return Err(bad(format!("line {ln}: expected 'End Site'")));
                    }
                    if pending.is_some() {
                        return Err(bad(format!("line {ln}: expected '{{' before 'End Site'")));
                    }
                    let Some(&p) = stack.last() else {
                        return Err(bad(format!(
                            "line {ln}: End Site outside any joint (unbalanced braces?)"
                        )));
                    };
                    if joints[p].end_site {
                        return Err(bad(format!("line {ln}: End Site inside an End Site")));
                    }
                    if joints.len() >= limits::JOINTS {
                        return Err(ImportError::over_limit(
                            format!("line {ln}: joints and end sites"),
                            format!("more than {}", limits::JOINTS),
                            limits::JOINTS,
                        ));
                    }
                    joints.push(BvhJoint {
                        name: format!("{}_End", joints[p].name),
                        parent: Some(p),
                        offset: Vec3::ZERO,
                        channels: Vec::new(),
                        first_value: value_count,
                        end_site: true,
                    });
                    pending = Some(joints.len() - 1);
                    i += 2;
                }
                "{" => {
                    let Some(j) = pending.take() else {
                        return Err(bad(format!(
                            "line {ln}: unbalanced braces: '{{' without a ROOT, JOINT or End Site"
                        )));
                    };
                    stack.push(j);
                    i += 1;
                }
                "}" => {
                    if pending.is_some() {
                        return Err(bad(format!("line {ln}: expected '{{', found '}}'")));
                    }
                    if stack.pop().is_none() {
                        return Err(bad(format!(
                            "line {ln}: unbalanced braces: '}}' without '{{'"
                        )));
                    }
                    i += 1;
                }
                "OFFSET" => {
                    let Some(&j) = stack.last() else {
                        return Err(bad(format!("line {ln}: OFFSET outside any joint block")));
                    };
                    if toks.len() < i + 4 {
                        return Err(bad(format!(
                            "line {ln}: OFFSET needs 3 numbers, found {}",
                            toks.len() - i - 1
                        )));
                    }
                    let x = parse_f32(toks[i + 1], ln, "OFFSET")?;
                    let y = parse_f32(toks[i + 2], ln, "OFFSET")?;
                    let z = parse_f32(toks[i + 3], ln, "OFFSET")?;
                    joints[j].offset = Vec3::new(x, y, z);
                    i += 4;
                }
                "CHANNELS" => {
                    let Some(&j) = stack.last() else {
                        return Err(bad(format!("line {ln}: CHANNELS outside any joint block")));
                    };
                    if joints[j].end_site {
                        return Err(bad(format!("line {ln}: CHANNELS in an End Site")));
                    }
                    if !joints[j].channels.is_empty() {
                        return Err(bad(format!(
                            "line {ln}: second CHANNELS line for joint '{}'",
                            joints[j].name
                        )));
                    }
                    let Some(count_tok) = toks.get(i + 1) else {
                        return Err(bad(format!("line {ln}: CHANNELS without a count")));
                    };
                    let count: usize = count_tok.parse().map_err(|_| {
                        bad(format!(
                            "line {ln}: channel count '{count_tok}' is not a whole number"
                        ))
                    })?;
                    if count != 3 && count != 6 {
                        return Err(bad(format!(
                            "line {ln}: unsupported channel count {count} for joint '{}' (expected 3 or 6)",
                            joints[j].name
                        )));
                    }
                    let names = &toks[(i + 2).min(toks.len())..];
                    if names.len() < count {
                        return Err(bad(format!(
                            "line {ln}: CHANNELS declares {count} channels but names {}",
                            names.len()
                        )));
                    }
                    let mut chans = Vec::with_capacity(count);
                    for &c in &names[..count] {
                        let ch = match c.to_ascii_lowercase().as_str() {
                            "xposition" => Channel::Pos(0),
                            "yposition" => Channel::Pos(1),
                            "zposition" => Channel::Pos(2),
                            "xrotation" => Channel::Rot(0),
                            "yrotation" => Channel::Rot(1),
                            "zrotation" => Channel::Rot(2),
                            _ => {
                                return Err(bad(format!(
                                    "line {ln}: unknown channel '{c}' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)"
                                )))
                            }
                        };
                        if chans.contains(&ch) {
                            return Err(bad(format!("line {ln}: channel '{c}' listed twice")));
                        }
                        chans.push(ch);
                    }
                    joints[j].first_value = value_count;
                    value_count += count;
                    joints[j].channels = chans;
                    i += 2 + count;
                }
                "MOTION" => {
                    return Err(bad(format!(
                        "line {ln}: MOTION inside the HIERARCHY: unbalanced braces ({} unclosed '{{')",
                        stack.len() + pending.is_some() as usize
                    )));
                }
                other => {
                    return Err(bad(format!(
                        "line {ln}: unexpected '{other}' in the HIERARCHY"
                    )));
                }
            }
        }
    }

    if joints.is_empty() {
        return Err(bad("empty hierarchy: no ROOT joint before MOTION"));
    }
    Ok(joints)
}

/// Read `MOTION`, `Frames: n` and `Frame Time: t`; returns (frames, frame time, line).
fn parse_motion_header<'a>(
    lines: &mut std::iter::Peekable<impl Iterator<Item = (usize, &'a str)>>,
) -> Result<(usize, f64, usize), ImportError> {
    let Some((ln, toks)) = next_tokens(lines) else {
        return Err(bad(
            "missing MOTION section (file ends after the HIERARCHY)",
        ));
    };
    if toks[0] != "MOTION" {
        return Err(bad(format!(
            "line {ln}: expected MOTION, found '{}' (missing MOTION section?)",
            toks[0]
        )));
    }
    let Some((ln, toks)) = next_tokens(lines) else {
        return Err(bad(format!(
            "file truncated after MOTION (line {ln}): expected 'Frames:'"
        )));
    };
    let frames_tok = match toks.as_slice() {
        ["Frames:", n] => *n,
        ["Frames", ":", n] => *n,
        [t, n] if t.eq_ignore_ascii_case("frames:") => *n,
        _ => return Err(bad(format!("line {ln}: expected 'Frames: <count>'"))),
    };
    let frames: usize = frames_tok.parse().map_err(|_| {
        bad(format!(
            "line {ln}: frame count '{frames_tok}' is not a whole number"
        ))
    })?;
    if frames == 0 {
        return Err(bad(format!(
            "line {ln}: 'Frames: 0': the file holds no frames"
        )));
    }
    let Some((ln, toks)) = next_tokens(lines) else {
        return Err(bad(format!(
            "file truncated after 'Frames:' (line {ln}): expected 'Frame Time:'"
        )));
    };
    let time_tok = match toks.as_slice() {
        ["Frame", "Time:", t] => *t,
        ["Frame", "Time", ":", t] => *t,
        _ => return Err(bad(format!("line {ln}: expected 'Frame Time: <seconds>'"))),
    };
    let frame_time: f64 = time_tok.parse().map_err(|_| {
        bad(format!(
            "line {ln}: frame time '{time_tok}' is not a number"
        ))
    })?;
    if !frame_time.is_finite() || frame_time <= 0.0 {
        return Err(bad(format!(
            "line {ln}: frame time must be positive, found {time_tok}"
        )));
    }
    // 10,000 to 0.1 frames per second: anything else is not a take (and 1e-300 s would make
    // the frame rate infinite).
    if !(1e-4..=10.0).contains(&frame_time) {
        return Err(bad(format!(
            "line {ln}: frame time {time_tok} s is outside 0.0001 to 10 s"
        )));
    }
    if frames as f64 * frame_time > limits::CLIP_SECONDS {
        return Err(ImportError::over_limit(
            format!("line {ln}: the take's length ({frames} frames of {time_tok} s), seconds"),
            format!("{:.0}", frames as f64 * frame_time),
            limits::CLIP_SECONDS,
        ));
    }
    Ok((frames, frame_time, ln))
}
