//! Detection from the hierarchy and the rest pose alone, when names do not give the long limb
//! bones (CesiumMan's COLLADA names, unnamed `joint_12`).

use super::names::is_end_site;
use super::*;

impl BoneMap {
    /// Detection from the hierarchy and the rest pose only (see the module documentation).
    pub fn detect_by_topology(skeleton: &Skeleton) -> BoneMap {
        let mut map = BoneMap::empty();
        map.convention = "topology".into();
        if skeleton.is_empty() {
            return map;
        }
        let tree = Tree::new(skeleton);
        let pos: Vec<Vec3> = (0..skeleton.len())
            .map(|j| skeleton.rest_position(j))
            .collect();
        let (min_y, max_y) = pos
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.y), b.max(p.y)));
        let height = (max_y - min_y).max(1e-6);
        // Lowest and highest Y of each joint's subtree.
        let mut lo: Vec<f32> = pos.iter().map(|p| p.y).collect();
        let mut hi = lo.clone();
        for j in (0..skeleton.len()).rev() {
            if let Some(p) = skeleton.parents[j] {
                lo[p] = lo[p].min(lo[j]);
                hi[p] = hi[p].max(hi[j]);
            }
        }
        let y = |j: usize| pos[j].y;
        let is_leg =
            |c: usize, j: usize| lo[c] < y(j) - 0.25 * height && hi[c] < y(j) + 0.1 * height;
        let is_spine =
            |c: usize, j: usize| hi[c] > y(j) + 0.25 * height && lo[c] > y(j) - 0.25 * height;

        // Hips: two legs and a spine among its children (or its pelvis child's children).
        let mut found: Option<(usize, Vec<usize>, usize)> = None;
        for j in 0..skeleton.len() {
            let kids = &tree.children[j];
            let spine = kids.iter().copied().find(|&c| is_spine(c, j));
            let Some(spine) = spine else { continue };
            let mut legs: Vec<usize> = kids.iter().copied().filter(|&c| is_leg(c, j)).collect();
            if legs.len() < 2 {
                for &c in kids {
                    let sub: Vec<usize> = tree.children[c]
                        .iter()
                        .copied()
                        .filter(|&g| is_leg(g, j))
                        .collect();
                    if sub.len() >= 2 {
                        legs = sub;
                        break;
                    }
                }
            }
            if legs.len() >= 2 {
                found = Some((j, legs, spine));
                break;
            }
        }
        let Some((hips, legs, spine_start)) = found else {
            return map;
        };
        map.set(Hips, Some(hips));
        let tiny = 0.02 * height;

        // Leg chains: follow the child reaching lowest, drop leading joints at the hips.
        let mut leg_chains: Vec<Vec<usize>> = legs
            .iter()
            .map(|&l| {
                let mut chain = tree.chain(l, |c| -lo[c]);
                while chain.len() > 1 && pos[chain[0]].distance(pos[hips]) < tiny {
                    chain.remove(0);
                }
                chain
            })
            .collect();
        // Keep the two longest-reaching legs.
        leg_chains.sort_by(|a, b| lo[*a.last().unwrap()].total_cmp(&lo[*b.last().unwrap()]));
        leg_chains.truncate(2);
        let leg_bones: Vec<[Option<usize>; 4]> =
            leg_chains.iter().map(|c| split_leg(c, &pos)).collect();
        // Facing: the feet point forward (default +Z, the glTF convention).
        let mut fwd = Vec3::ZERO;
        for b in &leg_bones {
            if let (Some(f), Some(t)) = (b[2], b[3]) {
                fwd += horizontal(pos[t] - pos[f]);
            }
        }
        let fwd = if fwd.length() > 1e-4 {
            fwd.normalize()
        } else {
            Vec3::Z
        };
        let left = Vec3::Y.cross(fwd);
        let lateral = |j: usize| (pos[j] - pos[hips]).dot(left);
        if leg_bones.len() == 2 {
            let (l, r) = if lateral(leg_chains[0][0]) >= lateral(leg_chains[1][0]) {
                (0, 1)
            } else {
                (1, 0)
            };
            for k in 0..4 {
                map.set(LEG_LEFT[k], leg_bones[l][k]);
                map.set(LEG_RIGHT[k], leg_bones[r][k]);
            }
        }

        // Spine: walk up to the joint two sideways chains (one per side) branch from.
        let lateral_reach = |c: usize, j: usize| -> f32 {
            // Largest signed sideways offset of c's subtree from j, by magnitude.
            let mut best = 0.0f32;
            let mut stack = vec![c];
            while let Some(k) = stack.pop() {
                let d = (pos[k] - pos[j]).dot(left);
                if d.abs() > best.abs() {
                    best = d;
                }
                stack.extend(tree.children[k].iter().copied());
            }
            best
        };
        let mut path = vec![spine_start];
        let mut branch = None;
        loop {
            let j = *path.last().unwrap();
            let kids = &tree.children[j];
            let reach: Vec<(usize, f32)> = kids.iter().map(|&c| (c, lateral_reach(c, j))).collect();
            let l = reach
                .iter()
                .filter(|(_, r)| *r > 0.1 * height)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let r = reach
                .iter()
                .filter(|(_, r)| *r < -0.1 * height)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let (Some(l), Some(r)) = (l, r) {
                branch = Some((j, l.0, r.0));
                break;
            }
            match kids
                .iter()
                .copied()
                .max_by(|a, b| hi[*a].total_cmp(&hi[*b]))
            {
                Some(c) => path.push(c),
                None => break,
            }
        }
        if let Some((chest, l_arm, r_arm)) = branch {
            assign_spine(&mut map, &path);
            for (start, bones) in [(l_arm, ARM_LEFT), (r_arm, ARM_RIGHT)] {
                let chain = tree.arm_chain(start, &pos);
                let mut chain = chain;
                while chain.len() > 1 && pos[chain[0]].distance(pos[chest]) < tiny {
                    chain.remove(0);
                }
                // An end site past the hand (Second Life's `lHand_End`) is not a hand.
                while chain.len() > 3
                    && chain.last().is_some_and(|&j| {
                        tree.children[j].is_empty() && is_end_site(&skeleton.names[j])
                    })
                {
                    chain.pop();
                }
                let b = split_arm(&chain, &pos);
                for k in 0..4 {
                    map.set(bones[k], b[k]);
                }
            }
            // Neck and head: the remaining child reaching highest.
            let head_start = tree.children[chest]
                .iter()
                .copied()
                .filter(|&c| c != l_arm && c != r_arm && hi[c] > y(chest))
                .max_by(|a, b| hi[*a].total_cmp(&hi[*b]));
            if let Some(h) = head_start {
                let chain = tree.chain(h, |c| hi[c]);
                match chain.len() {
                    1 => map.set(Head, Some(chain[0])),
                    _ => {
                        map.set(Neck, Some(chain[0]));
                        map.set(Head, Some(chain[1]));
                    }
                }
            }
        }
        map
    }
}

