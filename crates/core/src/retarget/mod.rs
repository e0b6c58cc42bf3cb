//! Retargeting: the skeletal copy (METHOD.md §2) and the scene it runs in, the problem the
//! solver optimises (METHOD.md §5), the solver, and the report of measures.

pub mod coarse;
pub mod copy;
pub mod do_no_harm;
pub mod dump;
pub mod gauss_newton;
pub mod job;
pub mod kinematics;
pub mod lbfgs;
pub mod objective;
mod pair_terms;
pub mod precondition;
pub mod problem;
pub mod reach;
pub mod report;
pub mod run;
pub mod runs;
pub mod scene;
pub mod settings_check;
pub mod sole;
pub mod solver;
pub mod spine_curve;
#[cfg(test)]
pub(crate) mod test_rng;
pub mod windows;
