//! Authoring of the built-in motions (`assets/motions`): contact poses solved with IK on the
//! slim body, timed with eased curves, and refined on the skinned mesh until the touching
//! surfaces meet (a gap of 1–8 mm, nothing inside).
//!
//! - [`ik`]: two-bone IK, frame alignment, swing–twist;
//! - [`keys`]: keys and Hermite curves;
//! - [`contact`]: body parts as vertex sets and the signed gap between them;
//! - [`clips`]: the six motions.

pub mod clips;
pub mod contact;
pub mod ik;
pub mod keys;

use glam::{Affine3A, EulerRot, Quat, Vec3};
use tangent_core::rig::{fk, skinning, BoneMap, Character, Clip, ProfileBone};

/// Frames per second of every built-in motion.
pub const FPS: f32 = 30.0;

/// Euler angles `(yaw about Y, pitch about X, roll about Z)` to a rotation.
pub fn euler(e: Vec3) -> Quat {
    Quat::from_euler(EulerRot::YXZ, e.x, e.y, e.z)
}

/// Index 0 is the left side (+X), 1 the right.
pub const SIDES: [&str; 2] = ["l", "r"];

/// The slim body's rig, with what the authoring needs precomputed at rest.
pub struct Body {
    pub character: Character,
    pub map: BoneMap,
    pub root: usize,
    pub pelvis: usize,
    pub spine: [usize; 3],
    pub neck: usize,
    pub head: usize,
    pub clav: [usize; 2],
    pub upper: [usize; 2],
    pub fore: [usize; 2],
    pub hand: [usize; 2],
    pub thigh: [usize; 2],
    pub calf: [usize; 2],
    pub foot: [usize; 2],
    pub ball: [usize; 2],
    /// Per side: index, middle, ring, pinky, thumb; three joints each.
    pub fingers: [[[usize; 3]; 5]; 2],
    /// Per side and finger: the axis a positive curl turns about (rest, world = joint frame).
    pub curl_axis: [[Vec3; 5]; 2],
    /// Rest finger direction (wrist to middle knuckle) and palm normal of each hand.
    pub hand_f0: [Vec3; 2],
    pub hand_n0: [Vec3; 2],
    /// Rest offset from the wrist joint to the centre of the palm's surface.
    pub palm_off: [Vec3; 2],
    /// Rest hinge axes of the elbows and knees.
    pub arm_h0: [Vec3; 2],
    pub leg_h0: [Vec3; 2],
}

fn joint(c: &Character, name: &str) -> usize {
    c.skeleton
        .find(name)
        .unwrap_or_else(|| panic!("the authoring body has no joint {name}"))
}

