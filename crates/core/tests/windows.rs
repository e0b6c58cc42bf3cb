//! Long takes in windows: what spans the clip (pairs, the feet's plan) is the same gathered a
//! chunk at a time as over the whole clip; a window's problem is the whole problem's frames;
//! a windowed solve ends no worse than the copy and close to the whole-clip solve; cancel
//! leaves the copy.

use std::sync::atomic::{AtomicBool, Ordering};
use tangent_core::perception::pairs::{select_pairs, PairStats};
use tangent_core::perception::SensorSet;
use tangent_core::retarget::lbfgs::Stop;
use tangent_core::retarget::problem::{
    build_problem, build_window, perceive_streamed, solver_rigs, FootPlan, ProblemError,
    RetargetSettings,
};
use tangent_core::retarget::run::{measure, solve_prepared};
use tangent_core::retarget::scene::Scene;
use tangent_core::retarget::windows::{
    retarget_windows, solve_windows, WindowEvent, WindowSettings,
};
use tangent_core::rig::Clip;

/// `clip` played forwards then backwards until it is `frames` long (no jump at the turn, so
/// the take is smooth, as a real long take is).
fn ping_pong(clip: &Clip, frames: usize) -> Clip {
    let n = clip.joint_count;
    let len = clip.frame_count();
    let at = |k: usize| {
        let period = 2 * (len - 1);
        let p = k % period;
        if p < len {
            p
        } else {
            period - p
        }
    };
    let mut out = clip.clone();
    out.rotations = (0..frames * n)
        .map(|k| clip.rotations[at(k / n) * n + k % n])
        .collect();
    out.translations = (0..frames * n)
        .map(|k| clip.translations[at(k / n) * n + k % n])
        .collect();
    out
}

fn builtin(motion: &str, target: &str, frames: usize) -> Scene {
    let mut s = tangent_testkit::builtin_scene(motion, target);
    s.copy = ping_pong(&s.copy, frames);
    s.source_clip = ping_pong(&s.source_clip, frames);
    s
}

#[test]
fn pairs_gathered_a_chunk_at_a_time_are_the_pairs_over_the_whole_clip() {
    let scene = builtin("builtin:clap", "builtin:heavy", 300);
    let settings = RetargetSettings::default();
    let ps = &settings.perception;
    let src = SensorSet::build(&scene.source, &scene.source_map, &ps.sensors);
    let tgt = SensorSet::build(&scene.target, &scene.target_map, &ps.sensors);
    let mask = tgt.valid_mask();
    let posed = src.posed_clip(&scene.source, &scene.source_clip);
    let whole = select_pairs(&src, &posed, Some(&mask), &ps.pairs);
    let mut stats = PairStats::for_sensors(&src, Some(&mask), &ps.pairs);
    let s = src.len();
    for a in (0..300).step_by(37) {
        let b = (a + 37).min(300);
        stats.add(&posed.positions[a * s..b * s]);
    }
    assert_eq!(stats.frame_count(), 300);
    let chunked = stats.select(&ps.pairs);
    assert!(whole.len() > 1000, "{} pairs", whole.len());
    assert_eq!(chunked.pairs, whole.pairs);
    // And as the long path gathers them (posed a chunk at a time from the clip).
    let streamed = perceive_streamed(&scene, &settings, 240, &AtomicBool::new(false)).unwrap();
    assert_eq!(streamed.pairs.pairs, whole.pairs);
}

