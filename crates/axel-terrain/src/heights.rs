//! The storage of a DEM's heights: a `Vec<f32>` the DEM owns (behind an `Arc`, so a clone of
//! the DEM shares it until one of them writes: copy on write), or memory shared with another
//! owner (a numpy array held by the Python layer, a memory map ...) that the DEM keeps alive
//! and only reads.
//!
//! May touch: nothing outside this module (std's `Arc`).

use std::fmt;
use std::ops::Deref;
use std::sync::Arc;

/// Heights memory owned by someone else, shared read-only with a [`crate::Dem`]
/// ([`crate::Dem::from_shared`]): the DEM keeps the owner alive for as long as it (or a
/// clone of it) lives and reads the heights through `as_ref`.
///
/// Contract: `as_ref` returns the same row-major slice, with the same contents, every time
/// it is called, for the owner's whole life: the DEM validated those heights once.
pub type SharedHeights = Arc<dyn AsRef<[f32]> + Send + Sync>;

/// A DEM's heights: owned, or shared with another owner (never written through).
#[derive(Clone)]
pub(crate) enum Heights {
    /// The DEM's own vector, shared by its clones until one writes.
    Owned(Arc<Vec<f32>>),
    /// Memory of another owner, kept alive here.
    Shared(SharedHeights),
}

impl Heights {
    /// The heights, writable: a shared buffer is first copied into an owned one.
    pub(crate) fn make_mut(&mut self) -> &mut [f32] {
        if let Self::Shared(s) = self {
            *self = Self::Owned(Arc::new(s.as_ref().as_ref().to_vec()));
        }
        match self {
            Self::Owned(v) => Arc::make_mut(v).as_mut_slice(),
            Self::Shared(_) => unreachable!("made owned just above"),
        }
    }

    /// The heights as a vector (a copy only when shared).
    pub(crate) fn into_vec(self) -> Vec<f32> {
        match self {
            Self::Owned(v) => Arc::try_unwrap(v).unwrap_or_else(|v| (*v).clone()),
            Self::Shared(s) => s.as_ref().as_ref().to_vec(),
        }
    }

    /// Whether the memory belongs to another owner.
    pub(crate) fn is_shared(&self) -> bool {
        matches!(self, Self::Shared(_))
    }
}

impl Deref for Heights {
    type Target = [f32];

    fn deref(&self) -> &[f32] {
        match self {
            Self::Owned(v) => v,
            Self::Shared(s) => s.as_ref().as_ref(),
        }
    }
}

impl PartialEq for Heights {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl fmt::Debug for Heights {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = if self.is_shared() { "shared" } else { "owned" };
        write!(f, "{kind} {:?}", &**self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_heights_are_read_in_place_and_copied_on_write() {
        let owner: SharedHeights = Arc::new(vec![1.0f32, 2.0, 3.0]);
        let mut h = Heights::Shared(Arc::clone(&owner));
        assert_eq!(&*h, &[1.0, 2.0, 3.0]);
        assert_eq!(h.as_ptr(), (*owner).as_ref().as_ptr());
        h.make_mut()[0] = 9.0;
        assert!(!h.is_shared());
        assert_eq!(&*h, &[9.0, 2.0, 3.0]);
        assert_eq!((*owner).as_ref(), &[1.0, 2.0, 3.0]);
        assert_eq!(h, Heights::Owned(Arc::new(vec![9.0, 2.0, 3.0])));
    }

    /// A clone of owned heights shares them until one writes; the writer gets its own copy.
    #[test]
    fn owned_heights_are_shared_by_clones_and_copied_on_write() {
        let a = Heights::Owned(Arc::new(vec![1.0f32, 2.0]));
        let mut b = a.clone();
        assert_eq!(a.as_ptr(), b.as_ptr());
        b.make_mut()[1] = 5.0;
        assert_ne!(a.as_ptr(), b.as_ptr());
        assert_eq!((&*a, &*b), (&[1.0f32, 2.0][..], &[1.0f32, 5.0][..]));
    }
}