impl Body {
    /// The rig of the slim body (a UE-style MakeHuman rig with fingers).
    pub fn new(character: Character) -> Body {
        let map = BoneMap::detect(&character.skeleton);
        let j = |n: &str| joint(&character, n);
        let side = |base: &str| [j(&format!("{base}_l")), j(&format!("{base}_r"))];
        let names = ["index", "middle", "ring", "pinky", "thumb"];
        let mut fingers = [[[0usize; 3]; 5]; 2];
        for (s, sfx) in SIDES.iter().enumerate() {
            for (k, n) in names.iter().enumerate() {
                for seg in 0..3 {
                    fingers[s][k][seg] = j(&format!("{n}_0{}_{sfx}", seg + 1));
                }
            }
        }
        let sk = &character.skeleton;
        let p = |i: usize| sk.rest_position(i);
        let mesh = &character.meshes[0];
        let (upper, fore, hand) = (side("upperarm"), side("lowerarm"), side("hand"));
        let (thigh, calf, foot) = (side("thigh"), side("calf"), side("foot"));
        let mut hand_f0 = [Vec3::ZERO; 2];
        let mut hand_n0 = [Vec3::ZERO; 2];
        let mut palm_off = [Vec3::ZERO; 2];
        let mut arm_h0 = [Vec3::ZERO; 2];
        let mut leg_h0 = [Vec3::ZERO; 2];
        let mut curl_axis = [[Vec3::ZERO; 5]; 2];
        for s in 0..2 {
            let h = p(hand[s]);
            let f = (p(fingers[s][1][0]) - h).normalize();
            let across = p(fingers[s][0][0]) - p(fingers[s][3][0]);
            let n = if s == 0 {
                f.cross(across)
            } else {
                across.cross(f)
            };
            let n = (n - f * n.dot(f)).normalize();
            hand_f0[s] = f;
            hand_n0[s] = n;
            // The palm's surface point: hand vertices near the line through the palm's middle
            // along the palm normal, the one furthest along it.
            let c = h + (p(fingers[s][1][0]) - h) * 0.5;
            let mut best = (f32::NEG_INFINITY, c);
            for v in 0..mesh.positions.len() {
                if mesh.dominant_joint(v) != hand[s] {
                    continue;
                }
                let q = mesh.positions[v] - c;
                let along = q.dot(n);
                if (q - n * along).length() < 0.015 && along > best.0 {
                    best = (along, mesh.positions[v]);
                }
            }
            palm_off[s] = best.1 - h;
            arm_h0[s] = (p(fore[s]) - p(upper[s])).cross(h - p(fore[s])).normalize();
            leg_h0[s] = (p(calf[s]) - p(thigh[s]))
                .cross(p(foot[s]) - p(calf[s]))
                .normalize();
            for k in 0..5 {
                let d = (p(fingers[s][k][1]) - p(fingers[s][k][0])).normalize();
                let axis = d.cross(n).normalize();
                // The thumb folds across the palm, about the finger direction more than
                // across it.
                curl_axis[s][k] = if k == 4 {
                    (axis + f * if s == 0 { 0.6 } else { -0.6 }).normalize()
                } else {
                    axis
                };
            }
        }
        Body {
            root: j("Root"),
            pelvis: j("pelvis"),
            spine: [j("spine_01"), j("spine_02"), j("spine_03")],
            neck: j("neck_01"),
            head: j("head"),
            clav: side("clavicle"),
            upper,
            fore,
            hand,
            thigh,
            calf,
            foot,
            ball: side("ball"),
            fingers,
            curl_axis,
            hand_f0,
            hand_n0,
            palm_off,
            arm_h0,
            leg_h0,
            map,
            character,
        }
    }

    pub fn rest(&self, j: usize) -> Vec3 {
        self.character.skeleton.rest_position(j)
    }

    /// The rest vertex of `part` furthest along `dir` among those `filter` accepts, with its
    /// rest normal: a point on the body's surface.
    pub fn surface_point(
        &self,
        part: &contact::Part,
        dir: Vec3,
        filter: impl Fn(Vec3) -> bool,
    ) -> (u32, Vec3, Vec3) {
        let mesh = &self.character.meshes[0];
        let mut best = (f32::NEG_INFINITY, 0u32);
        for &v in &part.verts {
            let q = mesh.positions[v as usize];
            if filter(q) && q.dot(dir) > best.0 {
                best = (q.dot(dir), v);
            }
        }
        let v = best.1 as usize;
        (best.1, mesh.positions[v], mesh.normals[v].normalize())
    }

    pub fn part(&self, name: &str) -> contact::Part {
        contact::part(&self.character, &self.map, name).expect("known part")
    }
}

/// Where the torso, head and shoulders are at one moment (rotations as [`euler`] angles,
/// radians, local to the parent).
#[derive(Clone, Copy, Debug, Default)]
pub struct Torso {
    /// Offset of the pelvis from its rest position (metres, world).
    pub pelvis: Vec3,
    pub pelvis_rot: Vec3,
    pub spine: [Vec3; 3],
    pub neck: Vec3,
    pub head: Vec3,
    pub clav: [Vec3; 2],
}

/// Where a foot goes: the ankle joint's world position, the foot's world rotation, and the
/// direction the knee points.
#[derive(Clone, Copy, Debug)]
pub struct LegGoal {
    pub ankle: Vec3,
    pub foot: Quat,
    pub pole: Vec3,
    /// Local rotation of the toes about X (radians; positive bends them up).
    pub toe: f32,
}

/// Where a hand goes: the centre of the palm's surface (world), the finger direction, the
/// palm normal, and the direction the elbow points.
#[derive(Clone, Copy, Debug)]
pub struct ArmGoal {
    pub palm: Vec3,
    pub fingers: Vec3,
    pub normal: Vec3,
    pub pole: Vec3,
}