#[test]
fn a_window_of_the_problem_is_the_whole_problem_on_its_frames() {
    let scene = builtin("builtin:hips", "builtin:child", 200);
    let settings = RetargetSettings::default();
    let whole = build_problem(&scene, &settings).unwrap();
    let perceived = perceive_streamed(&scene, &settings, 80, &AtomicBool::new(false)).unwrap();
    let (src_rig, rig) = solver_rigs(&scene).unwrap();
    let plan = FootPlan::of(&scene, &src_rig, &rig, &settings);
    let range = 70..150;
    let sub = scene.window(range.clone());
    let w = build_window(
        &sub,
        &settings,
        perceived,
        &plan.window(range.clone()),
        None,
    )
    .unwrap();
    let (p, q) = (&whole.problem, &w.problem);
    assert_eq!(q.frames, 80);
    let np = p.pairs.len();
    assert_eq!(q.pairs.len(), np);
    let cut = |k: usize| range.start * k..range.end * k;
    assert_eq!(q.flags[..], p.flags[cut(np)]);
    for (a, b) in q.source.iter().zip(&p.source[cut(np)]) {
        assert_eq!((a.unit, a.length), (b.unit, b.length));
    }
    let nf = p.feet.len();
    assert!(nf == 2);
    assert_eq!(q.foot_anchor[..], p.foot_anchor[cut(nf)]);
    assert_eq!(q.foot_height[..], p.foot_height[cut(nf)]);
    assert!(
        p.foot_anchor.iter().any(|a| a.is_some()),
        "the hips clip plants its feet"
    );
    let ne = p.effectors.len();
    assert_eq!(q.effector_rot[..], p.effector_rot[cut(ne)]);
    let nj = p.rig.joint_count();
    assert_eq!(q.copy_rot[..], p.copy_rot[cut(nj)]);
    // The contacts given up are decided frame by frame: the window's are the whole's.
    let counts = &whole.given_up.frame_counts;
    assert_eq!(w.given_up.frame_counts[..], counts[range.clone()]);
}

#[test]
fn a_windowed_solve_ends_no_worse_than_the_copy_and_near_the_whole_solve() {
    let scene = builtin("builtin:clap", "builtin:heavy", 300);
    let settings = RetargetSettings {
        windows: WindowSettings {
            whole_up_to: 0,
            frames: 120,
            overlap: 30,
        },
        ..RetargetSettings::default()
    };
    let cancel = AtomicBool::new(false);
    let mut landed = Vec::new();
    let (clip, report) = retarget_windows(&scene, &settings, &cancel, |e| {
        if let WindowEvent::Landed { owns, .. } = e {
            landed.push(owns);
        }
    })
    .unwrap();
    // Every frame is owned by exactly one landed window.
    landed.sort_by_key(|r| r.start);
    assert!(landed.len() >= 3, "{landed:?}");
    assert_eq!(landed[0].start, 0);
    assert_eq!(landed.last().unwrap().end, 300);
    for p in landed.windows(2) {
        assert_eq!(p[0].end, p[1].start);
    }
    let copy = &report.copy;
    let solved = report.solved.as_ref().unwrap();
    println!(
        "windowed: penetration {:.2} → {:.2} %, contact {:?} → {:?}, pose {:?}, jitter {:.3} → {:.3}",
        copy.penetration_pct,
        solved.penetration_pct,
        copy.contact_error,
        solved.contact_error,
        solved.pose_change_deg,
        copy.jitter,
        solved.jitter
    );
    assert_eq!(clip.frame_count(), 300);
    assert!(solved.penetration_pct <= copy.penetration_pct + 0.2);
    assert!(solved.contact_error.unwrap() <= copy.contact_error.unwrap() + 5e-4);
    assert!(solved.jitter <= 1.5 * copy.jitter);
    assert!(solved.pose_change_deg.unwrap() <= 10.0);
    // It did something: the copy of the heavy body's clap goes through the belly.
    assert!(solved.penetration_pct < 0.5 * copy.penetration_pct);

    // The whole-clip solve of the same take, for comparison.
    let prepared = build_problem(&scene, &settings).unwrap();
    let whole = solve_prepared(&scene, &prepared, &settings, &cancel, |_| {});
    let whole_m = measure(&scene, &prepared, Some(&whole.clip));
    let wm = whole_m.solved.as_ref().unwrap();
    println!(
        "whole: penetration {:.2} %, contact {:?}, pose {:?}, jitter {:.3}",
        wm.penetration_pct, wm.contact_error, wm.pose_change_deg, wm.jitter
    );
    assert!(
        (solved.penetration_pct - wm.penetration_pct).abs() <= 0.5,
        "windowed {} against whole {}",
        solved.penetration_pct,
        wm.penetration_pct
    );
    assert!(solved.jitter <= 1.1 * wm.jitter);
}

