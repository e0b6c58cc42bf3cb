//! File-name wildcards for a manifest's entries: `*` (any run of characters, none included)
//! and `?` (one character), on the file name only; the folder part is literal. Matched in
//! time proportional to name × pattern (no backtracking blow-up on `*a*a*a*…`).

/// Whether `s` has a wildcard.
pub fn has_wildcard(s: &str) -> bool {
    s.contains(['*', '?'])
}

/// Whether `name` matches `pattern` (`*`, `?`; every other character literal).
pub fn matches(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    // The classic greedy match with one remembered star: linear passes, restarted at most
    // once per character of the name.
    let (mut i, mut j) = (0usize, 0usize);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || (p[i] != '*' && p[i] == n[j])) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::matches;

    #[test]
    fn stars_and_question_marks() {
        assert!(matches("*.bvh", "002_10.bvh"));
        assert!(!matches("*.bvh", "002_10.bvh.bak"));
        assert!(matches("00?_*.bvh", "005_03.bvh"));
        assert!(!matches("00?_*.bvh", "05_03.bvh"));
        assert!(matches("*", ""));
        assert!(matches("a*b*c", "aXbYc"));
        assert!(!matches("a*b*c", "aXbY"));
        assert!(matches("walk", "walk"));
        assert!(!matches("walk", "walks"));
        // Exponential for a backtracking matcher; immediate here.
        let name = "a".repeat(5000);
        assert!(!matches(&format!("{}b", "*a".repeat(200)), &name));
    }
}