/// Finger pose of one hand (radians per joint).
#[derive(Clone, Copy, Debug, Default)]
pub struct Fingers {
    /// Curl of the four fingers; the little finger curls a bit more.
    pub curl: f32,
    /// Extra curl of the outer joints.
    pub tip: f32,
    pub thumb: f32,
    /// Fan the fingers apart.
    pub spread: f32,
}

/// A pose being built: local rotations and translations, and the globals from them.
#[derive(Clone, Debug)]
pub struct Pose {
    pub rot: Vec<Quat>,
    pub trans: Vec<Vec3>,
    pub global: Vec<Affine3A>,
    pub grot: Vec<Quat>,
}

impl Pose {
    pub fn rest(body: &Body) -> Pose {
        let sk = &body.character.skeleton;
        let mut p = Pose {
            rot: sk.rest_local.iter().map(|t| t.rotation).collect(),
            trans: sk.rest_local.iter().map(|t| t.translation).collect(),
            global: vec![Affine3A::IDENTITY; sk.len()],
            grot: vec![Quat::IDENTITY; sk.len()],
        };
        p.fk(body);
        p
    }

    pub fn fk(&mut self, body: &Body) {
        let sk = &body.character.skeleton;
        fk::global_pose_into(sk, &self.rot, &self.trans, &mut self.global);
        for j in 0..sk.len() {
            self.grot[j] = match sk.parents[j] {
                Some(p) => self.grot[p] * self.rot[j],
                None => self.rot[j],
            };
        }
    }

    pub fn pos(&self, j: usize) -> Vec3 {
        self.global[j].translation.into()
    }

    /// Give joint `j` the global rotation `q` (its parent's global must be current); updates
    /// `j`'s own global rotation, not its descendants' (call [`Pose::fk`]).
    pub fn set_global(&mut self, body: &Body, j: usize, q: Quat) {
        let parent = body.character.skeleton.parents[j]
            .map(|p| self.grot[p])
            .unwrap_or(Quat::IDENTITY);
        self.rot[j] = (parent.inverse() * q).normalize();
        self.grot[j] = q;
    }

    /// Skinning matrices of this pose.
    pub fn skin(&self, body: &Body) -> Vec<Affine3A> {
        let sk = &body.character.skeleton;
        let mut s = vec![Affine3A::IDENTITY; sk.len()];
        fk::skin_matrices_into(sk, &self.global, &mut s);
        s
    }

    /// Skinned positions and normals of mesh 0.
    pub fn skinned(&self, body: &Body) -> (Vec<Vec3>, Vec<Vec3>) {
        skinning::skin_mesh(&body.character.meshes[0], &self.skin(body))
    }
}

impl Body {
    /// Pose the torso (pelvis, spine, neck, head, clavicles).
    pub fn apply_torso(&self, pose: &mut Pose, t: &Torso) {
        let sk = &self.character.skeleton;
        pose.trans[self.pelvis] = sk.rest_local[self.pelvis].translation + t.pelvis;
        pose.rot[self.pelvis] = euler(t.pelvis_rot);
        for k in 0..3 {
            pose.rot[self.spine[k]] = euler(t.spine[k]);
        }
        pose.rot[self.neck] = euler(t.neck);
        pose.rot[self.head] = euler(t.head);
        for s in 0..2 {
            pose.rot[self.clav[s]] = euler(t.clav[s]);
        }
        pose.fk(self);
    }

    /// Leg IK: thigh and calf by two-bone IK to the ankle goal, the foot to its rotation.
    /// Returns how far the ankle missed (metres).
    pub fn solve_leg(&self, pose: &mut Pose, s: usize, g: &LegGoal) -> f32 {
        let (hip0, knee0, ank0) = (
            self.rest(self.thigh[s]),
            self.rest(self.calf[s]),
            self.rest(self.foot[s]),
        );
        let hip = pose.pos(self.thigh[s]);
        let r = ik::two_bone(
            hip,
            knee0.distance(hip0),
            ank0.distance(knee0),
            g.ankle,
            g.pole,
        );
        let h0 = self.leg_h0[s];
        pose.set_global(
            self,
            self.thigh[s],
            ik::align(knee0 - hip0, h0, r.mid - hip, r.hinge),
        );
        pose.set_global(
            self,
            self.calf[s],
            ik::align(ank0 - knee0, h0, r.end - r.mid, r.hinge),
        );
        pose.set_global(self, self.foot[s], g.foot);
        pose.rot[self.ball[s]] = Quat::from_rotation_x(-g.toe);
        pose.fk(self);
        r.miss
    }