/// Thigh, shin, foot, toe from a leg chain (top first).
fn split_leg(chain: &[usize], pos: &[Vec3]) -> [Option<usize>; 4] {
    let g = |k: usize| chain.get(k).copied();
    match chain.len() {
        0..=4 => [g(0), g(1), g(2), g(3)],
        n => {
            // The foot: the first joint from the third on whose next segment is more
            // horizontal than vertical; the knee: the joint nearest mid-height between.
            let foot = (2..n - 1)
                .find(|&k| {
                    let d = pos[chain[k + 1]] - pos[chain[k]];
                    horizontal(d).length() > d.y.abs()
                })
                .unwrap_or(n - 2);
            let mid = 0.5 * (pos[chain[0]].y + pos[chain[foot]].y);
            let knee = (1..foot)
                .min_by(|a, b| {
                    (pos[chain[*a]].y - mid)
                        .abs()
                        .total_cmp(&(pos[chain[*b]].y - mid).abs())
                })
                .unwrap_or(1);
            [g(0), g(knee), g(foot), g(foot + 1)]
        }
    }
}

/// Shoulder, upper arm, forearm, hand from an arm chain (spine end first).
///
/// Three joints are upper arm, forearm, hand. Longer chains (a clavicle, twist joints, a
/// single-finger chain past the hand) are split where the forearm is closest to 0.85 of the
/// upper arm's length, the shoulder being the first joint when the upper arm is the second.
fn split_arm(chain: &[usize], pos: &[Vec3]) -> [Option<usize>; 4] {
    let g = |k: usize| chain.get(k).copied();
    let n = chain.len();
    if n <= 3 {
        return [None, g(0), g(1), g(2)];
    }
    let d = |a: usize, b: usize| pos[chain[a]].distance(pos[chain[b]]);
    let mut best = (f32::MAX, 1, 2, 3);
    for u in 0..2 {
        for e in u + 1..n {
            for h in e + 1..n {
                let upper = d(u, e).max(1e-6);
                let score = (d(e, h) - 0.85 * upper).abs() / upper;
                if score < best.0 {
                    best = (score, u, e, h);
                }
            }
        }
    }
    let (_, u, e, h) = best;
    [if u == 1 { g(0) } else { None }, g(u), g(e), g(h)]
}
