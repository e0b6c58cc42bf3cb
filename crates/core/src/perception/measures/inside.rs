//! The inside test: the generalized winding number of a triangle soup, with a bounding-volume
//! hierarchy and a far-field (dipole) approximation to make it fast.
//!
//! # Why the winding number and not ray parity
//! Penetration asks whether an arm vertex lies inside "the rest of the body": the body mesh with
//! that arm's triangles taken away. That surface is **open** where the arm was cut off (a hole
//! of about the arm's cross-section at the shoulder), and a real character file may carry other
//! open pieces (eyelashes, a mouth bag). Ray parity is exact on closed meshes but one ray that
//! leaves through the hole, or grazes an edge, flips the answer outright.
//!
//! The generalized winding number `w(q) = Σ_t Ω_t(q) / 4π` (Jacobson, Kavan, Sorkine-Hornung
//! 2013) is 1 inside and 0 outside a closed, outward-wound surface, and degrades *gracefully*
//! on an open one: a hole of radius `ρ` seen from a point at distance `z` on its axis moves `w`
//! by only `(1 − z/√(z²+ρ²))/2` — 0.5 in the plane of the hole, 0.15 at `z = ρ`. So
//! thresholding at 0.5 is right everywhere except within a fraction of the hole's radius of it,
//! and the measure skips the arm vertices near the cut (see
//! [`super::penetration::PenetrationSettings::cut_margin`]). There is no watertightness issue:
//! every triangle contributes a continuous solid angle, no ray has to hit an edge exactly.
//!
//! # Speed
//! The direct sum costs one solid angle per triangle per query. [`WindingTree`] follows Barill,
//! Dickson, Schmidt, Levin, Jacobson, "Fast winding numbers for soups and clouds" (SIGGRAPH 2018)
//! to second order: a node seen from farther than `β` times its radius contributes its Taylor
//! expansion, the dipole `N·d/|d|³` (area-weighted normal sum `N`, `d` from the query to the
//! area-weighted centroid) plus the second-moment term `tr(M)/|d|³ − 3 dᵀMd/|d|⁵`; near nodes
//! are opened down to leaves, whose triangles are summed exactly (Van Oosterom–Strackee).
//! On the test box (`tests/measures.rs`, points through and around it, 1 mm from its faces)
//! the worst error is 0.022 at the β = 2 the penetration measure uses, 0.012 at β = 2.5 and
//! 0.003 at β = 4, each checked by the test; far under the 0.5 threshold.

use glam::Vec3A;

/// Triangles per leaf.
const LEAF: usize = 8;

/// The signed solid angle (steradians) that triangle `(a, b, c)` subtends at `q`: positive when
/// the triangle is counter-clockwise seen from the side away from `q`, so a closed surface wound
/// counter-clockwise from outside sums to 4π at an inside point. Van Oosterom & Strackee 1983.
#[inline]
pub fn solid_angle(q: Vec3A, a: Vec3A, b: Vec3A, c: Vec3A) -> f32 {
    let a = a - q;
    let b = b - q;
    let c = c - q;
    let la = a.length();
    let lb = b.length();
    let lc = c.length();
    let det = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * det.atan2(den)
}

/// The exact generalized winding number of `triangles` (indices into `positions`) at `q`:
/// 1 inside a closed outward-wound (counter-clockwise from outside) surface, 0 outside.
pub fn winding_number_exact(
    positions: &[glam::Vec3],
    triangles: &[[u32; 3]],
    q: glam::Vec3,
) -> f32 {
    let q = Vec3A::from(q);
    let mut s = 0.0f64;
    for t in triangles {
        let [a, b, c] = t.map(|i| Vec3A::from(positions[i as usize]));
        s += solid_angle(q, a, b, c) as f64;
    }
    (s / (4.0 * std::f64::consts::PI)) as f32
}