    /// The wrist's world position and hand rotation that put the palm at `g` (moved `push`
    /// metres along the palm normal).
    pub fn wrist_for(&self, s: usize, g: &ArmGoal, push: f32) -> (Vec3, Quat) {
        let rh = ik::align(self.hand_f0[s], self.hand_n0[s], g.fingers, g.normal);
        let n = (rh * self.hand_n0[s]).normalize();
        let palm = g.palm + n * push;
        (palm - rh * self.palm_off[s], rh)
    }

    /// Arm IK: upper arm and forearm by two-bone IK to the wrist, the forearm takes part of
    /// the hand's twist about its axis (so the wrist does not wring), the hand its rotation.
    /// Returns how far the wrist missed (metres).
    pub fn solve_arm(&self, pose: &mut Pose, s: usize, g: &ArmGoal, push: f32) -> f32 {
        let (sh0, el0, wr0) = (
            self.rest(self.upper[s]),
            self.rest(self.fore[s]),
            self.rest(self.hand[s]),
        );
        let (wrist, rh) = self.wrist_for(s, g, push);
        let sh = pose.pos(self.upper[s]);
        let r = ik::two_bone(sh, el0.distance(sh0), wr0.distance(el0), wrist, g.pole);
        let h0 = self.arm_h0[s];
        pose.set_global(
            self,
            self.upper[s],
            ik::align(el0 - sh0, h0, r.mid - sh, r.hinge),
        );
        let fore = ik::align(wr0 - el0, h0, r.end - r.mid, r.hinge);
        let axis = (wr0 - el0).normalize();
        let twist = ik::twist_angle(fore.inverse() * rh, axis);
        let fore = fore * Quat::from_axis_angle(axis, 0.6 * twist);
        pose.set_global(self, self.fore[s], fore);
        pose.set_global(self, self.hand[s], rh);
        pose.fk(self);
        r.miss
    }

    /// Finger curls (local rotations about each finger's curl axis).
    pub fn apply_fingers(&self, pose: &mut Pose, s: usize, f: &Fingers) {
        for k in 0..5 {
            let axis = self.curl_axis[s][k];
            let (base, mid, tip) = if k == 4 {
                (f.thumb * 0.5, f.thumb * 0.7, f.thumb * 0.6)
            } else {
                // The outer fingers curl more, less so in a flat hand.
                let extra = [0.0, 0.05, 0.1, 0.18][k] * keys::smooth((f.curl + 0.2) / 0.5);
                let c = f.curl + extra;
                (c * 0.8, c + f.tip * 0.5, c * 0.8 + f.tip)
            };
            let fan = if k == 4 {
                Quat::IDENTITY
            } else {
                // Fan about the palm normal: index one way, little finger the other.
                let a = [-1.0, -0.3, 0.4, 1.0][k] * f.spread * if s == 0 { 1.0 } else { -1.0 };
                Quat::from_axis_angle(self.hand_n0[s], a)
            };
            let j = self.fingers[s][k];
            pose.rot[j[0]] = fan * Quat::from_axis_angle(axis, base);
            pose.rot[j[1]] = Quat::from_axis_angle(axis, mid);
            pose.rot[j[2]] = Quat::from_axis_angle(axis, tip);
        }
    }
}

/// Where a hand goal's key lives: in a joint's frame or riding on a skin vertex.
#[derive(Clone, Copy, Debug)]
pub enum Anchor {
    Joint(usize),
    Vertex(u32),
}

