//! Do no harm on small cases with known answers: a contact out of the target's reach is given
//! up before the solve and one within reach is kept; a result that wrings the body is blended
//! back until its pose change is bounded, and one that does no harm is left alone.

use glam::{DAffine3, DMat3, DVec3};
use tangent_core::perception::measures::pose::pose_change_per_frame_deg;
use tangent_core::perception::measures::pose_change_deg;
use tangent_core::perception::BodyPart;
use tangent_core::retarget::do_no_harm::{check, DoNoHarm, Harm};
use tangent_core::retarget::kinematics::Rig;
use tangent_core::retarget::objective::{pair_flags, PairIndex, SolverSensor, SourcePair};
use tangent_core::retarget::problem::{
    apply_solution, build_problem, globals_clip, pose_sensors_clip, RetargetSettings,
};
use tangent_core::retarget::reach::{give_up_unreachable, LEEWAY, SLACK_ARM_RADII};
use tangent_core::retarget::run::{arm_parts, measure};
use tangent_core::retarget::scene::Scene;
use tangent_core::retarget::solver::solve;
use tangent_core::rig::ProfileBone;

fn sensor(dominant: usize) -> SolverSensor {
    SolverSensor {
        corners: [DVec3::ZERO; 3],
        joints: [[0; 8]; 3],
        weights: [[0.0; 8]; 3],
        barycentric: [1.0, 0.0, 0.0],
        rest_frame: DMat3::IDENTITY,
        dominant,
    }
}

/// A chain root (0, at the origin) → 1 (1 m up) → 2 (1.5 m up); sensor `a` on joint 2 at
/// 2 m up, sensor `b` on the root 1 m to the side. Turning joints 1 and 2 moves `a` relative
/// to `b` with levers 1.0 and 0.5 m (the root turns both together), so the reach is
/// `θ · LEEWAY · 1.5 m`; the pair lies √5 m apart.
#[test]
fn a_contact_beyond_the_reach_of_the_trust_region_is_given_up_and_one_within_it_kept() {
    let rig = Rig::new(
        vec![None, Some(0), Some(1)],
        vec![DVec3::ONE; 3],
        vec![DAffine3::IDENTITY; 3],
        vec![0, 1, 2],
        0,
    );
    let globals = [
        DAffine3::IDENTITY,
        DAffine3::from_translation(DVec3::new(0.0, 1.0, 0.0)),
        DAffine3::from_translation(DVec3::new(0.0, 1.5, 0.0)),
    ];
    let sensors = [sensor(2), sensor(0)];
    let pos = [DVec3::new(0.0, 2.0, 0.0), DVec3::new(1.0, 0.0, 0.0)];
    let pairs = [PairIndex { i: 0, j: 1 }, PairIndex { i: 0, j: 1 }];
    let (radius, theta) = (0.05, 0.2);
    let reach = theta * LEEWAY * 1.5;
    let slack = SLACK_ARM_RADII * radius;
    let distance = 5f64.sqrt();
    // Pair 0: the source has them touching (length 0): the gap is √5 m, past the reach.
    // Pair 1: the source holds them apart so that the gap is just inside the reach and its
    // slack: reachable.
    let kept_length = (distance - 0.99 * (reach + slack)) / radius;
    let source = [
        SourcePair {
            unit: [0.0; 3],
            length: 0.0,
        },
        SourcePair {
            unit: [0.0; 3],
            length: kept_length as f32,
        },
    ];
    let mut flags = [
        pair_flags::CONTACT,
        pair_flags::CONTACT | pair_flags::J_BEHIND_I,
    ];
    let given = give_up_unreachable(
        &rig, &sensors, &pairs, &globals, &pos, &source, &mut flags, radius, theta,
    );
    assert_eq!(flags[0], 0, "the unreachable contact is cleared");
    assert_eq!(
        flags[1],
        pair_flags::CONTACT | pair_flags::J_BEHIND_I,
        "the reachable one is kept, other bits untouched"
    );
    assert_eq!((given.pair_frames, given.contact_pair_frames), (1, 2));
    assert_eq!(given.frames, vec![(0, 1)]);
    assert!((given.worst_gap_cm as f64 - 100.0 * distance).abs() < 1e-3);
    assert!((given.worst_reach_cm as f64 - 100.0 * reach).abs() < 1e-3);
    let line = given.summary().expect("a note");
    assert!(
        line.contains("1 of 2") && line.contains("frames 0–0"),
        "{line}"
    );
    // Twice the trust radius reaches pair 0? Its gap (√5 m) is still past 0.9 m: given up.
    let mut flags = [pair_flags::CONTACT, pair_flags::CONTACT];
    let again = give_up_unreachable(
        &rig, &sensors, &pairs, &globals, &pos, &source, &mut flags, radius, 0.4,
    );
    assert_eq!(again.pair_frames, 1);
    // A radius wide enough reaches it: the gap within reach and slack.
    let mut flags = [pair_flags::CONTACT, pair_flags::CONTACT];
    let none = give_up_unreachable(
        &rig, &sensors, &pairs, &globals, &pos, &source, &mut flags, radius, 1.0,
    );
    assert_eq!(none.pair_frames, 0);
    assert_eq!(flags, [pair_flags::CONTACT; 2]);
    assert!(none.summary().is_none());
}