#[derive(Clone, Copy, Debug, Default)]
struct Node {
    /// Area-weighted centroid of the node's triangles.
    centre: Vec3A,
    /// Σ area · unit normal of the node's triangles (half the sum of the cross products).
    normal: Vec3A,
    /// Second moment `Σ area · n (x − centre)ᵀ` over the triangles' centroids `x` (the
    /// second-order far-field term), and its trace.
    m2: glam::Mat3A,
    m2_trace: f32,
    /// Total area.
    area: f32,
    /// Radius: an upper bound on the distance from `centre` to the node's vertices
    /// (exact at leaves), squared in `r2`.
    r: f32,
    r2: f32,
    /// Leaf (`count > 0`): the first of its `count` triangles. Inner (`count == 0`): the left
    /// child's index; `right` is the right child's. Children come after their parent.
    first: u32,
    count: u32,
    right: u32,
}

/// A bounding-volume hierarchy over a triangle soup for fast winding numbers.
///
/// The hierarchy (which triangles go together) is built once; [`WindingTree::refit`] puts the
/// triangles of a deformed mesh (same triangles, moved vertices) into it in linear time. Skin
/// moves continuously, so a compact patch at rest stays compact when posed; the answers never
/// depend on the grouping, only the speed does.
#[derive(Clone, Debug, Default)]
pub struct WindingTree {
    nodes: Vec<Node>,
    /// Triangle corners, in leaf order.
    tris: Vec<[Vec3A; 3]>,
    /// For each entry of `tris`, the index of its triangle in the list it was built from.
    order: Vec<u32>,
    /// `β²`: a node farther than `β` radii is taken as a multipole.
    beta2: f32,
}

impl WindingTree {
    /// Build over `triangles` (indices into `positions`); `beta` is the far-field distance in
    /// node radii (2 to 4; larger is slower and more accurate).
    pub fn build(positions: &[glam::Vec3], triangles: &[[u32; 3]], beta: f32) -> WindingTree {
        let mut items: Vec<(Vec3A, u32)> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let [a, b, c] = t.map(|k| Vec3A::from(positions[k as usize]));
                ((a + b + c) / 3.0, i as u32)
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF + 2);
        if !items.is_empty() {
            split(&mut items, 0, &mut nodes);
        }
        let mut tree = WindingTree {
            nodes,
            tris: Vec::new(),
            order: items.iter().map(|i| i.1).collect(),
            beta2: beta * beta,
        };
        tree.refit(positions, triangles);
        tree
    }

    /// Put moved vertices into the tree: `triangles` must be the list the tree was built from;
    /// `positions` may be any deformation of the original ones.
    pub fn refit(&mut self, positions: &[glam::Vec3], triangles: &[[u32; 3]]) {
        self.tris.clear();
        self.tris.extend(
            self.order
                .iter()
                .map(|&i| triangles[i as usize].map(|k| Vec3A::from(positions[k as usize]))),
        );
        // Children have larger indices than their parents: fill from the back.
        for ni in (0..self.nodes.len()).rev() {
            let n = self.nodes[ni];
            let m = if n.count > 0 {
                let s = n.first as usize;
                leaf_moments(&self.tris[s..s + n.count as usize])
            } else {
                merge(&self.nodes[n.first as usize], &self.nodes[n.right as usize])
            };
            let node = &mut self.nodes[ni];
            node.centre = m.centre;
            node.normal = m.normal;
            node.m2 = m.m2;
            node.m2_trace = m.m2.x_axis.x + m.m2.y_axis.y + m.m2.z_axis.z;
            node.area = m.area;
            node.r = m.r;
            node.r2 = m.r * m.r;
        }
    }

    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// The (approximate) generalized winding number at `q`.
    pub fn winding_number(&self, q: glam::Vec3) -> f32 {
        if self.nodes.is_empty() {
            return 0.0;
        }
        let q = Vec3A::from(q);
        let mut sum = 0.0f32;
        let mut stack: [u32; 64] = [0; 64];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            let d = n.centre - q;
            let d2 = d.length_squared();
            if d2 > self.beta2 * n.r2 {
                sum += far_field(n, d, d2);
            } else if n.count > 0 {
                let s = n.first as usize;
                for t in &self.tris[s..s + n.count as usize] {
                    sum += solid_angle(q, t[0], t[1], t[2]);
                }
            } else if sp + 2 <= stack.len() {
                stack[sp] = n.first;
                stack[sp + 1] = n.right;
                sp += 2;
            } else {
                // Deeper than the stack (cannot happen with median splits of < 2^60 triangles).
                sum += far_field(n, d, d2.max(1e-30));
            }
        }
        sum / (4.0 * std::f32::consts::PI)
    }
}