/// A key of a hand's path: the palm at `palm` with fingers along `fingers` and the palm facing
/// `normal`, all written in the rest pose and carried by `anchor`; the elbow towards `pole`
/// (rest directions, carried by the chest).
#[derive(Clone, Copy, Debug)]
pub struct ArmKey {
    pub anchor: Anchor,
    /// What carries `fingers` and `normal` (often the anchor itself).
    pub dir_anchor: Anchor,
    pub palm: Vec3,
    pub fingers: Vec3,
    pub normal: Vec3,
    pub pole: Vec3,
}

impl Body {
    /// The transform that carries rest positions of `a` to the current pose.
    pub fn anchor_matrix(&self, pose: &Pose, skin: &[Affine3A], a: Anchor) -> Affine3A {
        match a {
            Anchor::Joint(j) => pose.global[j] * self.character.skeleton.inverse_bind[j],
            Anchor::Vertex(v) => {
                skinning::blended_matrix(&self.character.meshes[0], skin, v as usize)
            }
        }
    }

    /// An arm key in the world of `pose`.
    pub fn key_goal(&self, pose: &Pose, skin: &[Affine3A], k: &ArmKey) -> ArmGoal {
        let m = self.anchor_matrix(pose, skin, k.anchor);
        let d = self.anchor_matrix(pose, skin, k.dir_anchor);
        let chest = pose.grot[self.spine[2]];
        ArmGoal {
            palm: m.transform_point3(k.palm),
            fingers: d.transform_vector3(k.fingers).normalize(),
            normal: d.transform_vector3(k.normal).normalize(),
            pole: chest * k.pole,
        }
    }

    /// Goal at time `t` along `keys` (curves through the keys' world goals at this pose).
    pub fn keyed_goal(&self, pose: &Pose, keys: &[keys::Key<ArmKey>], t: f32) -> ArmGoal {
        let skin = pose.skin(self);
        let (i, _) = keys::segment(keys, t);
        let lo = i.saturating_sub(1);
        let hi = (i + 3).min(keys.len());
        let window = &keys[lo..hi];
        let world: Vec<ArmGoal> = window
            .iter()
            .map(|k| self.key_goal(pose, &skin, &k.v))
            .collect();
        let pick = |f: &dyn Fn(&ArmGoal) -> Vec3| -> Vec3 {
            let ks: Vec<keys::Key<Vec3>> = window
                .iter()
                .zip(&world)
                .map(|(k, g)| keys::Key {
                    t: k.t,
                    v: f(g),
                    stop: k.stop,
                })
                .collect();
            keys::eval(&ks, t)
        };
        let fingers = pick(&|g| g.fingers).normalize();
        let normal = pick(&|g| g.normal);
        ArmGoal {
            palm: pick(&|g| g.palm),
            fingers,
            normal: ik::perpendicular(fingers, normal),
            pole: pick(&|g| g.pole).normalize(),
        }
    }
}

/// A contact the motion means: frames `first..=last`, parts `a` and `b` (names of
/// [`contact::PART_NAMES`]); `a` is a hand.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct ContactSpan {
    pub frames: [usize; 2],
    pub a: String,
    pub b: String,
}

/// Signature of the per-frame parts of a motion.
pub type TorsoFn = Box<dyn Fn(f32) -> Torso>;
pub type LegsFn = Box<dyn Fn(f32, &Body, &Pose) -> [LegGoal; 2]>;
pub type ArmFn = Box<dyn Fn(f32, &Body, &Pose) -> ArmGoal>;
pub type FingersFn = Box<dyn Fn(f32) -> [Fingers; 2]>;

/// A motion as the authoring describes it.
pub struct Spec {
    pub name: &'static str,
    pub frames: usize,
    pub torso: TorsoFn,
    pub legs: LegsFn,
    pub arms: [ArmFn; 2],
    pub fingers: FingersFn,
    pub contacts: Vec<ContactSpan>,
    /// The hand goals ride on the other arm (solve the arms a few times in turn).
    pub coupled: bool,
}

/// Standing legs: feet planted at rest, knees forward and a little out.
pub fn planted_legs() -> LegsFn {
    Box::new(|_t, body, _pose| {
        [0, 1].map(|s| LegGoal {
            ankle: body.rest(body.foot[s]),
            foot: Quat::IDENTITY,
            pole: Vec3::new(if s == 0 { 0.15 } else { -0.15 }, 0.0, 1.0).normalize(),
            toe: 0.0,
        })
    })
}

