//! Undo and redo. A step is everything that changed between the first command of a gesture and
//! the moment the user lets go (no pointer button held, no wheel turning), so a whole slider
//! drag or camera orbit is one step, as in Rerun's viewer.
//!
//! A step remembers the value before and after, and undoing it puts back only the parts that
//! the step changed: a camera the editor moved on its own in between (framing a new scene,
//! following the body) is left where it is when a weight change is undone.

/// A value whose parts undo restores one by one.
pub trait Undoable: Clone + PartialEq {
    /// Where `from` and `to` differ, set `self` to `to`; leave the other parts alone.
    fn restore(&mut self, from: &Self, to: &Self);

    /// Forget the parts that no longer mean anything (a new scene's bone maps): make `self`
    /// equal `other` in them.
    fn forget_scene(&mut self, _other: &Self) {}
}

#[derive(Clone, Debug)]
struct Step<T> {
    before: T,
    after: T,
}

/// The history of a value `T`.
#[derive(Clone, Debug)]
pub struct History<T> {
    done: Vec<Step<T>>,
    undone: Vec<Step<T>>,
    /// The value when the open gesture began.
    open: Option<T>,
    /// Most steps kept.
    pub limit: usize,
}

impl<T> Default for History<T> {
    fn default() -> Self {
        History {
            done: Vec::new(),
            undone: Vec::new(),
            open: None,
            limit: 200,
        }
    }
}

impl<T: Undoable> History<T> {
    /// A change is about to be made to `current`: open a gesture unless one is open.
    pub fn begin(&mut self, current: &T) {
        if self.open.is_none() {
            self.open = Some(current.clone());
        }
    }

    /// The editor changed the value on its own: make the same change to the value the open
    /// gesture began with, so the step holds only what the user did.
    pub fn rebase_open(&mut self, change: impl Fn(&mut T)) {
        if let Some(before) = &mut self.open {
            change(before);
        }
    }

    /// The user let go: the open gesture becomes a step, if it changed anything.
    pub fn end(&mut self, current: &T) {
        let Some(before) = self.open.take() else {
            return;
        };
        if before != *current {
            self.done.push(Step {
                before,
                after: current.clone(),
            });
            if self.done.len() > self.limit {
                self.done.remove(0);
            }
            self.undone.clear();
        }
    }

    /// Take back the last step; false when there is none.
    pub fn undo(&mut self, current: &mut T) -> bool {
        self.end(current);
        let Some(step) = self.done.pop() else {
            return false;
        };
        current.restore(&step.after, &step.before);
        self.undone.push(step);
        true
    }

    /// Make the last undone step again; false when there is none.
    pub fn redo(&mut self, current: &mut T) -> bool {
        self.end(current);
        let Some(step) = self.undone.pop() else {
            return false;
        };
        current.restore(&step.before, &step.after);
        self.done.push(step);
        true
    }

    pub fn can_undo(&self) -> bool {
        !self.done.is_empty() || self.open.is_some()
    }

    pub fn can_redo(&self) -> bool {
        !self.undone.is_empty()
    }

    /// How many steps undo can take back.
    pub fn depth(&self) -> usize {
        self.done.len()
    }

    /// A new scene: keep the steps, less what belonged to the old scene; steps left empty go.
    pub fn forget_scene(&mut self) {
        for list in [&mut self.done, &mut self.undone] {
            for step in list.iter_mut() {
                let after = step.after.clone();
                step.before.forget_scene(&after);
            }
            list.retain(|s| s.before != s.after);
        }
    }

    /// Forget everything (a session replaces what undo would restore).
    pub fn clear(&mut self) {
        self.done.clear();
        self.undone.clear();
        self.open = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two independent parts; `b` belongs to the scene.
    #[derive(Clone, Debug, PartialEq)]
    struct Pair {
        a: i32,
        b: i32,
    }

    impl Undoable for Pair {
        fn restore(&mut self, from: &Self, to: &Self) {
            if from.a != to.a {
                self.a = to.a;
            }
            if from.b != to.b {
                self.b = to.b;
            }
        }

        fn forget_scene(&mut self, other: &Self) {
            self.b = other.b;
        }
    }

    fn set_a(h: &mut History<Pair>, v: &mut Pair, a: i32) {
        h.begin(v);
        v.a = a;
    }

    #[test]
    fn a_gesture_is_one_step_and_no_change_is_no_step() {
        let mut h = History::default();
        let mut v = Pair { a: 0, b: 0 };
        // A drag through 1, 2, 3, released at 3.
        for a in 1..=3 {
            set_a(&mut h, &mut v, a);
        }
        h.end(&v);
        assert_eq!(h.depth(), 1);
        set_a(&mut h, &mut v, 3);
        h.end(&v);
        assert_eq!(h.depth(), 1, "no change, no step");
        assert!(h.undo(&mut v));
        assert_eq!(v.a, 0);
        assert!(!h.undo(&mut v));
        assert!(h.redo(&mut v));
        assert_eq!(v.a, 3);
        assert!(!h.redo(&mut v));
    }

    #[test]
    fn undo_restores_only_what_the_step_changed() {
        let mut h = History::default();
        let mut v = Pair { a: 0, b: 0 };
        set_a(&mut h, &mut v, 5);
        h.end(&v);
        // Changed outside the history (the editor moved the camera on its own).
        v.b = 9;
        assert!(h.undo(&mut v));
        assert_eq!(v, Pair { a: 0, b: 9 });
    }

    #[test]
    fn a_new_edit_clears_redo_and_undo_closes_an_open_gesture() {
        let mut h = History::default();
        let mut v = Pair { a: 0, b: 0 };
        set_a(&mut h, &mut v, 1);
        h.end(&v);
        set_a(&mut h, &mut v, 2);
        h.end(&v);
        assert!(h.undo(&mut v));
        set_a(&mut h, &mut v, 5);
        h.end(&v);
        assert!(!h.can_redo());
        // Undo while a gesture is open ends it first: the gesture is the step undone.
        set_a(&mut h, &mut v, 7);
        assert!(h.undo(&mut v));
        assert_eq!(v.a, 5);
        assert!(h.undo(&mut v));
        assert_eq!(v.a, 1);
        assert!(h.undo(&mut v));
        assert_eq!(v.a, 0);
    }

    #[test]
    fn what_the_editor_changes_during_a_gesture_stays_out_of_the_step() {
        let mut h = History::default();
        let mut v = Pair { a: 0, b: 0 };
        set_a(&mut h, &mut v, 5);
        // While the user drags `a`, the editor moves `b` (the camera following the body).
        v.b = 3;
        h.rebase_open(|x| x.b = 3);
        h.end(&v);
        v.b = 4;
        assert!(h.undo(&mut v));
        assert_eq!(
            v,
            Pair { a: 0, b: 4 },
            "undo leaves the editor's change alone"
        );
    }

    #[test]
    fn a_new_scene_drops_its_parts_of_the_history() {
        let mut h = History::default();
        let mut v = Pair { a: 0, b: 0 };
        h.begin(&v);
        v.b = 4;
        h.end(&v);
        set_a(&mut h, &mut v, 1);
        h.begin(&v);
        v.b = 6;
        h.end(&v);
        assert_eq!(h.depth(), 2);
        h.forget_scene();
        assert_eq!(h.depth(), 1, "the step that only edited the scene is gone");
        v.b = 0;
        assert!(h.undo(&mut v));
        assert_eq!(
            v,
            Pair { a: 0, b: 0 },
            "the mixed step keeps its other part"
        );
    }
}
