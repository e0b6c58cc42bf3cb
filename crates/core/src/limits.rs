//! The limits Tangent enforces on what it reads and on what its settings ask for, in one place.
//!
//! Every size read from a file or a setting is checked against these before anything of that
//! size is allocated, so a hostile or broken file is refused with a message that names the
//! limit instead of exhausting memory or time. They are far above any real character or take,
//! and each message says how to raise one: the constants here, then rebuild.
//!
//! The README lists them (`Limits`); `tests/hostile` checks that each is enforced.

/// Largest input file read whole (glTF, GLB, BVH, external buffers, images), bytes: 1 GiB.
pub const FILE_BYTES: u64 = 1 << 30;
/// Largest settings preset, bone map or session file, bytes: 16 MiB.
pub const TEXT_FILE_BYTES: u64 = 16 << 20;
/// Bytes of the base-colour images of all materials together (each material keeps a copy).
pub const TEXTURE_BYTES: u64 = 256 << 20;
/// Frames of a scene's clip (the source's motion, and so the copy's). A long take is solved in
/// windows ([`crate::retarget::windows`]): the whole clip holds only its clips, the solution
/// and per-frame measures (a few KB a frame; see docs/benchmarks.md), so 100,000 frames (28
/// minutes at 60 fps) stay within about 1 GB plus the windows in flight. The editor still
/// solves a clip whole, so there [`PAIR_FRAMES`] bounds it (about 6,000 frames at the paper's
/// density).
pub const SCENE_FRAMES: usize = 100_000;
/// Frames of one window of a long take (`windows.frames`): a window holds its problem, about
/// 225 KB a frame at the paper's density, one per thread.
pub const WINDOW_FRAMES: usize = 2_000;
/// Joints in one skeleton (glTF skin joints and the nodes between them, or BVH joints and end
/// sites). Skinned vertices store joint indices as `u16`, so this must stay below 65,536.
pub const JOINTS: usize = 4096;
/// Nodes in one glTF file.
pub const NODES: usize = 200_000;
/// Frames in one clip.
pub const FRAMES: usize = 1_000_000;
/// Joint-frames in one clip (frames × joints): each costs 28 bytes, so 1.4 GB at the limit.
pub const JOINT_FRAMES: usize = 50_000_000;
/// Values in a BVH's motion section (frames × channels).
pub const BVH_VALUES: usize = 300_000_000;
/// Length of one clip, seconds (glTF key times span at most this).
pub const CLIP_SECONDS: f64 = 4.0 * 3600.0;
/// Vertices in one character, all meshes together.
pub const VERTICES: usize = 4_000_000;
/// Vertices decoded for one character: primitives that share one vertex buffer each decode
/// it whole before keeping the vertices they use.
pub const DECODED_VERTICES: usize = 16 * VERTICES;
/// Triangles in one character, all meshes together.
pub const TRIANGLES: usize = 8_000_000;
/// Sensors per bone (`l_count × phi_count`): 16 × the paper's 4 × 4; pair selection at 24 × 24
/// took 15 s and 900 MB on the built-in scene.
pub const SENSORS_PER_BONE: usize = 256;
/// Values of `l` or of `φ` per bone.
pub const SENSOR_STEPS: u32 = 256;
/// Targets per observation sensor per target part (`L`).
pub const TARGETS_PER_PART: u32 = 1000;
/// Pair-frames in one problem (pairs × frames): 17 bytes each in the problem, more in the
/// field and measures; 60 M is about 20× the paper density on a 300-frame clip.
pub const PAIR_FRAMES: usize = 60_000_000;
/// Solver iterations in one run.
pub const ITERATIONS: usize = 100_000;
/// L-BFGS memory (correction pairs).
pub const LBFGS_MEMORY: usize = 256;
/// Width or height of a rendered image, pixels.
pub const IMAGE_SIDE: u32 = 8192;
/// Playback speed, times real time.
pub const PLAYBACK_SPEED: f32 = 16.0;

/// How to raise a limit, for the end of every message that cites one.
pub const HOW_TO_RAISE: &str = "limits are in crates/core/src/limits.rs";
