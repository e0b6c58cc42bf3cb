//! Bounded-time mutation fuzzing of the loaders and the settings parser (issue 12, part 5).
//!
//! Targets: `gltf_import::parse_gltf` (GLB and `.gltf`), `bvh::parse_bvh`, and
//! `RetargetSettings::load` (RON and JSON presets, parsed and validated; settings that load must
//! also save and load again, unchanged for RON). A case is a seed and one to four changes, most
//! often one, drawn by a `proptest` strategy: bit flips, bytes and `u32`s overwritten with edge
//! values, truncation, deletion and duplication of byte ranges and of lines, a number token
//! replaced with an extreme value (`1e30`, `-0`, `NaN`, `18446744073709551615`, `99999999`…), a
//! word replaced or a token inserted; and on JSON (a `.gltf`, a GLB's JSON chunk with the chunk
//! lengths fixed, a JSON preset) changes that keep it JSON: a number or string value replaced,
//! a value removed, an array element repeated, a value replaced by `null`, `[]`, `{}`…, so that
//! most cases get past the syntax to the checks behind it.
//!
//! The property: the call returns, `Ok` or `Err`, without a panic, an abort, or running past a
//! time limit. A panic that the parser catches itself (`io::guard`, around third-party parsing)
//! and turns into an error counts too, as a "guarded panic": the guard keeps the user's process
//! alive, but the case got past the checks that should have refused it.
//!
//! Seeds, smallest first (a failing case shrinks towards the small ones): GLBs made small from
//! the built-in clap (a few joints, triangles and frames; with and without the clip; the mesh
//! skinned or a rigid part under a joint) and their `.gltf` form, the built-in bodies and
//! motions, two BVHs written here, settings written from the defaults; and with
//! `../shared/data` (skipped when missing) its characters under 3 MB and the heads of its BVHs.
//!
//! Each target runs in a child process (this test binary's ignored `fuzz::worker`) with its
//! address space limited to 4 GB: an allocation that fails there, a stack overflow or a hang
//! ends the child only, and the parent reports the case it was running, shrinks it by replaying
//! it in fresh children, and starts a new child for the rest of the time. A panic is caught in
//! the child, shrunk with proptest (fewer and simpler changes, smaller seeds, same panic
//! location) and its input reduced (JSON values, or lines, removed while it still fails). Every
//! finding is written to a kept temporary folder named in the failure message; small ones belong
//! in `tests/hostile/regressions/`, which [`regressions`] replays (a file as it is, or a
//! `.recipe`: a seed name and changes, for inputs too large to commit).
//! [`harness_reports_every_failure`] checks the harness itself on a parser made to fail.
//!
//! - `TANGENT_FUZZ_SECONDS`: the time for all targets together (default 60; 0 turns fuzzing
//!   off); glTF gets half, BVH 30 %, settings 20 %.
//! - `TANGENT_FUZZ_SEED`: the base seed (default fixed, so a CI failure reproduces; `random`
//!   draws one and prints it).
//! - `TANGENT_FUZZ_CASE_SECONDS`: one case's limit before it counts as a hang (default 30).
//! - `TANGENT_FUZZ_ALLOW_GUARDED`: when set, a panic that the parser's own guard turned into
//!   an error is counted among the outcomes instead of failing the test.
//!
//! `TANGENT_FUZZ_WORKER=seeds TANGENT_FUZZ_WORKER_DIR=DIR cargo test --test hostile
//! fuzz::worker -- --ignored` writes every seed into DIR.

use proptest::prelude::*;
use proptest::strategy::{Union, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};
use tangent_core::io::{bvh, gltf_import};
use tangent_core::retarget::problem::RetargetSettings;

/// The base seed when `TANGENT_FUZZ_SEED` is not set.
const DEFAULT_SEED: u64 = 0x7a4e_6e74_2012_0005;
/// Address space of a worker: the issue's 4 GB.
const MEMORY: u64 = 4_000_000 * 1024;
/// Seeds up to this size count as small (drawn half of the time).
const SMALL_SEED: usize = 64 * 1024;
/// Shared files above this size are not used as seeds (each case must be quick).
const LARGE_SEED: u64 = 3 << 20;
/// Frames kept of a shared BVH.
const BVH_HEAD_FRAMES: usize = 120;
/// Distinct findings (by panic location) one worker records.
const MAX_FINDINGS: usize = 16;
/// Time spent shrinking and reducing one finding at most.
const SHRINK_TIME: Duration = Duration::from_secs(8);
/// Time spent shrinking and reducing all the findings of one worker at most.
const SHRINK_ALL: Duration = Duration::from_secs(30);
/// A case slower than this is listed as slow (not a failure).
const SLOW_CASE: Duration = Duration::from_secs(2);

// ---------------------------------------------------------------------------------------------
// Targets, seeds and mutations

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Target {
    Gltf,
    Bvh,
    Settings,
    /// A parser made to fail in every way, to test the harness ([`harness_reports_every_failure`]).
    SelfTest,
}

impl Target {
    fn name(self) -> &'static str {
        match self {
            Target::Gltf => "gltf",
            Target::Bvh => "bvh",
            Target::Settings => "settings",
            Target::SelfTest => "selftest",
        }
    }

    fn parse(s: &str) -> Option<Target> {
        [
            Target::Gltf,
            Target::Bvh,
            Target::Settings,
            Target::SelfTest,
        ]
        .into_iter()
        .find(|t| t.name() == s)
    }

    /// The target that reads a file with this extension.
    fn for_extension(ext: &str) -> Option<Target> {
        match ext {
            "glb" | "gltf" => Some(Target::Gltf),
            "bvh" => Some(Target::Bvh),
            "ron" | "json" => Some(Target::Settings),
            _ => None,
        }
    }

    /// Share of `TANGENT_FUZZ_SECONDS`.
    fn share(self) -> f64 {
        match self {
            Target::Gltf => 0.5,
            Target::Bvh => 0.3,
            Target::Settings => 0.2,
            Target::SelfTest => 0.0,
        }
    }

    /// Words to put in place of a word (they keep a JSON string a string, a RON identifier an
    /// identifier).
    fn words(self) -> &'static [&'static str] {
        match self {
            Target::Gltf => &[
                "bogus",
                "SCALAR",
                "VEC2",
                "VEC3",
                "VEC4",
                "MAT2",
                "MAT3",
                "MAT4",
                "STEP",
                "LINEAR",
                "CUBICSPLINE",
                "translation",
                "rotation",
                "scale",
                "weights",
                "POSITION",
                "NORMAL",
                "JOINTS_0",
                "WEIGHTS_0",
                "TEXCOORD_0",
                "indices",
                "accessor",
                "bufferView",
                "byteOffset",
                "byteStride",
                "byteLength",
                "componentType",
                "count",
                "normalized",
                "sparse",
                "input",
                "output",
                "sampler",
                "node",
                "nodes",
                "children",
                "skin",
                "skins",
                "joints",
                "skeleton",
                "inverseBindMatrices",
                "matrix",
                "mesh",
                "meshes",
                "uri",
                "buffer",
                "images",
                "textures",
                "source",
                "extensionsRequired",
                "KHR_draco_mesh_compression",
                "x",
            ],
            Target::Bvh => &[
                "HIERARCHY",
                "ROOT",
                "JOINT",
                "End",
                "Site",
                "OFFSET",
                "CHANNELS",
                "Xposition",
                "Yposition",
                "Zposition",
                "Xrotation",
                "Yrotation",
                "Zrotation",
                "Wrotation",
                "MOTION",
                "Frames",
                "Frame",
                "Time",
                "x",
            ],
            Target::SelfTest => &["x"],
            Target::Settings => &[
                "perception",
                "sensors",
                "bones",
                "l_count",
                "phi_count",
                "pairs",
                "groups",
                "observer",
                "targets",
                "targets_per_part",
                "nearest_share",
                "contact_radius_arm_diameters",
                "weights",
                "dmi",
                "end_effector",
                "closeness",
                "contact",
                "penetration",
                "smoothness",
                "foot",
                "solve",
                "iterations",
                "tolerance",
                "memory",
                "snapshot_every",
                "penetration_near_arm_radii",
                "foot_plant_speed",
                "foot_plant_height",
                "Some",
                "None",
                "true",
                "false",
                "Hips",
                "LeftHand",
                "bogus",
                "RetargetSettings",
                "inf",
                "NaN",
            ],
        }
    }

    /// Tokens to insert (with the words).
    fn tokens(self) -> &'static [&'static str] {
        match self {
            Target::Gltf => &[
                "null",
                "true",
                "[]",
                "{}",
                "\"\"",
                "-1",
                "data:;base64,",
                "../x.bin",
                "/etc/passwd",
                "file:///x",
                "%2e%2e/x",
                "{",
                "}",
                "[",
                "]",
                ",",
                ":",
                "\"",
                "\\",
                "\\u0000",
                "\u{feff}",
                "é",
            ],
            Target::Bvh => &[
                "End Site",
                "{",
                "}",
                "CHANNELS 0",
                "CHANNELS 6",
                "CHANNELS 99999999",
                "Frames:",
                "Frame Time:",
                "Frames: 18446744073709551615",
                "Frame Time: 0",
                "\t",
                "\n",
                "\r",
                "\r\n",
                " ",
                "-",
                "1e30",
                "NaN",
                "inf",
                "é",
                "\u{0}",
            ],
            Target::SelfTest => &["PANIC", "ABORT", "MEMORY", "HANG"],
            Target::Settings => &[
                "(",
                ")",
                "[",
                "]",
                "{",
                "}",
                ",",
                ":",
                "\"",
                "Some(",
                "()",
                "bogus: 1,",
                "\"bogus\": 1,",
                "#![enable(implicit_some)]",
                "/*",
                "*/",
                "//",
                "r#\"",
                "'",
                "-",
                "\u{0}",
                "é",
            ],
        }
    }
}

