//! [`Removed`]: which objects are off the table — the state every reachability, route and
//! crop question is asked in.

use crate::ObjIdx;

/// A set of objects taken off the table, over object indices. Indices past the end are
/// not removed, so [`Removed::NONE`] (or `Removed::default()`) asks about the full table
/// whatever its size.
#[derive(Debug, Clone, Default)]
pub struct Removed {
    flags: Vec<bool>,
}

impl Removed {
    /// Nothing removed.
    pub const NONE: Removed = Removed { flags: Vec::new() };

    /// Nothing removed yet, with room for a scene of `n` objects.
    pub fn with_capacity(n: usize) -> Removed {
        Removed {
            flags: vec![false; n],
        }
    }

    /// Whether `o` is removed.
    pub fn contains(&self, o: ObjIdx) -> bool {
        self.contains_index(o.index())
    }

    /// Whether the object at index `i` is removed (the hot loops index by `usize`).
    pub fn contains_index(&self, i: usize) -> bool {
        self.flags.get(i).copied().unwrap_or(false)
    }

    /// Take `o` off the table.
    pub fn insert(&mut self, o: ObjIdx) {
        let i = o.index();
        if i >= self.flags.len() {
            self.flags.resize(i + 1, false);
        }
        self.flags[i] = true;
    }

    /// Put `o` back on the table.
    pub fn remove(&mut self, o: ObjIdx) {
        if let Some(f) = self.flags.get_mut(o.index()) {
            *f = false;
        }
    }

    /// This set and `o`.
    #[must_use]
    pub fn with(mut self, o: ObjIdx) -> Removed {
        self.insert(o);
        self
    }

    /// The removed objects, in index order.
    pub fn iter(&self) -> impl Iterator<Item = ObjIdx> + '_ {
        self.flags
            .iter()
            .enumerate()
            .filter(|(_, &f)| f)
            .map(|(i, _)| ObjIdx(i as u32))
    }

    /// How many objects are removed.
    pub fn len(&self) -> usize {
        self.flags.iter().filter(|&&f| f).count()
    }

    /// Whether nothing is removed.
    pub fn is_empty(&self) -> bool {
        !self.flags.contains(&true)
    }
}

/// Equal when the same objects are removed, however long either's flags are.
impl PartialEq for Removed {
    fn eq(&self, other: &Removed) -> bool {
        self.iter().eq(other.iter())
    }
}

impl Eq for Removed {}

impl std::hash::Hash for Removed {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.iter().for_each(|o| o.hash(state));
    }
}

impl FromIterator<ObjIdx> for Removed {
    fn from_iter<I: IntoIterator<Item = ObjIdx>>(objects: I) -> Removed {
        let mut r = Removed::NONE;
        for o in objects {
            r.insert(o);
        }
        r
    }
}

impl Extend<ObjIdx> for Removed {
    fn extend<I: IntoIterator<Item = ObjIdx>>(&mut self, objects: I) {
        for o in objects {
            self.insert(o);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_over_indices_that_ignores_the_length() {
        let mut r: Removed = [ObjIdx(3), ObjIdx(1)].into_iter().collect();
        assert!(r.contains(ObjIdx(1)) && r.contains(ObjIdx(3)));
        assert!(!r.contains(ObjIdx(2)) && !r.contains(ObjIdx(40)));
        assert_eq!(r.iter().collect::<Vec<_>>(), [ObjIdx(1), ObjIdx(3)]);
        assert_eq!(r.len(), 2);
        r.remove(ObjIdx(3));
        r.remove(ObjIdx(99));
        assert_eq!(r.len(), 1);
        r.remove(ObjIdx(1));
        assert!(r.is_empty());
        // Equal by content: the sized and the empty "nothing removed" are one set.
        assert!(Removed::with_capacity(5).is_empty());
        assert_eq!(Removed::with_capacity(5), Removed::NONE);
        assert_eq!(
            Removed::NONE.with(ObjIdx(2)),
            Removed::with_capacity(9).with(ObjIdx(2))
        );
    }
}