fn builtin(motion: &str, target: &str, frames: usize) -> Scene {
    let mut s = tangent_testkit::builtin_scene(motion, target);
    let cut = |c: &tangent_core::rig::Clip| {
        let mut c = c.clone();
        let j = c.joint_count;
        c.rotations.truncate(frames * j);
        c.translations.truncate(frames * j);
        c
    };
    s.copy = cut(&s.copy);
    s.source_clip = cut(&s.source_clip);
    s
}

/// On the built-in child, a hand told (falsely) that it touches every sensor it observes, at
/// every frame, cannot reach the far ones (the other foot, the back of the head) within the
/// trust region: those are given up, the near ones kept.
#[test]
fn on_a_real_body_far_contacts_are_given_up_and_near_ones_kept() {
    let s = builtin("builtin:hips", "builtin:child", 12);
    let settings = RetargetSettings::default();
    let prepared = build_problem(&s, &settings).unwrap();
    let p = &prepared.problem;
    let np = p.pairs.len();
    let mut source = p.source.clone();
    let mut flags = p.flags.clone();
    for (sp, fl) in source.iter_mut().zip(flags.iter_mut()) {
        sp.length = 0.0;
        *fl |= pair_flags::CONTACT;
    }
    // The copy's joints and posed sensors.
    let globals = globals_clip(&p.rig, &s.copy);
    let (pos, _) = pose_sensors_clip(&p.rig, &s.copy, &p.sensors);
    let given = give_up_unreachable(
        &p.rig,
        &p.sensors,
        &p.pairs,
        &globals,
        &pos,
        &source,
        &mut flags,
        p.target_radius,
        settings.trust_deg.to_radians(),
    );
    assert_eq!(given.contact_pair_frames, np * p.frames);
    assert!(
        given.pair_frames > 0 && given.pair_frames < given.contact_pair_frames,
        "some far contacts given up, near ones kept: {given:?}"
    );
    // What was kept is within reach: a kept pair is nearer on the copy than any given up at
    // the same frame, on average.
    let (mut near, mut far) = ((0.0, 0usize), (0.0, 0usize));
    let s_count = p.sensors.len();
    for f in 0..p.frames {
        for (k, pair) in p.pairs.iter().enumerate() {
            let d = pos[f * s_count + pair.i as usize].distance(pos[f * s_count + pair.j as usize]);
            if flags[f * np + k] & pair_flags::CONTACT != 0 {
                near = (near.0 + d, near.1 + 1);
            } else {
                far = (far.0 + d, far.1 + 1);
            }
        }
    }
    assert!(near.0 / (near.1 as f64) < far.0 / (far.1 as f64));
}