/// Numbers put in place of a number: valid JSON and RON, extreme or at an edge.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1e30",
    "-1e30",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967295",
    "4294967296",
    "2147483647",
    "-2147483648",
    "99999999",
    "100000000",
    "65535",
    "65536",
    "9999",
    "-1",
    "1",
    "2",
    "3",
    "4",
    "1e-30",
    "1e-45",
    "3.4e38",
    "3.5e38",
    "1.7976931348623157e308",
    "0.0000001",
    "1.5",
    "5120",
    "5121",
    "5122",
    "5123",
    "5125",
    "5126",
    "34962",
    "1e6",
    "1e9",
];

/// Other things put in place of a number (not numbers in JSON; some are in RON or BVH).
const ODD_NUMBERS: &[&str] = &[
    "NaN", "nan", "inf", "-inf", "infinity", "1e309", "-1e309", "0x10", "1_000", "01", "1e", "+1",
    ".5", "5.", "",
];

/// What a JSON value is replaced with by [`Mutation::JsonReplace`].
const JSON_VALUES: &[&str] = &[
    "null",
    "[]",
    "{}",
    "\"\"",
    "0",
    "-1",
    "true",
    "[0]",
    "[null]",
    "{\"bogus\":1}",
    "\"x\"",
    "[1e30,1e30,1e30]",
    "[[]]",
];

/// Edge bytes.
const BYTES: &[u8] = &[
    0x00, 0xff, 0x7f, 0x80, 0x01, 0x20, b'{', b'}', b'"', b'\n', b'0', b'9',
];

/// Edge `u32`s (little-endian: chunk lengths, header fields, indices in the binary chunk).
const U32S: &[u32] = &[
    0,
    1,
    0xffff_ffff,
    0x7fff_ffff,
    0x8000_0000,
    0xffff,
    0x1_0000,
    0x4e4f_534a, // "JSON"
    0x004e_4942, // "BIN\0"
    0x4654_6c67, // "glTF"
    0x7f80_0000, // f32 infinity
    0x7fc0_0000, // f32 NaN
];

/// One change to a seed. `at`, `line` and `to` are positions as a fraction of the length, in
/// units of 2⁻³², so that a recipe means the same whatever the seed; `nth` picks among the
/// tokens or JSON values of a kind (modulo their count). The `Json*` changes parse the input
/// (a `.gltf`, a GLB's JSON chunk, a JSON preset), change one value and write it back; on
/// anything else they do nothing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Mutation {
    FlipBit {
        at: u32,
        bit: u8,
    },
    SetByte {
        at: u32,
        value: u8,
    },
    SetU32 {
        at: u32,
        value: u32,
    },
    Truncate {
        at: u32,
    },
    Delete {
        at: u32,
        len: u16,
    },
    Duplicate {
        at: u32,
        len: u16,
        to: u32,
    },
    Insert {
        at: u32,
        text: String,
    },
    /// The `nth` number token becomes `value`; with `head`, one before a BVH's frame data.
    Number {
        nth: u32,
        value: String,
        head: bool,
    },
    Word {
        nth: u32,
        text: String,
    },
    DeleteLines {
        line: u32,
        count: u16,
    },
    DuplicateLines {
        line: u32,
        count: u16,
        times: u8,
    },
    JsonNumber {
        nth: u32,
        value: String,
    },
    JsonString {
        nth: u32,
        text: String,
    },
    /// Remove an object member or an array element.
    JsonRemove {
        nth: u32,
    },
    /// Repeat an array element.
    JsonDuplicate {
        nth: u32,
        times: u8,
    },
    JsonReplace {
        nth: u32,
        with: String,
    },
}

/// What a worker draws: a seed (index, smallest first), whether a GLB's JSON chunk is mutated
/// rather than the whole file, the mutations.
type Draw = (usize, bool, Vec<Mutation>);

/// A case as recorded and replayed: the seed by name.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Case {
    target: Target,
    seed: String,
    json_chunk: bool,
    mutations: Vec<Mutation>,
}

/// A seed: a name (a path under assets/ or ../shared/data, or a name for one made here), the
/// extension the parser sees, the bytes.
struct Seed {
    name: String,
    ext: String,
    bytes: Vec<u8>,
}

fn mutation_strategy(target: Target) -> BoxedStrategy<Mutation> {
    use Mutation::*;
    let at = any::<u32>;
    let byte = || prop_oneof![prop::sample::select(BYTES), any::<u8>()];
    let word = move || prop::sample::select(target.words()).prop_map(String::from);
    let token = move || {
        prop_oneof![
            prop::sample::select(target.tokens()),
            prop::sample::select(target.words())
        ]
        .prop_map(String::from)
    };
    let number = || {
        prop_oneof![
            4 => prop::sample::select(NUMBERS),
            1 => prop::sample::select(ODD_NUMBERS)
        ]
        .prop_map(String::from)
    };
    let json_number = || prop::sample::select(NUMBERS).prop_map(String::from);
    // Weights (glTF, BVH, settings): the glTF cases go mostly through its JSON, the BVH's
    // through its numbers and lines.
    let w = |g: u32, b: u32, st: u32| match target {
        Target::Gltf => g,
        Target::Bvh => b,
        Target::Settings | Target::SelfTest => st,
    };
    let mut options: Vec<(u32, BoxedStrategy<Mutation>)> = vec![
        (
            w(2, 1, 1),
            (at(), 0u8..8)
                .prop_map(|(at, bit)| FlipBit { at, bit })
                .boxed(),
        ),
        (
            w(2, 1, 1),
            (at(), byte())
                .prop_map(|(at, value)| SetByte { at, value })
                .boxed(),
        ),
        (
            w(2, 0, 0),
            (at(), prop::sample::select(U32S))
                .prop_map(|(at, value)| SetU32 { at, value })
                .boxed(),
        ),
        (1, at().prop_map(|at| Truncate { at }).boxed()),
        (
            1,
            (at(), 1u16..512)
                .prop_map(|(at, len)| Delete { at, len })
                .boxed(),
        ),
        (
            1,
            (at(), 1u16..512, at())
                .prop_map(|(at, len, to)| Duplicate { at, len, to })
                .boxed(),
        ),
        (
            w(1, 2, 2),
            (at(), token())
                .prop_map(|(at, text)| Insert { at, text })
                .boxed(),
        ),
        (
            w(2, 8, 8),
            (at(), number(), any::<bool>())
                .prop_map(|(nth, value, head)| Number { nth, value, head })
                .boxed(),
        ),
        (
            w(2, 3, 3),
            (at(), word())
                .prop_map(|(nth, text)| Word { nth, text })
                .boxed(),
        ),
        (
            w(0, 2, 1),
            (at(), 1u16..32)
                .prop_map(|(line, count)| DeleteLines { line, count })
                .boxed(),
        ),
        (
            w(0, 2, 1),
            (at(), 1u16..32, 1u8..8)
                .prop_map(|(line, count, times)| DuplicateLines { line, count, times })
                .boxed(),
        ),
        (
            w(10, 0, 3),
            (at(), json_number())
                .prop_map(|(nth, value)| JsonNumber { nth, value })
                .boxed(),
        ),
        (
            w(4, 0, 0),
            (at(), word())
                .prop_map(|(nth, text)| JsonString { nth, text })
                .boxed(),
        ),
        (w(3, 0, 1), at().prop_map(|nth| JsonRemove { nth }).boxed()),
        (
            w(2, 0, 0),
            (at(), 1u8..5)
                .prop_map(|(nth, times)| JsonDuplicate { nth, times })
                .boxed(),
        ),
        (
            w(2, 0, 1),
            (at(), prop::sample::select(JSON_VALUES))
                .prop_map(|(nth, v)| JsonReplace {
                    nth,
                    with: v.to_string(),
                })
                .boxed(),
        ),
    ];
    options.retain(|(weight, _)| *weight > 0);
    Union::new_weighted(options).boxed()
}

fn draw_strategy(target: Target, seeds: &[Seed]) -> impl Strategy<Value = Draw> {
    let n = seeds.len();
    let small = seeds
        .iter()
        .filter(|s| s.bytes.len() <= SMALL_SEED)
        .count()
        .clamp(1, n);
    let m = || mutation_strategy(target);
    (
        prop_oneof![0..small, 0..n],
        prop::bool::weighted(0.8),
        // Mostly one change: each more is likely to end the parse at a syntax error.
        // (`keep` shrinks towards 0, one change; the list also shrinks by removing changes.)
        (prop::collection::vec(m(), 1..=4), 0u8..10).prop_map(|(mut v, keep)| {
            v.truncate(match keep {
                0..=4 => 1,
                5..=7 => 2,
                _ => 4,
            });
            v
        }),
    )
}

/// `at` as a position in `0..len`.
fn pos(at: u32, len: usize) -> usize {
    ((at as u64 * len as u64) >> 32) as usize
}

/// Spans of number tokens (`-12.5e3`), not parts of words.
fn number_spans(d: &[u8]) -> Vec<(usize, usize)> {
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < d.len() {
        let starts = (i == 0 || !(word(d[i - 1]) || d[i - 1] == b'.'))
            && (d[i].is_ascii_digit()
                || (matches!(d[i], b'-' | b'+') && d.get(i + 1).is_some_and(u8::is_ascii_digit)));
        if !starts {
            i += 1;
            continue;
        }
        let s = i;
        i += 1;
        while i < d.len()
            && (d[i].is_ascii_digit()
                || matches!(d[i], b'.' | b'e' | b'E')
                || (matches!(d[i], b'-' | b'+') && matches!(d[i - 1], b'e' | b'E')))
        {
            i += 1;
        }
        if i < d.len() && word(d[i]) {
            while i < d.len() && word(d[i]) {
                i += 1;
            }
            continue;
        }
        out.push((s, i));
    }
    out
}

