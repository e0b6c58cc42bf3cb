//! Retargeting: the skeletal copy (METHOD.md §2); the solver follows.

pub mod copy;