/// A result that turns the arms and the head by 40° over frames 25–34 does harm there (pose
/// change over the 10° bound): the check blends those frames back until every frame's pose
/// change is within the bound, and leaves the frames far from them alone. A real solve of the
/// same clip is mostly kept, and ends better than the copy.
#[test]
fn a_result_that_wrings_the_body_is_blended_back_until_pose_change_is_bounded() {
    let s = builtin("builtin:clap", "builtin:heavy", 60);
    let settings = RetargetSettings::default();
    let prepared = build_problem(&s, &settings).unwrap();
    let p = &prepared.problem;
    let vpf = p.rig.vars_per_frame();
    let bones = s.target_map.bone_per_joint(&s.target.skeleton);
    let part = |j: usize| bones[j].and_then(BodyPart::of);
    let upper: Vec<usize> = p
        .rig
        .var_joints
        .iter()
        .enumerate()
        .filter(|(_, &j)| {
            matches!(
                part(j),
                Some(BodyPart::LeftArm | BodyPart::RightArm | BodyPart::Head)
            )
        })
        .map(|(v, _)| v)
        .collect();
    let head = p
        .rig
        .var_of
        .get(s.target_map.get(ProfileBone::Head).unwrap())
        .copied()
        .flatten()
        .expect("the head turns");
    let mut x = vec![0.0; p.variable_count()];
    for f in 25..35 {
        for &v in &upper {
            x[f * vpf + 3 * v + 1] = 40f64.to_radians();
        }
    }
    let [_, parts] = arm_parts(&s);
    let rule = DoNoHarm::default();
    let per_frame = |c: &tangent_core::rig::Clip| {
        pose_change_per_frame_deg(&s.target.skeleton, &s.target_map, &s.copy, c)
    };
    let wrung = per_frame(&apply_solution(p, &s.copy, &x));
    assert!(wrung[30] > 12.0, "the test wrings frame 30: {}°", wrung[30]);
    let (checked, report) = check(&s, &prepared, &parts, &x, &rule);
    let clip = apply_solution(p, &s.copy, &checked);
    for (f, d) in per_frame(&clip).iter().enumerate() {
        assert!(
            *d <= rule.pose_deg + 1e-3,
            "frame {f}: {d}° after the check"
        );
    }
    assert!(report.whole_clip.is_none(), "{:?}", report.whole_clip);
    assert!(
        report
            .blended
            .iter()
            .any(|r| r.start <= 25 && r.end >= 35 && r.why.contains(&Harm::PoseChange)),
        "{:?}",
        report.blended
    );
    // Far from the wrung frames nothing is blended (weight 1).
    assert_eq!(report.weight[0], 1.0, "{:?}", report.blended);
    assert_eq!(report.weight[59], 1.0, "{:?}", report.blended);
    assert!(report.weight[30] < 0.5, "{:?}", report.weight);
    assert!(pose_change_deg(&s.target.skeleton, &s.target_map, &s.copy, &clip) <= rule.pose_deg);
    let line = report.summary(p.frames).expect("a note");
    assert!(line.contains("pose change over the bound"), "{line}");
    let _ = head;

    // A real solve of the same frames, which takes the hands out of each other, keeps most of
    // its change and stays better than the copy.
    let mut settings = settings.clone();
    settings.solve.iterations = 15;
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let solved = solve(
        p,
        &settings.weights,
        &vec![0.0; p.variable_count()],
        &settings.solve,
        &cancel,
        |_| {},
    );
    let (kept, report) = check(&s, &prepared, &parts, &solved.x, &rule);
    assert!(report.whole_clip.is_none(), "{:?}", report.whole_clip);
    let weight: f32 = report.weight.iter().sum();
    assert!(
        weight > 0.6 * p.frames as f32,
        "most of the solve is kept: weight {weight} of {}; {:?}",
        p.frames,
        report.blended
    );
    let r = measure(&s, &prepared, Some(&apply_solution(p, &s.copy, &kept)));
    let after = r.solved.as_ref().unwrap();
    assert!(
        after.penetration_pct < r.copy.penetration_pct,
        "penetration {} against the copy's {}",
        after.penetration_pct,
        r.copy.penetration_pct
    );
    assert!(after.contact_error.unwrap() <= r.copy.contact_error.unwrap() + 1e-6);

    // Off, the check changes nothing, and says so.
    let off = DoNoHarm {
        enabled: false,
        ..rule
    };
    let (same, report) = check(&s, &prepared, &parts, &x, &off);
    assert_eq!(same, x);
    assert!(!report.checked);
    assert!(report.summary(p.frames).unwrap().contains("not checked"));
    // A solve that is not a number somewhere is no solve: the copy, and why.
    let mut bad = x.clone();
    bad[7] = f64::NAN;
    let (copy, report) = check(&s, &prepared, &parts, &bad, &rule);
    assert!(copy.iter().all(|v| *v == 0.0));
    assert_eq!(
        report.whole_clip.as_deref(),
        Some("the solve is not finite")
    );
}