/// Spans of words (`[A-Za-z_][A-Za-z0-9_]*`).
fn word_spans(d: &[u8]) -> Vec<(usize, usize)> {
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < d.len() {
        if (d[i].is_ascii_alphabetic() || d[i] == b'_') && (i == 0 || !word(d[i - 1])) {
            let s = i;
            while i < d.len() && word(d[i]) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Start of every line, and the length at the end.
fn line_starts(d: &[u8]) -> Vec<usize> {
    let mut v = vec![0];
    v.extend(
        d.iter()
            .enumerate()
            .filter(|(_, c)| **c == b'\n')
            .map(|(i, _)| i + 1)
            .filter(|i| *i < d.len()),
    );
    v.push(d.len());
    v
}

fn apply(m: &Mutation, d: &mut Vec<u8>) {
    use Mutation::*;
    let len = d.len();
    match m {
        FlipBit { at, bit } if len > 0 => d[pos(*at, len)] ^= 1 << (bit & 7),
        SetByte { at, value } if len > 0 => d[pos(*at, len)] = *value,
        SetU32 { at, value } if len >= 4 => {
            let p = pos(*at, len - 3);
            d[p..p + 4].copy_from_slice(&value.to_le_bytes());
        }
        Truncate { at } => d.truncate(pos(*at, len)),
        Delete { at, len: n } if len > 0 => {
            let p = pos(*at, len);
            d.drain(p..(p + *n as usize).min(len));
        }
        Duplicate { at, len: n, to } if len > 0 => {
            let p = pos(*at, len);
            let part = d[p..(p + *n as usize).min(len)].to_vec();
            let q = pos(*to, len + 1);
            d.splice(q..q, part);
        }
        Insert { at, text } => {
            let q = pos(*at, len + 1);
            d.splice(q..q, text.bytes());
        }
        Number { nth, value, head } => {
            let mut spans = number_spans(d);
            if *head {
                let end = bvh_data_start(d);
                spans.retain(|s| s.1 <= end);
            }
            if !spans.is_empty() {
                let (s, e) = spans[*nth as usize % spans.len()];
                d.splice(s..e, value.bytes());
            }
        }
        Word { nth, text } => {
            let spans = word_spans(d);
            if !spans.is_empty() {
                let (s, e) = spans[*nth as usize % spans.len()];
                d.splice(s..e, text.bytes());
            }
        }
        DeleteLines { line, count } => {
            let starts = line_starts(d);
            let lines = starts.len() - 1;
            if lines > 0 {
                let l = pos(*line, lines);
                let e = (l + *count as usize).min(lines);
                d.drain(starts[l]..starts[e]);
            }
        }
        DuplicateLines { line, count, times } => {
            let starts = line_starts(d);
            let lines = starts.len() - 1;
            if lines > 0 {
                let l = pos(*line, lines);
                let e = (l + *count as usize).min(lines);
                let mut part = d[starts[l]..starts[e]].to_vec();
                if !part.ends_with(b"\n") {
                    part.push(b'\n');
                }
                let copies = part.repeat(*times as usize);
                d.splice(starts[e]..starts[e], copies);
            }
        }
        _ => {}
    }
}

/// Where a BVH's frame data starts (after `Frame Time:`), or the end.
fn bvh_data_start(d: &[u8]) -> usize {
    let key = b"Frame Time:";
    d.windows(key.len())
        .position(|w| w == key)
        .map(|p| {
            d[p..]
                .iter()
                .position(|c| *c == b'\n')
                .map_or(d.len(), |q| p + q + 1)
        })
        .unwrap_or(d.len())
}

/// A JSON value in a document: its pointer, where it sits, what it is.
struct JsonNode {
    pointer: String,
    /// The pointer of the array or object that holds it, and its key or index there.
    parent: Option<(String, JsonKey)>,
    number: bool,
    string: bool,
    array: bool,
}

enum JsonKey {
    Member(String),
    Element(usize),
}

/// Every value of `v`, in order.
fn json_nodes(
    v: &serde_json::Value,
    pointer: String,
    parent: Option<(String, JsonKey)>,
    out: &mut Vec<JsonNode>,
) {
    use serde_json::Value;
    out.push(JsonNode {
        pointer: pointer.clone(),
        parent,
        number: v.is_number(),
        string: v.is_string(),
        array: v.is_array(),
    });
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let esc = k.replace('~', "~0").replace('/', "~1");
                let p = format!("{pointer}/{esc}");
                json_nodes(
                    x,
                    p,
                    Some((pointer.clone(), JsonKey::Member(k.clone()))),
                    out,
                );
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                let p = format!("{pointer}/{i}");
                json_nodes(x, p, Some((pointer.clone(), JsonKey::Element(i))), out);
            }
        }
        _ => {}
    }
}

/// Apply a `Json*` mutation to `v`.
fn apply_json(m: &Mutation, v: &mut serde_json::Value) {
    use serde_json::Value;
    let mut nodes = Vec::new();
    json_nodes(v, String::new(), None, &mut nodes);
    let pick = |want: &dyn Fn(&JsonNode) -> bool, nth: u32| -> Option<&JsonNode> {
        let hits: Vec<&JsonNode> = nodes.iter().filter(|n| want(n)).collect();
        (!hits.is_empty()).then(|| hits[nth as usize % hits.len()])
    };
    match m {
        Mutation::JsonNumber { nth, value } => {
            if let (Some(n), Ok(x)) = (
                pick(&|n| n.number, *nth),
                serde_json::from_str::<Value>(value),
            ) {
                let p = n.pointer.clone();
                if let Some(slot) = v.pointer_mut(&p) {
                    *slot = x;
                }
            }
        }
        Mutation::JsonString { nth, text } => {
            if let Some(n) = pick(&|n| n.string, *nth) {
                let p = n.pointer.clone();
                if let Some(slot) = v.pointer_mut(&p) {
                    *slot = Value::String(text.clone());
                }
            }
        }
        Mutation::JsonReplace { nth, with } => {
            if let (Some(n), Ok(x)) = (
                pick(&|n| n.parent.is_some(), *nth),
                serde_json::from_str::<Value>(with),
            ) {
                let p = n.pointer.clone();
                if let Some(slot) = v.pointer_mut(&p) {
                    *slot = x;
                }
            }
        }
        Mutation::JsonRemove { nth } => {
            if let Some(JsonNode {
                parent: Some((p, key)),
                ..
            }) = pick(&|n| n.parent.is_some(), *nth)
            {
                match (v.pointer_mut(p), key) {
                    (Some(Value::Object(map)), JsonKey::Member(k)) => {
                        map.remove(k);
                    }
                    (Some(Value::Array(items)), JsonKey::Element(i)) if *i < items.len() => {
                        items.remove(*i);
                    }
                    _ => {}
                }
            }
        }
        Mutation::JsonDuplicate { nth, times } => {
            if let Some(n) = pick(&|n| n.array, *nth) {
                let p = n.pointer.clone();
                if let Some(Value::Array(items)) = v.pointer_mut(&p) {
                    if let Some(first) = items.first().cloned() {
                        for _ in 0..*times {
                            items.push(first.clone());
                        }
                    }
                }
            }
        }
        _ => {}
    }
}

fn is_json_mutation(m: &Mutation) -> bool {
    use Mutation::*;
    matches!(
        m,
        JsonNumber { .. }
            | JsonString { .. }
            | JsonRemove { .. }
            | JsonDuplicate { .. }
            | JsonReplace { .. }
    )
}

/// Apply mutations to `d` in order; `pretty` writes JSON back on several lines.
fn apply_all(d: &mut Vec<u8>, mutations: &[Mutation], pretty: bool) {
    for m in mutations {
        if is_json_mutation(m) {
            if let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(d) {
                apply_json(m, &mut v);
                let out = if pretty {
                    serde_json::to_vec_pretty(&v)
                } else {
                    serde_json::to_vec(&v)
                };
                if let Ok(out) = out {
                    *d = out;
                }
            }
        } else {
            apply(m, d);
        }
    }
}

/// A GLB's JSON chunk and everything after it.
fn split_glb(b: &[u8]) -> Option<(&[u8], &[u8])> {
    if b.len() < 20 || &b[0..4] != b"glTF" || &b[16..20] != b"JSON" {
        return None;
    }
    let n = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let end = 20usize.checked_add(n)?;
    if end <= b.len() {
        Some((&b[20..end], &b[end..]))
    } else {
        None
    }
}

/// A GLB from a JSON chunk (padded) and the chunks after it, with the lengths right.
fn join_glb(mut json: Vec<u8>, rest: &[u8]) -> Vec<u8> {
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 20 + json.len() + rest.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(rest);
    out
}

/// The input of a case.
fn build(seed: &Seed, json_chunk: bool, mutations: &[Mutation]) -> Vec<u8> {
    if json_chunk && seed.ext == "glb" {
        if let Some((json, rest)) = split_glb(&seed.bytes) {
            let mut j = json.to_vec();
            apply_all(&mut j, mutations, false);
            return join_glb(j, rest);
        }
    }
    let mut d = seed.bytes.clone();
    apply_all(&mut d, mutations, true);
    d
}

// ---------------------------------------------------------------------------------------------
// Seeds

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn seeds(target: Target) -> Vec<Seed> {
    let mut out = match target {
        Target::Gltf => gltf_seeds(),
        Target::Bvh => bvh_seeds(),
        Target::Settings => settings_seeds(),
        Target::SelfTest => vec![seed(
            "made:selftest.txt",
            "txt",
            b"a harmless input\n".to_vec(),
        )],
    };
    out.sort_by_key(|s| s.bytes.len());
    out
}

fn seed(name: impl Into<String>, ext: &str, bytes: Vec<u8>) -> Seed {
    Seed {
        name: name.into(),
        ext: ext.to_string(),
        bytes,
    }
}

/// Files with extension `ext` in `dir` (sorted), at most `max` bytes.
fn files(dir: &Path, ext: &str, max: u64) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)))
        .filter(|p| p.metadata().is_ok_and(|m| m.is_file() && m.len() <= max))
        .collect();
    v.sort();
    v
}

