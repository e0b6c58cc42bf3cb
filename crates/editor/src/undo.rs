//! Undo and redo of settings. A step is recorded only when the user is not interacting (no
//! pointer button held), so a whole slider drag is one step (as in Rerun's viewer).

/// A history of values of `T`; `current` is the last recorded one.
#[derive(Clone, Debug)]
pub struct UndoStack<T> {
    done: Vec<T>,
    undone: Vec<T>,
    current: T,
    /// Most steps kept.
    pub limit: usize,
}

impl<T: Clone + PartialEq> UndoStack<T> {
    pub fn new(initial: T) -> Self {
        UndoStack {
            done: Vec::new(),
            undone: Vec::new(),
            current: initial,
            limit: 200,
        }
    }

    /// Call once per frame with the live value; records a step when it differs from the last
    /// recorded value and `interacting` is false. Returns true when it recorded.
    pub fn observe(&mut self, live: &T, interacting: bool) -> bool {
        if interacting || *live == self.current {
            return false;
        }
        let prev = std::mem::replace(&mut self.current, live.clone());
        self.done.push(prev);
        if self.done.len() > self.limit {
            self.done.remove(0);
        }
        self.undone.clear();
        true
    }

    /// Step back: the value to show, or `None` when there is nothing to undo.
    pub fn undo(&mut self) -> Option<T> {
        let prev = self.done.pop()?;
        let cur = std::mem::replace(&mut self.current, prev);
        self.undone.push(cur);
        Some(self.current.clone())
    }

    pub fn redo(&mut self) -> Option<T> {
        let next = self.undone.pop()?;
        let cur = std::mem::replace(&mut self.current, next);
        self.done.push(cur);
        Some(self.current.clone())
    }

    pub fn can_undo(&self) -> bool {
        !self.done.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.undone.is_empty()
    }

    /// Forget the history and start from `value` (a new scene or session).
    pub fn reset(&mut self, value: T) {
        self.done.clear();
        self.undone.clear();
        self.current = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drag_is_one_step() {
        let mut u = UndoStack::new(0);
        // A drag through 1, 2, 3 with the button held, released at 3.
        for v in 1..=3 {
            assert!(!u.observe(&v, true));
        }
        assert!(u.observe(&3, false));
        assert!(!u.observe(&3, false), "no change, no step");
        assert_eq!(u.undo(), Some(0));
        assert_eq!(u.undo(), None);
        assert_eq!(u.redo(), Some(3));
        assert_eq!(u.redo(), None);
    }

    #[test]
    fn a_new_edit_clears_redo() {
        let mut u = UndoStack::new(0);
        u.observe(&1, false);
        u.observe(&2, false);
        assert_eq!(u.undo(), Some(1));
        u.observe(&5, false);
        assert!(!u.can_redo());
        assert_eq!(u.undo(), Some(1));
        assert_eq!(u.undo(), Some(0));
    }
}