/// The solid angle of node `n` seen from `q = centre − d` by its Taylor expansion to second
/// order: `N·d/|d|³ + tr(M)/|d|³ − 3 dᵀ M d / |d|⁵`.
#[inline]
fn far_field(n: &Node, d: Vec3A, d2: f32) -> f32 {
    let inv3 = 1.0 / (d2 * d2.sqrt());
    let md = n.m2 * d;
    (n.normal.dot(d) + n.m2_trace) * inv3 - 3.0 * d.dot(md) * inv3 / d2
}

/// Build the hierarchy over `items` (centroid, triangle) that start at entry `offset`: median
/// splits on the longest axis of the centroids' bounds. Returns the node's index.
fn split(items: &mut [(Vec3A, u32)], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let idx = nodes.len() as u32;
    nodes.push(Node {
        first: offset as u32,
        count: items.len() as u32,
        ..Default::default()
    });
    if items.len() <= LEAF {
        return idx;
    }
    let mut lo = Vec3A::splat(f32::INFINITY);
    let mut hi = Vec3A::splat(f32::NEG_INFINITY);
    for (c, _) in items.iter() {
        lo = lo.min(*c);
        hi = hi.max(*c);
    }
    let ext = hi - lo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| a.0[axis].total_cmp(&b.0[axis]));
    let (l, r) = items.split_at_mut(mid);
    let li = split(l, offset, nodes);
    let ri = split(r, offset + mid, nodes);
    let n = &mut nodes[idx as usize];
    n.first = li;
    n.right = ri;
    n.count = 0;
    idx
}

struct Moments {
    centre: Vec3A,
    normal: Vec3A,
    m2: glam::Mat3A,
    area: f32,
    r: f32,
}

/// Moments of a few triangles, directly.
fn leaf_moments(tris: &[[Vec3A; 3]]) -> Moments {
    let mut area = 0.0f32;
    let mut wc = Vec3A::ZERO;
    let mut normal = Vec3A::ZERO;
    let mut plain = Vec3A::ZERO;
    for t in tris {
        let c = (t[0] + t[1] + t[2]) / 3.0;
        let n = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]);
        let a = n.length();
        area += a;
        wc += c * a;
        normal += n;
        plain += c;
    }
    let centre = if area > 0.0 {
        wc / area
    } else {
        plain / tris.len().max(1) as f32
    };
    let mut r2 = 0.0f32;
    let mut m2 = glam::Mat3A::ZERO;
    for t in tris {
        for v in t {
            r2 = r2.max((*v - centre).length_squared());
        }
        // a·n (x − centre)ᵀ: column k is a·n times coordinate k of (x − centre).
        let an = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]);
        let o = (t[0] + t[1] + t[2]) / 3.0 - centre;
        m2 += glam::Mat3A::from_cols(an * o.x, an * o.y, an * o.z);
    }
    Moments {
        centre,
        normal,
        m2,
        area,
        r: r2.sqrt(),
    }
}

/// Moments of a node from its two children: the second moment moves to the new centre by
/// `M + N (c_child − c)ᵀ`; the radius is bounded by `|c_child − c| + r_child`.
fn merge(l: &Node, r: &Node) -> Moments {
    let area = l.area + r.area;
    let centre = if area > 0.0 {
        (l.centre * l.area + r.centre * r.area) / area
    } else {
        (l.centre + r.centre) * 0.5
    };
    let shift = |n: &Node| {
        let o = n.centre - centre;
        n.m2 + glam::Mat3A::from_cols(n.normal * o.x, n.normal * o.y, n.normal * o.z)
    };
    Moments {
        centre,
        normal: l.normal + r.normal,
        m2: shift(l) + shift(r),
        area,
        r: (l.centre.distance(centre) + l.r).max(r.centre.distance(centre) + r.r),
    }
}