fn gltf_seeds() -> Vec<Seed> {
    let assets = workspace().join("assets");
    let mut out = Vec::new();
    for sub in ["characters", "motions"] {
        for p in files(&assets.join(sub), "glb", u64::MAX) {
            let name = format!("assets/{sub}/{}", p.file_name().unwrap().to_string_lossy());
            out.push(seed(name, "glb", std::fs::read(&p).unwrap()));
        }
    }
    // Small GLBs made from the built-in clap: its first joints, triangles and frames.
    let clap = assets.join("motions/clap.glb");
    match gltf_import::load_gltf(&clap) {
        Ok(asset) => {
            for (name, joints, tris, frames, clip) in [
                ("made:tiny.glb", 5, 4, 3, true),
                ("made:tiny-body.glb", 5, 4, 0, false),
                ("made:small.glb", usize::MAX, 24, 6, true),
            ] {
                match small_glb(&asset, joints, tris, frames, clip) {
                    Ok(bytes) => {
                        if let Some(json) = glb_to_gltf(&bytes) {
                            out.push(seed(name.replace(".glb", ".gltf"), "gltf", json));
                        }
                        if clip {
                            if let Some(rigid) = with_rigid_mesh(&bytes) {
                                out.push(seed(name.replace(".glb", "-rigid.glb"), "glb", rigid));
                            }
                        }
                        out.push(seed(name, "glb", bytes));
                    }
                    Err(e) => eprintln!("fuzz: cannot make the seed {name}: {e}"),
                }
            }
        }
        Err(e) => eprintln!("fuzz: cannot read {}: {e}", clap.display()),
    }
    if let Some(shared) = tangent_testkit::shared_data() {
        for ext in ["glb", "gltf"] {
            for p in files(&shared.join("characters"), ext, LARGE_SEED) {
                let name = format!(
                    "shared:characters/{}",
                    p.file_name().unwrap().to_string_lossy()
                );
                out.push(seed(name, ext, std::fs::read(&p).unwrap()));
            }
        }
    }
    out
}

/// A GLB of `asset`'s first `joints` joints, first `tris` triangles of its first mesh, and
/// its first clip cut to `frames` frames (or no clip).
fn small_glb(
    asset: &gltf_import::GltfAsset,
    joints: usize,
    tris: usize,
    frames: usize,
    with_clip: bool,
) -> Result<Vec<u8>, String> {
    let mut ch = asset.character.clone();
    let total = ch.skeleton.len();
    let k = joints.min(total);
    let s = &mut ch.skeleton;
    s.names.truncate(k);
    s.parents.truncate(k);
    s.rest_local.truncate(k);
    s.inverse_bind.truncate(k);
    s.global_rest.truncate(k);
    ch.meshes.truncate(1);
    for mesh in &mut ch.meshes {
        let kept: Vec<[u32; 3]> = mesh.triangles.iter().take(tris).copied().collect();
        let mut map = HashMap::new();
        let mut order = Vec::new();
        for t in &kept {
            for &v in t {
                map.entry(v).or_insert_with(|| {
                    order.push(v as usize);
                    order.len() as u32 - 1
                });
            }
        }
        mesh.triangles = kept.iter().map(|t| t.map(|v| map[&v])).collect();
        mesh.positions = pick(&mesh.positions, &order);
        mesh.normals = pick(&mesh.normals, &order);
        mesh.uvs = mesh.uvs.as_ref().map(|uv| pick(uv, &order));
        mesh.joints = pick(&mesh.joints, &order)
            .into_iter()
            .map(|js| js.map(|j| if (j as usize) < k { j } else { 0 }))
            .collect();
        mesh.weights = pick(&mesh.weights, &order);
    }
    for m in &mut ch.materials {
        m.base_color_texture = None;
    }
    let mut clips = Vec::new();
    if with_clip {
        if let Some(c) = asset.clips.first() {
            let mut c = c.clone();
            let f = frames.min(c.frame_count()).max(1);
            let j = c.joint_count;
            let cut = |v: &[glam::Quat]| -> Vec<glam::Quat> {
                (0..f).flat_map(|i| v[i * j..i * j + k].to_vec()).collect()
            };
            let cut_t = |v: &[glam::Vec3]| -> Vec<glam::Vec3> {
                (0..f).flat_map(|i| v[i * j..i * j + k].to_vec()).collect()
            };
            c.rotations = cut(&c.rotations);
            c.translations = cut_t(&c.translations);
            c.animated_translation.truncate(k);
            c.joint_count = k;
            clips.push(c);
        }
    }
    tangent_core::io::glb_export::glb_bytes(&ch, &clips).map_err(|e| e.to_string())
}

/// The same GLB with its mesh moved to a node without a skin under the skin's last joint (a
/// rigid part, as RobotExpressive has: the importer's other branch).
fn with_rigid_mesh(glb: &[u8]) -> Option<Vec<u8>> {
    let (json, rest) = split_glb(glb)?;
    let mut v: serde_json::Value = serde_json::from_slice(json).ok()?;
    let joint = v["skins"][0]["joints"].as_array()?.last()?.as_u64()? as usize;
    let nodes = v.get_mut("nodes")?.as_array_mut()?;
    let n = nodes.len();
    for node in nodes.iter_mut() {
        if let Some(o) = node.as_object_mut() {
            o.remove("mesh");
        }
    }
    nodes.push(serde_json::json!({ "name": "rigid_part", "mesh": 0 }));
    let parent = nodes.get_mut(joint)?.as_object_mut()?;
    match parent.get_mut("children").and_then(|c| c.as_array_mut()) {
        Some(children) => children.push(n.into()),
        None => {
            parent.insert("children".into(), serde_json::json!([n]));
        }
    }
    Some(join_glb(serde_json::to_vec(&v).ok()?, rest))
}

/// `v[i]` for each `i` of `order` (nothing where `v` does not have them all).
fn pick<T: Copy>(v: &[T], order: &[usize]) -> Vec<T> {
    if order.iter().all(|&i| i < v.len()) {
        order.iter().map(|&i| v[i]).collect()
    } else {
        Vec::new()
    }
}

/// The same file as `.gltf`: pretty JSON (so that line mutations mean something) with the
/// binary chunk as a base64 data URI.
fn glb_to_gltf(glb: &[u8]) -> Option<Vec<u8>> {
    let (json, rest) = split_glb(glb)?;
    let mut v: serde_json::Value = serde_json::from_slice(json).ok()?;
    let bin = if rest.len() >= 8 { &rest[8..] } else { &[][..] };
    let uri = format!("data:application/octet-stream;base64,{}", base64(bin));
    v.get_mut("buffers")?.get_mut(0)?["uri"] = serde_json::Value::String(uri);
    serde_json::to_vec_pretty(&v).ok()
}

fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(b.len().div_ceil(3) * 4);
    for c in b.chunks(3) {
        let n = ((c[0] as u32) << 16)
            | ((*c.get(1).unwrap_or(&0) as u32) << 8)
            | (*c.get(2).unwrap_or(&0) as u32);
        for i in 0..4 {
            if i <= c.len() {
                s.push(A[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A CMU-style BVH in centimetres: root with six channels, end sites.
const BVH_CM: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0.00 0.00 0.00
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT Spine
\t{
\t\tOFFSET 0.00 10.00 0.00
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tJOINT Head
\t\t{
\t\t\tOFFSET 0.00 20.00 0.00
\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0.00 8.00 0.00
\t\t\t}
\t\t}
\t}
\tJOINT LeftUpLeg
\t{
\t\tOFFSET 9.00 -5.00 0.00
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tJOINT LeftLeg
\t\t{
\t\t\tOFFSET 0.00 -40.00 0.00
\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0.00 -40.00 0.00
\t\t\t}
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.033333
0.0 90.0 0.0 0.0 0.0 0.0 1.0 2.0 3.0 -4.0 5.0 6.0 10.0 0.0 0.0 -20.0 0.0 0.0
0.5 90.5 0.1 1.0 -2.0 3.0 1.5 2.5 3.5 -4.5 5.5 6.5 12.0 0.5 0.0 -25.0 0.0 0.5
1.0 91.0 0.2 2.0 -4.0 6.0 2.0 3.0 4.0 -5.0 6.0 7.0 14.0 1.0 0.0 -30.0 0.0 1.0
";

/// A BVH in metres with CRLF lines, position channels below the root and other orders.
const BVH_M: &str = "HIERARCHY\r\nROOT root\r\n{\r\n  OFFSET 0 0 0\r\n  CHANNELS 3 Xposition Yposition Zposition\r\n  JOINT pelvis\r\n  {\r\n    OFFSET 0 1.0 0\r\n    CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\r\n    JOINT arm\r\n    {\r\n      OFFSET 0.2 0.4 0\r\n      CHANNELS 3 Yrotation Zrotation Xrotation\r\n      End Site\r\n      {\r\n        OFFSET 0.3 0 0\r\n      }\r\n    }\r\n  }\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: 0.0083333\r\n0 0 0 0 1 0 0 0 0 0 0 0\r\n0.1 0 0 0 1.01 0 5 0 0 10 20 30\r\n";

fn bvh_seeds() -> Vec<Seed> {
    let mut out = vec![
        seed("made:cm.bvh", "bvh", BVH_CM.as_bytes().to_vec()),
        seed("made:m-crlf.bvh", "bvh", BVH_M.as_bytes().to_vec()),
    ];
    if let Some(shared) = tangent_testkit::shared_data() {
        for sub in ["motions", "motions/bandai"] {
            for p in files(&shared.join(sub), "bvh", 64 << 20) {
                let Ok(text) = std::fs::read_to_string(&p) else {
                    continue;
                };
                let name = format!("shared:{sub}/{}", p.file_name().unwrap().to_string_lossy());
                out.push(seed(
                    name,
                    "bvh",
                    bvh_head(&text, BVH_HEAD_FRAMES).into_bytes(),
                ));
            }
        }
    }
    out
}

/// The hierarchy and the first `frames` frames of a BVH, with `Frames:` saying so.
fn bvh_head(text: &str, frames: usize) -> String {
    let mut out = String::new();
    let mut data = None;
    for line in text.lines() {
        let t = line.trim_start();
        match data {
            None if t.starts_with("Frames:") => {
                let n: usize = t[7..].trim().parse().unwrap_or(0);
                let keep = n.min(frames);
                out.push_str(&format!("Frames: {keep}\n"));
                data = Some(keep);
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
            Some(_) if t.starts_with("Frame Time:") => {
                out.push_str(line);
                out.push('\n');
            }
            Some(0) => break,
            Some(k) => {
                if !t.is_empty() {
                    out.push_str(line);
                    out.push('\n');
                    data = Some(k - 1);
                }
            }
        }
    }
    out
}

fn settings_seeds() -> Vec<Seed> {
    let d = RetargetSettings::default();
    let pretty = ron::ser::PrettyConfig::default();
    let mut out = vec![
        seed("made:default.ron", "ron", ron::ser::to_string_pretty(&d, pretty.clone()).unwrap().into_bytes()),
        seed("made:compact.ron", "ron", ron::to_string(&d).unwrap().into_bytes()),
        seed(
            "made:named.ron",
            "ron",
            ron::ser::to_string_pretty(&d, pretty.struct_names(true)).unwrap().into_bytes(),
        ),
        seed("made:default.json", "json", serde_json::to_vec_pretty(&d).unwrap()),
        seed("made:compact.json", "json", serde_json::to_vec(&d).unwrap()),
        seed(
            "made:partial.ron",
            "ron",
            b"// a hand-written preset\n(\n    weights: (dmi: 5.0, penetration: 2.0, foot: 0.5),\n    solve: (iterations: 40, memory: 8),\n    foot_plant_speed: 0.25,\n)\n".to_vec(),
        ),
        seed(
            "made:partial.json",
            "json",
            b"{\n  \"weights\": { \"dmi\": 5.0, \"contact\": 1.0 },\n  \"solve\": { \"iterations\": 40, \"tolerance\": 1e-6 }\n}\n".to_vec(),
        ),
    ];
    out.retain(|s| !s.bytes.is_empty());
    out
}

// ---------------------------------------------------------------------------------------------
// Running one case (in a worker)

/// A panic caught in a worker.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Panic {
    message: String,
    location: String,
    /// Caught inside the parser (by its guard around third-party parsing), which then
    /// returned an error: still a finding, since the parser's checks missed the case.
    #[serde(default)]
    guarded: bool,
}

static LAST_PANIC: Mutex<Option<Panic>> = Mutex::new(None);

/// Record panics instead of printing them (a worker only).
fn quiet_panics() {
    std::panic::set_hook(Box::new(|info| {
        let message = if let Some(s) = info.payload().downcast_ref::<&str>() {
            s.to_string()
        } else if let Some(s) = info.payload().downcast_ref::<String>() {
            s.clone()
        } else {
            "(no message)".to_string()
        };
        let location = info
            .location()
            .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()))
            .unwrap_or_default();
        let mut last = LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner());
        // The first panic of a case is the cause; a second one (unwinding through a rayon
        // join, say) would only hide it.
        if last.is_none() {
            *last = Some(Panic {
                message,
                location,
                guarded: false,
            });
        }
    }));
}

/// Where a worker works: `current.input` and `current.recipe` are rewritten before every case
/// (the parent reads them when the worker dies, and their age tells it the worker is alive);
/// the parser sees its input as `sandbox/fuzz.EXT` (an empty folder: external buffers resolve
/// to nothing).
struct Workdir {
    dir: PathBuf,
    sandbox: PathBuf,
}

impl Workdir {
    fn new(dir: &Path) -> Workdir {
        let sandbox = dir.join("sandbox");
        std::fs::create_dir_all(&sandbox).unwrap();
        Workdir {
            dir: dir.to_path_buf(),
            sandbox,
        }
    }
}

/// The parser of [`Target::SelfTest`]: a panic, an abort, an allocation over the worker's
/// limit or a hang, by the words in its input.
fn self_test_parser(input: &[u8]) -> Result<(), String> {
    let has = |w: &[u8]| input.windows(w.len()).any(|x| x == w);
    if has(b"PANIC") {
        panic!("the self-test parser panics");
    }
    if has(b"ABORT") {
        std::process::abort();
    }
    if has(b"MEMORY") {
        let v = vec![1u8; 8 << 30];
        return Err(format!("allocated {}", v.len()));
    }
    if has(b"HANG") {
        std::thread::sleep(Duration::from_secs(3600));
    }
    Err("nothing".into())
}

/// Settings that loaded save and load again, as they were for RON (a panic here is a
/// finding). JSON may come back a unit in the last place off: serde_json without its
/// `float_roundtrip` feature reads `1e-30` as `9.999999999999999e-31`.
fn round_trip(settings: &RetargetSettings, path: &Path) {
    let again = path.with_file_name(format!(
        "again.{}",
        path.extension().unwrap_or_default().to_string_lossy()
    ));
    settings
        .save(&again)
        .unwrap_or_else(|e| panic!("settings that loaded do not save: {e}"));
    let back = RetargetSettings::load(&again)
        .unwrap_or_else(|e| panic!("settings that loaded and saved do not load again: {e}"));
    let json = path.extension().is_some_and(|e| e == "json");
    if !json && &back != settings {
        let (a, b) = (format!("{settings:?}"), format!("{back:?}"));
        let at = a
            .bytes()
            .zip(b.bytes())
            .position(|(x, y)| x != y)
            .unwrap_or(a.len().min(b.len()));
        let from = a[..at].rfind(' ').unwrap_or(0).saturating_sub(40);
        let near = |s: &str| {
            s.get(from..(at + 30).min(s.len()))
                .unwrap_or("")
                .to_string()
        };
        panic!(
            "settings that loaded come back different after save and load: …{}… became …{}…",
            near(&a),
            near(&b)
        );
    }
}

/// What a case gave when it did not panic: "ok", or the start of the error with the path left
/// out and numbers as N (to count which checks the cases reach).
fn outcome_class(outcome: Result<(), String>, path: &Path) -> String {
    match outcome {
        Ok(()) => "ok".into(),
        Err(e) => {
            let e = e.replace(&path.display().to_string(), "FILE");
            let mut out = String::new();
            for c in e.chars().take(70) {
                if c.is_ascii_digit() {
                    if !out.ends_with('N') {
                        out.push('N');
                    }
                } else {
                    out.push(c);
                }
            }
            out
        }
    }
}

/// Run one input through `target`'s parser: how it ended, or `Err` if it panicked.
fn run_input(
    target: Target,
    ext: &str,
    input: &[u8],
    case: &Case,
    wd: &Workdir,
) -> Result<String, Panic> {
    let _ = std::fs::write(wd.dir.join("current.input"), input);
    let _ = std::fs::write(
        wd.dir.join("current.recipe"),
        serde_json::to_vec_pretty(case).unwrap(),
    );
    *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = None;
    let path = wd.sandbox.join(format!("fuzz.{ext}"));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match target {
        Target::Gltf => gltf_import::parse_gltf(input, &path)
            .map(|_| ())
            .map_err(|e| e.to_string()),
        Target::Bvh => {
            let text = String::from_utf8_lossy(input);
            bvh::parse_bvh(&text, &path, "fuzz")
                .map(|_| ())
                .map_err(|e| e.to_string())
        }
        Target::Settings => match std::fs::write(&path, input) {
            Ok(()) => RetargetSettings::load(&path)
                .map(|settings| round_trip(&settings, &path))
                .map_err(|e| e.to_string()),
            Err(e) => Err(e.to_string()),
        },
        Target::SelfTest => self_test_parser(input),
    }));
    let caught = LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()).take();
    match result {
        Ok(outcome) => match caught {
            Some(p) if std::env::var_os("TANGENT_FUZZ_ALLOW_GUARDED").is_some() => {
                Ok(format!("guarded panic at {}", p.location))
            }
            Some(p) => Err(Panic { guarded: true, ..p }),
            None => Ok(outcome_class(outcome, &path)),
        },
        Err(payload) => Err(caught.unwrap_or_else(|| Panic {
            message: payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default(),
            location: String::new(),
            guarded: false,
        })),
    }
}

/// A finding, as a worker or the parent records it.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Finding {
    /// "panic", "abort" (the worker died: out of memory, stack overflow…) or "hang".
    kind: String,
    message: String,
    location: String,
    /// The input, written next to the report (reduced where that kept the panic).
    input: PathBuf,
    input_bytes: usize,
    /// How to make the (unreduced) input again.
    case: Case,
    /// Cases that hit the same location.
    hits: u64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Report {
    cases: u64,
    seconds: f64,
    /// Per seed: cases and seconds.
    per_seed: Vec<(String, u64, f64)>,
    findings: Vec<Finding>,
    /// How the cases that did not panic ended (see [`outcome_class`]).
    outcomes: HashMap<String, u64>,
    /// Cases slower than [`SLOW_CASE`]: seconds and the case.
    slow: Vec<(f64, Case)>,
    /// The worker finished its time (a report without it is from a worker that died).
    done: bool,
    /// Replay only: why the file was not run.
    skipped: Option<String>,
}

impl Report {
    fn write(&self, dir: &Path) {
        let tmp = dir.join("report.json.tmp");
        std::fs::write(&tmp, serde_json::to_vec_pretty(self).unwrap()).unwrap();
        std::fs::rename(tmp, dir.join("report.json")).unwrap();
    }

    fn read(dir: &Path) -> Option<Report> {
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).ok()?).ok()
    }
}

