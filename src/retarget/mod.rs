//! Retargeting: the skeletal copy (METHOD.md §2) and the scene it runs in; the solver follows.

pub mod copy;
pub mod dump;
pub mod kinematics;
pub mod lbfgs;
pub mod objective;
pub mod problem;
pub mod report;
pub mod run;
pub mod scene;
pub mod solver;
#[cfg(test)]
pub(crate) mod test_rng;