/// The result of authoring one motion.
pub struct Authored {
    pub clip: Clip,
    pub contacts: Vec<ContactSpan>,
    /// Per contact span, the signed gaps (metres) measured at its first and last frame and
    /// the extremes over it.
    pub gaps: Vec<(f32, f32)>,
}

/// How close the touching surfaces are made to come (metres).
pub const GAP_AIM: f32 = 0.004;
pub const GAP_MIN: f32 = 0.001;
pub const GAP_MAX: f32 = 0.008;

impl Body {
    /// Pose frame `f` of `spec` with the palms pushed by `push` along their normals.
    pub fn pose_frame(&self, spec: &Spec, f: usize, push: [f32; 2]) -> Pose {
        let t = f as f32 / FPS;
        let mut pose = Pose::rest(self);
        self.apply_torso(&mut pose, &(spec.torso)(t));
        let legs = (spec.legs)(t, self, &pose);
        for s in 0..2 {
            self.solve_leg(&mut pose, s, &legs[s]);
        }
        let fingers = (spec.fingers)(t);
        for s in 0..2 {
            self.apply_fingers(&mut pose, s, &fingers[s]);
        }
        pose.fk(self);
        let passes = if spec.coupled { 5 } else { 1 };
        for _ in 0..passes {
            for s in 0..2 {
                let g = (spec.arms[s])(t, self, &pose);
                self.solve_arm(&mut pose, s, &g, push[s]);
            }
        }
        pose
    }

    /// Signed gap of contact `c` at `pose` (both directions for hand against hand).
    pub fn measure(&self, pose: &Pose, a: &contact::Part, b: &contact::Part) -> f32 {
        let (pos, nrm) = pose.skinned(self);
        let g = contact::gap(&pos, &nrm, a, b);
        if b.name.ends_with("_hand") {
            let h = contact::gap(&pos, &nrm, b, a);
            g.signed().min(h.signed())
        } else {
            g.signed()
        }
    }

    /// Author `spec`: refine the palm pushes at every contact frame until the gap is in
    /// [`GAP_MIN`, `GAP_MAX`], ease the pushes in and out around the contacts, and bake every
    /// frame into a clip.
    pub fn author(&self, spec: &Spec) -> Authored {
        let n = spec.frames;
        let mut push: Vec<[Option<f32>; 2]> = vec![[None; 2]; n];
        let mut gaps = Vec::new();
        for c in &spec.contacts {
            let a = self.part(&c.a);
            let b = self.part(&c.b);
            let sides: Vec<usize> = [("left_hand", 0), ("right_hand", 1)]
                .iter()
                .filter(|(nm, _)| c.a == *nm || c.b == *nm)
                .map(|(_, s)| *s)
                .collect();
            let share = 1.0 / sides.len() as f32;
            let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
            let mut carry = 0.0f32;
            for f in c.frames[0]..=c.frames[1] {
                let mut p = carry;
                let mut g = 0.0;
                for _ in 0..12 {
                    let mut pp = [0.0; 2];
                    for s in 0..2 {
                        pp[s] = push[f][s].unwrap_or(0.0);
                    }
                    for &s in &sides {
                        pp[s] = p;
                    }
                    let pose = self.pose_frame(spec, f, pp);
                    g = self.measure(&pose, &a, &b);
                    if (GAP_MIN + 0.0015..=GAP_MAX - 0.0015).contains(&g) {
                        break;
                    }
                    let step = if g > 0.05 { 0.05 } else { g - GAP_AIM };
                    p += step * share;
                }
                for &s in &sides {
                    push[f][s] = Some(p);
                }
                carry = p;
                lo = lo.min(g);
                hi = hi.max(g);
            }
            gaps.push((lo, hi));
        }
        let push = smooth_pushes(&push);
        let sk = &self.character.skeleton;
        let mut clip = Clip::rest(sk, n, FPS, spec.name);
        clip.animated_translation[self.pelvis] = true;
        for f in 0..n {
            let pose = self.pose_frame(spec, f, push[f]);
            clip.rotations_at_mut(f).copy_from_slice(&pose.rot);
            clip.translations_at_mut(f).copy_from_slice(&pose.trans);
        }
        Authored {
            clip,
            contacts: spec.contacts.clone(),
            gaps,
        }
    }
}