fn case_of(target: Target, seeds: &[Seed], d: &Draw) -> Case {
    Case {
        target,
        seed: seeds[d.0].name.clone(),
        json_chunk: d.1,
        mutations: d.2.clone(),
    }
}

/// Write a finding's input and recipe into `dir/findings/`.
fn save_finding(
    dir: &Path,
    tag: &str,
    ext: &str,
    input: &[u8],
    case: &Case,
    kind: &str,
    panic: &Panic,
) -> Finding {
    let findings = dir.join("findings");
    std::fs::create_dir_all(&findings).unwrap();
    let path = findings.join(format!("{tag}.{ext}"));
    std::fs::write(&path, input).unwrap();
    std::fs::write(
        findings.join(format!("{tag}.recipe")),
        serde_json::to_vec_pretty(case).unwrap(),
    )
    .unwrap();
    Finding {
        kind: kind.into(),
        message: panic.message.clone(),
        location: panic.location.clone(),
        input: path,
        input_bytes: input.len(),
        case: case.clone(),
        hits: 1,
    }
}

/// Fewer lines while `fails` holds, until `deadline`.
fn reduce_lines(
    input: Vec<u8>,
    deadline: Instant,
    mut fails: impl FnMut(&[u8]) -> bool,
) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = input
        .split_inclusive(|c| *c == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    let mut chunk = (lines.len() / 2).max(1);
    while Instant::now() < deadline && !lines.is_empty() {
        let mut i = 0;
        let mut removed = false;
        while i < lines.len() && Instant::now() < deadline {
            let e = (i + chunk).min(lines.len());
            let candidate: Vec<u8> = lines[..i]
                .iter()
                .chain(&lines[e..])
                .flatten()
                .copied()
                .collect();
            if fails(&candidate) {
                lines.drain(i..e);
                removed = true;
            } else {
                i += chunk;
            }
        }
        if !removed {
            if chunk == 1 {
                break;
            }
            chunk /= 2;
        }
    }
    lines.concat()
}

/// Fewer JSON values (a `.gltf`, or a GLB's JSON chunk) while `fails` holds, until
/// `deadline`: each value in turn, whole subtrees first, is removed where that keeps the
/// failure.
fn reduce_json(
    input: Vec<u8>,
    glb: bool,
    deadline: Instant,
    mut fails: impl FnMut(&[u8]) -> bool,
) -> Vec<u8> {
    let (json, rest) = if glb {
        match split_glb(&input) {
            Some((j, r)) => (j.to_vec(), r.to_vec()),
            None => return input,
        }
    } else {
        (input.clone(), Vec::new())
    };
    let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(&json) else {
        return input;
    };
    let encode = |v: &serde_json::Value| -> Vec<u8> {
        if glb {
            join_glb(serde_json::to_vec(v).unwrap(), &rest)
        } else {
            serde_json::to_vec_pretty(v).unwrap()
        }
    };
    let mut best = encode(&v);
    // Written anew the JSON may fail differently (or not at all).
    if !fails(&best) {
        return input;
    }
    let mut i = 0u32;
    while Instant::now() < deadline {
        let mut nodes = Vec::new();
        json_nodes(&v, String::new(), None, &mut nodes);
        if i as usize + 1 >= nodes.len() {
            break;
        }
        let mut candidate = v.clone();
        apply_json(&Mutation::JsonRemove { nth: i }, &mut candidate);
        let bytes = encode(&candidate);
        if fails(&bytes) {
            v = candidate;
            best = bytes;
        } else {
            i += 1;
        }
    }
    best
}

fn seed_bytes(seed: u64) -> [u8; 32] {
    // splitmix64, four times
    let mut out = [0u8; 32];
    let mut x = seed;
    for i in 0..4 {
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        out[i * 8..i * 8 + 8].copy_from_slice(&z.to_le_bytes());
    }
    out
}

/// The fuzz loop of one worker: draw cases for `seconds`; a panic is shrunk, reduced and saved.
fn fuzz_worker(target: Target, dir: &Path, seed: u64, seconds: f64, tag: &str) {
    let wd = Workdir::new(dir);
    let seeds = seeds(target);
    let mut report = Report {
        per_seed: seeds.iter().map(|s| (s.name.clone(), 0, 0.0)).collect(),
        ..Report::default()
    };
    report.write(dir);
    let strategy = draw_strategy(target, &seeds);
    let config = Config {
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes(seed)),
    );
    let start = Instant::now();
    let budget = Duration::from_secs_f64(seconds);
    let mut known: HashMap<String, usize> = HashMap::new();
    let mut last_write = Instant::now();
    // Shrinking all findings together takes at most this long.
    let mut shrink_left = SHRINK_ALL;
    let run = |d: &Draw| -> Result<String, Panic> {
        let s = &seeds[d.0];
        let input = build(s, d.1, &d.2);
        run_input(target, &s.ext, &input, &case_of(target, &seeds, d), &wd)
    };
    while start.elapsed() < budget {
        let mut tree = strategy.new_tree(&mut runner).expect("draw a case");
        let draw = tree.current();
        let t0 = Instant::now();
        let result = run(&draw);
        let took = t0.elapsed();
        report.cases += 1;
        if last_write.elapsed() > Duration::from_millis(500) {
            // For the parent, should this worker die.
            report.seconds = start.elapsed().as_secs_f64();
            report.write(dir);
            last_write = Instant::now();
        }
        report.per_seed[draw.0].1 += 1;
        report.per_seed[draw.0].2 += took.as_secs_f64();
        if let Ok(class) = &result {
            let known_class = report.outcomes.contains_key(class) || report.outcomes.len() < 400;
            let class = if known_class {
                class.clone()
            } else {
                "(other)".into()
            };
            *report.outcomes.entry(class).or_default() += 1;
        }
        if took > SLOW_CASE {
            report
                .slow
                .push((took.as_secs_f64(), case_of(target, &seeds, &draw)));
            report.write(dir);
        }
        let Err(panic) = result else { continue };
        if let Some(&i) = known.get(&panic.location) {
            report.findings[i].hits += 1;
            // The same failure from a much smaller seed: keep that input instead (reduced
            // a little), so that the one reported is small enough to keep as a regression.
            let s = &seeds[draw.0];
            if s.bytes.len() * 4 < report.findings[i].input_bytes && shrink_left > Duration::ZERO {
                let t0 = Instant::now();
                let case = case_of(target, &seeds, &draw);
                let fails = |cand: &[u8]| matches!(run_input(target, &s.ext, cand, &case, &wd), Err(p) if p.location == panic.location);
                let until = t0 + Duration::from_secs(2).min(shrink_left);
                let input = match s.ext.as_str() {
                    "glb" | "gltf" => {
                        reduce_json(build(s, draw.1, &draw.2), s.ext == "glb", until, fails)
                    }
                    _ => reduce_lines(build(s, draw.1, &draw.2), until, fails),
                };
                let tag = format!("{tag}-{}-{i}-small", target.name());
                let mut f = save_finding(
                    dir,
                    &tag,
                    &s.ext,
                    &input,
                    &case,
                    &report.findings[i].kind.clone(),
                    &panic,
                );
                f.hits = report.findings[i].hits;
                report.findings[i] = f;
                report.write(dir);
                shrink_left = shrink_left.saturating_sub(t0.elapsed());
            }
            continue;
        }
        if known.len() >= MAX_FINDINGS {
            continue;
        }
        let n = report.findings.len();
        let ftag = format!("{tag}-{}-{n}", target.name());
        // Saved at once, in case shrinking runs into an abort.
        let s = &seeds[draw.0];
        let input = build(s, draw.1, &draw.2);
        let kind = if panic.guarded {
            "guarded panic"
        } else {
            "panic"
        };
        let first = save_finding(
            dir,
            &ftag,
            &s.ext,
            &input,
            &case_of(target, &seeds, &draw),
            kind,
            &panic,
        );
        report.findings.push(first);
        known.insert(panic.location.clone(), n);
        report.write(dir);

        // Shrink the draw: proptest's simplify/complicate, keeping the panic's location.
        let shrink_start = Instant::now();
        let deadline = shrink_start + SHRINK_TIME.min(shrink_left);
        let mut best = draw.clone();
        let mut best_panic = panic.clone();
        let same = |r: &Result<String, Panic>| matches!(r, Err(p) if p.location == panic.location);
        if tree.simplify() {
            while Instant::now() < deadline {
                let d = tree.current();
                let r = run(&d);
                if same(&r) {
                    best = d;
                    best_panic = r.unwrap_err();
                    if !tree.simplify() {
                        break;
                    }
                } else if !tree.complicate() {
                    break;
                }
            }
        }
        let s = &seeds[best.0];
        let mut input = build(s, best.1, &best.2);
        let case = case_of(target, &seeds, &best);
        // The input itself: fewer JSON values (glTF) or lines (text), same location.
        let reduce_until = deadline + Duration::from_secs(2).min(shrink_left);
        let fails = |cand: &[u8]| matches!(run_input(target, &s.ext, cand, &case, &wd), Err(p) if p.location == panic.location);
        input = match s.ext.as_str() {
            "glb" | "gltf" => reduce_json(input, s.ext == "glb", reduce_until, fails),
            _ => reduce_lines(input, reduce_until, fails),
        };
        if let Err(p) = run_input(target, &s.ext, &input, &case, &wd) {
            best_panic = p;
        }
        shrink_left = shrink_left.saturating_sub(shrink_start.elapsed());
        let mut f = save_finding(dir, &ftag, &s.ext, &input, &case, kind, &best_panic);
        f.hits = report.findings[n].hits;
        report.findings[n] = f;
        report.write(dir);
    }
    report.seconds = start.elapsed().as_secs_f64();
    report.done = true;
    report.write(dir);
}

