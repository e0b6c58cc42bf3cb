//! Runs of frames: the maximal ranges of consecutive frames where a condition holds (planted
//! feet, contacts given up, frames blended towards the copy).

use std::ops::Range;

/// The maximal runs of `0..n` where `holds(f)`, in order.
pub fn runs(n: usize, holds: impl Fn(usize) -> bool) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut f = 0;
    while f < n {
        if !holds(f) {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && holds(f) {
            f += 1;
        }
        out.push(start..f);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_maximal_and_in_order() {
        let v = [false, true, true, false, true, false, false, true];
        assert_eq!(runs(v.len(), |f| v[f]), vec![1..3, 4..5, 7..8]);
        assert!(runs(0, |_| true).is_empty());
        assert_eq!(runs(3, |_| true), vec![0..3]);
    }
}