/// Frames over which a contact's palm push fades in and out.
const PUSH_FADE: f32 = 12.0;

/// Fill the frames between contacts: the pushes fade to 0 away from a contact, and blend
/// between two contacts of the same hand that are close.
fn smooth_pushes(push: &[[Option<f32>; 2]]) -> Vec<[f32; 2]> {
    let n = push.len();
    let mut out = vec![[0.0f32; 2]; n];
    for s in 0..2 {
        for f in 0..n {
            if let Some(p) = push[f][s] {
                out[f][s] = p;
                continue;
            }
            let left = (0..f).rev().find_map(|k| push[k][s].map(|p| (k, p)));
            let right = (f + 1..n).find_map(|k| push[k][s].map(|p| (k, p)));
            let fade = |d: usize| 1.0 - keys::smooth(d as f32 / PUSH_FADE);
            out[f][s] = match (left, right) {
                (Some((l, pl)), Some((r, pr))) if (r - l) as f32 <= 2.0 * PUSH_FADE => {
                    let x = keys::smooth((f - l) as f32 / (r - l) as f32);
                    pl + (pr - pl) * x
                }
                (l, r) => {
                    l.map(|(k, p)| p * fade(f - k)).unwrap_or(0.0)
                        + r.map(|(k, p)| p * fade(k - f)).unwrap_or(0.0)
                }
            };
        }
    }
    out
}

/// The profile bone helpers tests and tools share.
pub fn bone_per_joint(body: &Body) -> Vec<Option<ProfileBone>> {
    body.map.bone_per_joint(&body.character.skeleton)
}

/// What [`write_motions`] did for one motion.
pub struct Report {
    pub name: String,
    pub frames: usize,
    pub path: std::path::PathBuf,
    pub bytes: u64,
    pub contacts: Vec<ContactSpan>,
    /// Per contact, the smallest and largest signed gap over its frames (metres).
    pub gaps: Vec<(f32, f32)>,
}

/// Build motion `name` on `body`.
pub fn build(body: &Body, name: &str) -> Option<Authored> {
    clips::spec(body, name).map(|s| body.author(&s))
}

/// The contacts every built-in motion means, by name (what `contacts.json` holds).
pub fn contact_table(body: &Body) -> std::collections::BTreeMap<String, Vec<ContactSpan>> {
    clips::NAMES
        .iter()
        .map(|n| {
            let s = clips::spec(body, n).expect("built-in");
            (n.to_string(), s.contacts)
        })
        .collect()
}

/// Author the built-in motions (`only` empty: all of them) on the body at `body_path` and
/// write `<name>.glb` (the body with one animation named after the clip) and `contacts.json`
/// into `out`.
pub fn write_motions(
    body_path: &std::path::Path,
    out: &std::path::Path,
    only: &[String],
) -> Result<Vec<Report>, tangent_core::io::FileError> {
    use tangent_core::io::FileError;
    let character = tangent_core::io::gltf_import::load_gltf(body_path)?.character;
    let body = Body::new(character);
    std::fs::create_dir_all(out).map_err(|e| {
        FileError::new(
            out,
            tangent_core::io::FileErrorKind::CreateFolder(std::sync::Arc::new(e)),
        )
    })?;
    let mut reports = Vec::new();
    for name in clips::NAMES {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let a = build(&body, name).expect("built-in");
        let path = out.join(format!("{name}.glb"));
        tangent_core::io::glb_export::export_glb(
            &body.character,
            std::slice::from_ref(&a.clip),
            &path,
            &[body_path],
        )?;
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        reports.push(Report {
            name: name.to_string(),
            frames: a.clip.frame_count(),
            path,
            bytes,
            contacts: a.contacts,
            gaps: a.gaps,
        });
    }
    let table = contact_table(&body);
    let mut json = serde_json::to_string_pretty(&table)
        .map_err(|e| FileError::encode(out, "contacts as JSON", e))?;
    json.push('\n');
    tangent_core::io::write_atomic(&out.join("contacts.json"), json.as_bytes())?;
    Ok(reports)
}