/// Run one file (an input, or a `.recipe`) once.
fn replay_worker(file: &Path, dir: &Path) {
    let wd = Workdir::new(dir);
    let mut report = Report::default();
    let ext = file
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let (case, ext, input) = if ext == "recipe" {
        let case: Case = serde_json::from_slice(&std::fs::read(file).unwrap())
            .unwrap_or_else(|e| panic!("{}: not a recipe: {e}", file.display()));
        let seeds = seeds(case.target);
        let Some(s) = seeds.iter().find(|s| s.name == case.seed) else {
            report.skipped = Some(format!("its seed {} is not here", case.seed));
            report.done = true;
            report.write(dir);
            return;
        };
        let input = build(s, case.json_chunk, &case.mutations);
        (case.clone(), s.ext.clone(), input)
    } else {
        let Some(target) = Target::for_extension(&ext) else {
            report.skipped = Some(format!("no target reads .{ext}"));
            report.done = true;
            report.write(dir);
            return;
        };
        let case = Case {
            target,
            seed: file.display().to_string(),
            json_chunk: false,
            mutations: Vec::new(),
        };
        (case, ext, std::fs::read(file).unwrap())
    };
    report.cases = 1;
    if let Err(p) = run_input(case.target, &ext, &input, &case, &wd) {
        let kind = if p.guarded { "guarded panic" } else { "panic" };
        let f = save_finding(dir, "replay", &ext, &input, &case, kind, &p);
        report.findings.push(f);
    }
    report.done = true;
    report.write(dir);
}

/// The worker: runs only when a parent starts this binary for it.
#[test]
#[ignore = "started by the fuzz tests in a child process"]
fn worker() {
    let Ok(mode) = std::env::var("TANGENT_FUZZ_WORKER") else {
        return;
    };
    let dir = PathBuf::from(std::env::var("TANGENT_FUZZ_WORKER_DIR").unwrap());
    if mode == "seeds" {
        // Write every seed out, to look at or to make a regression input from by hand.
        for target in [Target::Gltf, Target::Bvh, Target::Settings] {
            for s in seeds(target) {
                let name = s.name.replace([':', '/'], "_");
                let name = if name.ends_with(&format!(".{}", s.ext)) {
                    name
                } else {
                    format!("{name}.{}", s.ext)
                };
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join(name), &s.bytes).unwrap();
            }
        }
        return;
    }
    quiet_panics();
    if mode == "replay" {
        replay_worker(
            Path::new(&std::env::var("TANGENT_FUZZ_WORKER_FILE").unwrap()),
            &dir,
        );
        return;
    }
    let target = Target::parse(&mode).unwrap();
    let seed: u64 = std::env::var("TANGENT_FUZZ_WORKER_SEED")
        .unwrap()
        .parse()
        .unwrap();
    let seconds: f64 = std::env::var("TANGENT_FUZZ_WORKER_SECONDS")
        .unwrap()
        .parse()
        .unwrap();
    let tag = std::env::var("TANGENT_FUZZ_WORKER_TAG").unwrap_or_default();
    fuzz_worker(target, &dir, seed, seconds, &tag);
}

// ---------------------------------------------------------------------------------------------
// The parent: starting and watching workers

fn env_f64(name: &str, default: f64) -> f64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v}: not a number of seconds")),
        Err(_) => default,
    }
}

fn base_seed() -> u64 {
    match std::env::var("TANGENT_FUZZ_SEED") {
        Ok(v) if v.trim() == "random" => {
            let s = SystemTime::now()
                .duration_since(SystemTime::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64;
            eprintln!("fuzz: TANGENT_FUZZ_SEED=random drew {s}");
            s
        }
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("TANGENT_FUZZ_SEED={v}: not a u64 or 'random'")),
        Err(_) => DEFAULT_SEED,
    }
}

/// How a worker ended.
enum End {
    /// Exited by itself; the status.
    Exited(ExitStatus),
    /// Killed after no case started for this long.
    Hung(Duration),
}