#[test]
fn cancel_stops_a_windowed_solve_and_keeps_what_landed() {
    let scene = builtin("builtin:clap", "builtin:heavy", 600);
    let mut settings = RetargetSettings::default();
    settings.windows.whole_up_to = 0;
    settings.windows.frames = 80;
    settings.windows.overlap = 20;
    // Cancelled before it starts: the pair selection stops.
    let cancel = AtomicBool::new(true);
    let r = solve_windows(&scene, &settings, &cancel, |_| {});
    assert!(matches!(r, Err(ProblemError::Cancelled)), "{:?}", r.err());

    // Cancelled when the first windows land: the rest stay the copy. Two threads, so two
    // windows are in flight and the other seven never start.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let cancel = AtomicBool::new(false);
    let mut landed: Vec<std::ops::Range<usize>> = Vec::new();
    let w = pool
        .install(|| {
            solve_windows(&scene, &settings, &cancel, |e| {
                if let WindowEvent::Landed { frames, .. } = e {
                    landed.push(frames);
                    cancel.store(true, Ordering::Relaxed);
                }
            })
        })
        .unwrap();
    assert!(w.windows.len() > 2, "{:?}", w.windows);
    assert_eq!(w.solved.result.stop, Stop::Cancelled);
    assert!(!landed.is_empty());
    let vpf = w.solved.result.x.len() / 600;
    let x_at = |f: usize| &w.solved.result.x[f * vpf..(f + 1) * vpf];
    let mut untouched = 0;
    for f in 0..600 {
        if !landed.iter().any(|r| r.contains(&f)) {
            assert!(x_at(f).iter().all(|v| *v == 0.0), "frame {f}");
            untouched += 1;
        }
    }
    assert!(landed
        .iter()
        .any(|r| r.clone().any(|f| x_at(f).iter().any(|v| *v != 0.0))));
    // With fewer threads than windows, some windows never ran.
    if landed.len() < w.windows.len() {
        assert!(untouched > 0);
    }

    // Cancelled from another thread mid-solve: it returns within one evaluation (the check
    // and the measures of a cancelled window are skipped). Loose bound: not a timing test.
    // Solved far past convergence, so it is still running when the cancel comes.
    settings.solve.iterations = 5000;
    settings.solve.tolerance = 0.0;
    let cancel = AtomicBool::new(false);
    // Asked once the windows are being solved (perception before them takes its own time,
    // more on a slow machine), half a second into them.
    let started = AtomicBool::new(false);
    let (w, asked, end) = std::thread::scope(|s| {
        let asker = s.spawn(|| {
            while !started.load(Ordering::Relaxed) {
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            std::thread::sleep(std::time::Duration::from_millis(500));
            cancel.store(true, Ordering::Relaxed);
            std::time::Instant::now()
        });
        // In a pool of its own: the tests beside it keep the global pool's threads busy, and a
        // window queued behind their work would not see the cancel until it starts.
        let w = pool.install(|| {
            solve_windows(&scene, &settings, &cancel, |e| {
                if matches!(e, WindowEvent::Started { .. }) {
                    started.store(true, Ordering::Relaxed);
                }
            })
        });
        // Ended before it started (an error): let the asker go.
        started.store(true, Ordering::Relaxed);
        let end = std::time::Instant::now();
        (w, asker.join().unwrap(), end)
    });
    let w = w.unwrap();
    assert_eq!(w.solved.result.stop, Stop::Cancelled);
    let late = end.saturating_duration_since(asked).as_secs_f64();
    println!("stopped {late:.3} s after the cancel");
    assert!(late < 1.0, "stopped {late} s after the cancel");
}

#[test]
fn a_coarse_start_converges_in_fewer_iterations_to_the_same_solve() {
    use tangent_core::retarget::coarse::every;
    let scene = builtin("builtin:clap", "builtin:heavy", 300);
    // Every 4th frame, the last one kept.
    let (c, picked) = every(&scene.copy, 4);
    assert_eq!(picked.len(), 76);
    assert_eq!((picked[1], picked[74], picked[75]), (4, 296, 299));
    assert_eq!(c.frame_count(), 76);
    assert_eq!(c.fps, scene.copy.fps / 4.0);
    let n = c.joint_count;
    assert_eq!(c.rotations[n..2 * n], scene.copy.rotations[4 * n..5 * n]);

    let cancel = AtomicBool::new(false);
    let mut from_copy = RetargetSettings::default();
    from_copy.solve.coarse_step = 0;
    from_copy.solve.iterations = 400;
    from_copy.do_no_harm.enabled = false;
    let mut coarse = from_copy.clone();
    coarse.solve.coarse_step = 4;
    let prepared = build_problem(&scene, &from_copy).unwrap();
    let a = solve_prepared(&scene, &prepared, &from_copy, &cancel, |_| {});
    let b = solve_prepared(&scene, &prepared, &coarse, &cancel, |_| {});
    println!(
        "from the copy: {} iterations to {:.6}; from the coarse solve: {} + {} coarse to {:.6}",
        a.result.iterations,
        a.result.total,
        b.result.iterations,
        b.result.coarse_iterations,
        b.result.total
    );
    assert!(b.result.coarse_iterations > 0);
    assert!(b.result.iterations < a.result.iterations);
    assert!(
        (b.result.total - a.result.total).abs() <= 0.02 * a.result.total,
        "{} against {}",
        b.result.total,
        a.result.total
    );
    // Below the coarse level's frame floor, no coarse solve.
    let short = builtin("builtin:clap", "builtin:heavy", 200);
    let p = build_problem(&short, &coarse).unwrap();
    let s = solve_prepared(&short, &p, &coarse, &cancel, |_| {});
    assert_eq!(s.result.coarse_iterations, 0);
}

#[test]
fn the_check_of_a_long_take_posed_a_chunk_at_a_time_is_the_whole_clip_check() {
    use tangent_core::perception::measures::penetration::{ArmParts, PenetrationSettings};
    use tangent_core::retarget::do_no_harm::{check, check_input, CheckInput};
    use tangent_core::retarget::solver::solve;
    // Longer than a pose chunk (256 frames), so the chunks meet inside the clip.
    let scene = builtin("builtin:clap", "builtin:heavy", 300);
    let mut settings = RetargetSettings::default();
    settings.solve.iterations = 15;
    settings.solve.coarse_step = 0;
    let prepared = build_problem(&scene, &settings).unwrap();
    let x0 = vec![0.0; prepared.problem.variable_count()];
    let cancel = AtomicBool::new(false);
    let r = solve(
        &prepared.problem,
        &settings.weights,
        &x0,
        &settings.solve,
        &cancel,
        |_| {},
    );
    let parts = ArmParts::new(
        &scene.target,
        &scene.target_map,
        &PenetrationSettings::default(),
    );
    // A rule tight enough that the check blends some frames back.
    let mut rule = settings.do_no_harm;
    rule.pose_deg = 2.0;
    let (x_whole, whole) = check(&scene, &prepared, &parts, &r.x, &rule);
    let input = CheckInput {
        rig: &prepared.problem.rig,
        seen: prepared.seen(),
        source_posed: None,
        cancel: None,
    };
    let (x_chunked, chunked) = check_input(&scene, input, &parts, &r.x, &rule);
    println!(
        "blended {} of 300 frames in {} rounds",
        whole.blended_frames, whole.rounds
    );
    assert!(
        whole.checked && whole.blended_frames > 0,
        "{:?}",
        whole.summary(300)
    );
    assert_eq!(whole.weight, chunked.weight);
    assert_eq!(whole.blended_frames, chunked.blended_frames);
    assert_eq!(whole.whole_clip, chunked.whole_clip);
    assert_eq!(x_whole, x_chunked);
    // Cancelled, the check stops at its next round and answers the solve unchecked.
    let stop = AtomicBool::new(true);
    let input = CheckInput {
        cancel: Some(&stop),
        ..input
    };
    let (x_cancelled, cancelled) = check_input(&scene, input, &parts, &r.x, &rule);
    assert!(!cancelled.checked);
    assert_eq!(x_cancelled, r.x);
    assert!(cancelled.weight.iter().all(|w| *w == 1.0));
}
