//! A run with new weights copies nothing large: the problem is shared (`Arc`) and the weights
//! are the run's own. The bytes allocated on the calling thread while a run starts are counted
//! by a global allocator and compared with the problem's size, and with what a copy of it
//! would allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use tangent_core::retarget::problem::{build_problem, RetargetSettings};
use tangent_core::retarget::scene::{Scene, SceneSpec};
use tangent_core::retarget::solver::SolverJob;

/// Counts the bytes each thread allocates.
struct Counting;

thread_local! {
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = BYTES.try_with(|b| b.set(b.get() + layout.size()));
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bytes `f` allocates on this thread.
fn allocated<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let before = BYTES.with(|b| b.get());
    let out = f();
    (BYTES.with(|b| b.get()) - before, out)
}

#[test]
fn a_run_with_new_weights_allocates_nothing_the_size_of_the_problem() {
    let scene = Scene::load(&SceneSpec {
        source: PathBuf::from("builtin:slim"),
        motion: Some(PathBuf::from("builtin:clap")),
        target: PathBuf::from("builtin:heavy"),
        ..Default::default()
    })
    .unwrap();
    let settings = RetargetSettings::default();
    let prepared = build_problem(&scene, &settings).unwrap();
    let problem_bytes = prepared.problem.heap_bytes();
    let x0 = vec![0.0; prepared.problem.variable_count()];
    let mut weights = settings.weights;
    weights.contact *= 2.0;
    weights.dmi = 1.0;
    let (started, job) =
        allocated(|| SolverJob::start(prepared.problem.clone(), weights, x0, settings.solve));
    let job = job.expect("the solver's thread starts");
    job.cancel();
    let _ = job.wait(|_| {});
    // What copying the problem would have cost, as a run did before it was shared.
    let (copy, copied) = allocated(|| (*prepared.problem).clone());
    drop(copied);
    println!(
        "problem {:.1} MB; starting a run allocated {started} bytes; a copy {:.1} MB",
        problem_bytes as f64 / 1e6,
        copy as f64 / 1e6
    );
    assert!(
        problem_bytes > 1_000_000,
        "the problem is small: {problem_bytes}"
    );
    assert!(
        copy as f64 >= 0.9 * problem_bytes as f64,
        "a copy allocates {copy}"
    );
    assert!(
        started < 64 * 1024,
        "starting a run allocated {started} bytes (the problem holds {problem_bytes})"
    );
}