/// Start this test binary's `fuzz::worker` with `env`, its output in `dir`, its address space
/// limited to [`MEMORY`] and no core file; wait for it, killing it when `current.recipe` (or
/// the start, before the first case) is older than `case_limit`.
fn run_worker(dir: &Path, env: &[(&str, String)], case_limit: Duration) -> End {
    std::fs::create_dir_all(dir).unwrap();
    // This very binary: /proc/self/exe still runs it when a rebuild has replaced the file.
    let exe = Path::new("/proc/self/exe");
    let exe = if exe.exists() {
        exe.to_path_buf()
    } else {
        std::env::current_exe().unwrap()
    };
    let mut cmd = Command::new(exe);
    cmd.args([
        "fuzz::worker",
        "--exact",
        "--ignored",
        "--nocapture",
        "--test-threads=1",
        "-q",
    ])
    .env("RUST_BACKTRACE", "0")
    .stdin(Stdio::null())
    .stdout(std::fs::File::create(dir.join("stdout.txt")).unwrap())
    .stderr(std::fs::File::create(dir.join("stderr.txt")).unwrap());
    for (k, v) in env {
        cmd.env(k, v);
    }
    unsafe {
        cmd.pre_exec(|| {
            for (res, lim) in [(libc::RLIMIT_AS, MEMORY), (libc::RLIMIT_CORE, 0)] {
                let l = libc::rlimit {
                    rlim_cur: lim,
                    rlim_max: lim,
                };
                if libc::setrlimit(res, &l) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().expect("start a fuzz worker");
    let started = SystemTime::now();
    let beat = dir.join("current.recipe");
    loop {
        if let Some(status) = child.try_wait().expect("wait for a fuzz worker") {
            return End::Exited(status);
        }
        let last = std::fs::metadata(&beat)
            .and_then(|m| m.modified())
            .map_or(started, |m| m.max(started));
        let idle = SystemTime::now().duration_since(last).unwrap_or_default();
        if idle > case_limit {
            let _ = child.kill();
            let _ = child.wait();
            return End::Hung(idle);
        }
        std::thread::sleep(Duration::from_millis(25));
    }
}

/// What a worker's death looks like: the last lines of its stderr, numbers as N (so that the
/// same failure with another size is one finding).
fn death_signature(dir: &Path, status: Option<ExitStatus>) -> (String, String) {
    use std::os::unix::process::ExitStatusExt;
    let err = std::fs::read_to_string(dir.join("stderr.txt")).unwrap_or_default();
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("running ") && !l.starts_with("note:"))
        .collect();
    let tail = lines[lines.len().saturating_sub(3)..].join(" | ");
    let how = match status {
        Some(s) => match (s.code(), s.signal()) {
            (Some(c), _) => format!("exit {c}"),
            (None, Some(sig)) => format!("signal {sig}"),
            _ => "ended".into(),
        },
        None => "killed (hang)".into(),
    };
    let message = format!("{how}: {tail}");
    let sig: String = message
        .split(|c: char| c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join("N");
    (message, sig)
}

/// Fuzz `target` for its share of `TANGENT_FUZZ_SECONDS`; fail listing every finding.
fn fuzz(target: Target) {
    let total = env_f64("TANGENT_FUZZ_SECONDS", 60.0);
    if total <= 0.0 {
        eprintln!("fuzz {}: off (TANGENT_FUZZ_SECONDS={total})", target.name());
        return;
    }
    let budget = Duration::from_secs_f64(total * target.share());
    let case_limit = Duration::from_secs_f64(env_f64("TANGENT_FUZZ_CASE_SECONDS", 30.0));
    if let Some((message, _)) = fuzz_for(target, budget, case_limit, base_seed()) {
        panic!("{message}");
    }
}

/// Fuzz `target` for `budget`; with findings, the failure message and the findings (their
/// folder kept).
fn fuzz_for(
    target: Target,
    budget: Duration,
    case_limit: Duration,
    base: u64,
) -> Option<(String, Vec<Finding>)> {
    let root = tempfile::Builder::new()
        .prefix(&format!("tangent-fuzz-{}-", target.name()))
        .tempdir()
        .unwrap();
    let start = Instant::now();
    let mut findings: Vec<Finding> = Vec::new();
    let mut deaths: HashMap<String, usize> = HashMap::new();
    let mut total_cases = 0u64;
    let mut worker_seconds = 0.0;
    let mut per_seed: Vec<(String, u64, f64)> = Vec::new();
    let mut slow: Vec<(f64, Case)> = Vec::new();
    let mut outcomes: HashMap<String, u64> = HashMap::new();
    let mut restart = 0u64;
    while restart == 0 || start.elapsed() + Duration::from_secs(1) < budget {
        let left = budget
            .saturating_sub(start.elapsed())
            .max(Duration::from_millis(500));
        let seed = base
            ^ (target as u64 + 1).wrapping_mul(0x1000_0000_01b3)
            ^ restart.wrapping_mul(0x9e37_79b9);
        let dir = root.path().join(format!("run{restart}"));
        let tag = format!("r{restart}");
        let end = run_worker(
            &dir,
            &[
                ("TANGENT_FUZZ_WORKER", target.name().into()),
                ("TANGENT_FUZZ_WORKER_DIR", dir.display().to_string()),
                ("TANGENT_FUZZ_WORKER_SEED", seed.to_string()),
                (
                    "TANGENT_FUZZ_WORKER_SECONDS",
                    left.as_secs_f64().to_string(),
                ),
                ("TANGENT_FUZZ_WORKER_TAG", tag.clone()),
            ],
            case_limit,
        );
        let report = Report::read(&dir).unwrap_or_default();
        total_cases += report.cases;
        worker_seconds += report.seconds;
        for (name, n, s) in &report.per_seed {
            match per_seed.iter_mut().find(|p| &p.0 == name) {
                Some(p) => {
                    p.1 += n;
                    p.2 += s;
                }
                None => per_seed.push((name.clone(), *n, *s)),
            }
        }
        slow.extend(report.slow.iter().cloned());
        for (k, v) in &report.outcomes {
            *outcomes.entry(k.clone()).or_default() += v;
        }
        for f in report.findings {
            match findings
                .iter_mut()
                .find(|g| g.kind == f.kind && g.location == f.location)
            {
                Some(g) => g.hits += f.hits,
                None => findings.push(f),
            }
        }
        let died = match &end {
            End::Exited(s) if s.success() && report.done => None,
            End::Exited(s) => Some((Some(*s), "abort")),
            End::Hung(_) => Some((None, "hang")),
        };
        if let Some((status, kind)) = died {
            let (message, sig) = death_signature(&dir, status);
            let case: Option<Case> = std::fs::read(dir.join("current.recipe"))
                .ok()
                .and_then(|b| serde_json::from_slice(&b).ok());
            let input = std::fs::read(dir.join("current.input")).unwrap_or_default();
            if let Some(&i) = deaths.get(&sig) {
                findings[i].hits += 1;
            } else if let Some(case) = case {
                let ext = seeds_ext(&case);
                let p = Panic {
                    message,
                    location: String::new(),
                    guarded: false,
                };
                let mut f = save_finding(
                    &dir,
                    &format!("{tag}-{}-{kind}", target.name()),
                    &ext,
                    &input,
                    &case,
                    kind,
                    &p,
                );
                f.location = sig.clone();
                // (A hang is not shrunk: each try would take the whole case limit.)
                let f = if kind == "hang" {
                    f
                } else {
                    shrink_death(
                        f,
                        &root.path().join(format!("shrink{restart}")),
                        case_limit,
                        &sig,
                    )
                };
                deaths.insert(sig, findings.len());
                findings.push(f);
            } else {
                panic!(
                    "fuzz {}: the worker died before its first case: {message}",
                    target.name()
                );
            }
        }
        restart += 1;
        if restart > 50 {
            break;
        }
    }
    let took = start.elapsed().as_secs_f64();
    per_seed.sort_by(|a, b| b.2.total_cmp(&a.2));
    let seeds_line: Vec<String> = per_seed
        .iter()
        .filter(|p| p.1 > 0)
        .map(|(n, c, s)| format!("{n} {c} ({:.1} ms)", 1000.0 * s / *c as f64))
        .collect();
    eprintln!(
        "fuzz {}: {total_cases} cases in {took:.1} s ({:.0}/s; worker time {worker_seconds:.1} s, {} restart(s)), seed {base}, {} finding(s)\n  per seed: {}",
        target.name(),
        total_cases as f64 / took.max(1e-9),
        restart - 1,
        findings.len(),
        seeds_line.join(", ")
    );
    let mut outcomes: Vec<(String, u64)> = outcomes.into_iter().collect();
    outcomes.sort_by_key(|o| std::cmp::Reverse(o.1));
    let top: Vec<String> = outcomes
        .iter()
        .take(12)
        .map(|(k, n)| format!("{n} {k}"))
        .collect();
    eprintln!("  outcomes: {}", top.join(" | "));
    for (s, c) in &slow {
        eprintln!(
            "  slow case ({s:.1} s): {}",
            serde_json::to_string(c).unwrap()
        );
    }
    if findings.is_empty() {
        return None;
    }
    let kept = root.keep();
    let mut msg = format!(
        "fuzz {}: {} finding(s) in {total_cases} cases (seed {base}); inputs and recipes in {}\n",
        target.name(),
        findings.len(),
        kept.display()
    );
    for f in &findings {
        let at = if f.kind.ends_with("panic") {
            format!(" at {}", f.location)
        } else {
            String::new()
        };
        msg.push_str(&format!(
            "- {}{at} ({} hit(s)): {}\n  input {} ({} bytes): seed {}, {} mutation(s) {}\n",
            f.kind,
            f.hits,
            f.message.lines().next().unwrap_or(""),
            f.input.display(),
            f.input_bytes,
            f.case.seed,
            if f.case.json_chunk && seeds_ext(&f.case) == "glb" {
                "on the JSON chunk"
            } else {
                "on the file"
            },
            serde_json::to_string(&f.case.mutations).unwrap()
        ));
    }
    Some((msg, findings))
}

/// The extension of a case's seed (from its name).
fn seeds_ext(case: &Case) -> String {
    Path::new(&case.seed)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_else(|| "bin".into())
}

/// Drop the mutations of a case that killed its worker, one at a time, while the case still
/// kills a replaying worker the same way; the finding then names the shorter recipe.
fn shrink_death(mut f: Finding, dir: &Path, case_limit: Duration, sig: &str) -> Finding {
    let deadline = Instant::now() + Duration::from_secs(20);
    let stem = f.input.file_stem().unwrap().to_string_lossy().into_owned();
    let shrunk = f.input.with_file_name(format!("{stem}-shrunk"));
    let mut case = f.case.clone();
    let mut i = 0;
    while i < case.mutations.len() && case.mutations.len() > 1 && Instant::now() < deadline {
        let mut c = case.clone();
        c.mutations.remove(i);
        let d = dir.join(format!("try{i}-{}", case.mutations.len()));
        std::fs::create_dir_all(&d).unwrap();
        let recipe = d.join("case.recipe");
        std::fs::write(&recipe, serde_json::to_vec_pretty(&c).unwrap()).unwrap();
        let end = run_worker(
            &d,
            &[
                ("TANGENT_FUZZ_WORKER", "replay".into()),
                ("TANGENT_FUZZ_WORKER_DIR", d.display().to_string()),
                ("TANGENT_FUZZ_WORKER_FILE", recipe.display().to_string()),
            ],
            case_limit,
        );
        let status = match end {
            End::Exited(s) if s.success() => {
                i += 1;
                continue;
            }
            End::Exited(s) => Some(s),
            End::Hung(_) => None,
        };
        if death_signature(&d, status).1 == sig {
            case = c;
            f.message = death_signature(&d, status).0;
            let input = std::fs::read(d.join("current.input")).unwrap_or_default();
            let path = shrunk.with_extension(seeds_ext(&case));
            std::fs::write(&path, &input).unwrap();
            std::fs::write(
                shrunk.with_extension("recipe"),
                serde_json::to_vec_pretty(&case).unwrap(),
            )
            .unwrap();
            f.input = path;
            f.input_bytes = input.len();
        } else {
            i += 1;
        }
    }
    f.case = case;
    f
}

/// The harness finds, keeps and reports each way a parser can fail: a panic (shrunk), an
/// abort, an allocation over the limit and a hang (each from a worker that dies, restarted).
#[test]
fn harness_reports_every_failure() {
    let (message, findings) = fuzz_for(
        Target::SelfTest,
        Duration::from_secs(6),
        Duration::from_secs(2),
        DEFAULT_SEED,
    )
    .expect("the self-test parser fails");
    let kinds = |k: &str, text: &str| {
        findings
            .iter()
            .filter(|f| f.kind == k && f.message.contains(text))
            .count()
    };
    assert_eq!(
        kinds("panic", "the self-test parser panics"),
        1,
        "{message}"
    );
    assert_eq!(kinds("abort", "signal 6"), 2, "{message}");
    assert_eq!(kinds("abort", "memory allocation of"), 1, "{message}");
    assert!(
        findings
            .iter()
            .all(|f| f.hits >= 1 && !f.case.mutations.is_empty()),
        "{message}"
    );
    assert_eq!(kinds("hang", ""), 1, "{message}");
    for f in &findings {
        let input = std::fs::read(&f.input).unwrap();
        assert_eq!(input.len(), f.input_bytes);
        // Shrunk to the one mutation that matters.
        assert_eq!(f.case.mutations.len(), 1, "{message}");
        let word = f.case.mutations[0].clone();
        assert!(
            matches!(&word, Mutation::Insert { text, .. } if input.windows(text.len()).any(|w| w == text.as_bytes())),
            "{message}"
        );
    }
    let _ = std::fs::remove_dir_all(findings[0].input.ancestors().nth(3).unwrap());
}

#[test]
fn gltf_loader() {
    fuzz(Target::Gltf);
}

#[test]
fn bvh_loader() {
    fuzz(Target::Bvh);
}

#[test]
fn settings_parser() {
    fuzz(Target::Settings);
}

/// Every file in `tests/hostile/regressions/` (an input, or a `.recipe`) returns without a
/// panic or an abort, each in its own worker.
#[test]
fn regressions() {
    let folder = workspace().join("tests/hostile/regressions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.is_file()
                && !p
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with('.'))
        })
        .filter(|p| p.extension().is_some_and(|e| e != "md" && e != "txt"))
        .collect();
    files.sort();
    let root = tempfile::Builder::new()
        .prefix("tangent-fuzz-regressions-")
        .tempdir()
        .unwrap();
    let mut failures = Vec::new();
    for (i, file) in files.iter().enumerate() {
        let dir = root.path().join(format!("file{i}"));
        let end = run_worker(
            &dir,
            &[
                ("TANGENT_FUZZ_WORKER", "replay".into()),
                ("TANGENT_FUZZ_WORKER_DIR", dir.display().to_string()),
                ("TANGENT_FUZZ_WORKER_FILE", file.display().to_string()),
            ],
            Duration::from_secs_f64(env_f64("TANGENT_FUZZ_CASE_SECONDS", 30.0)),
        );
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let report = Report::read(&dir).unwrap_or_default();
        match end {
            End::Exited(s) if s.success() && report.done => {
                if let Some(why) = report.skipped {
                    eprintln!("regression {name}: skipped: {why}");
                } else if let Some(f) = report.findings.first() {
                    failures.push(format!(
                        "{name}: {} at {}: {}",
                        f.kind, f.location, f.message
                    ));
                }
            }
            End::Exited(s) => {
                failures.push(format!("{name}: {}", death_signature(&dir, Some(s)).0))
            }
            End::Hung(t) => failures.push(format!("{name}: no answer after {t:?}")),
        }
    }
    eprintln!(
        "fuzz regressions: {} file(s), {} failing",
        files.len(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "regression inputs that still fail:\n{}",
        failures.join("\n")
    );
}
