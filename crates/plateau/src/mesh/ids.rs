//! Typed element handles and per-element data.
//!
//! Every element of a [`SurfaceMesh`](super::SurfaceMesh) is addressed by a `u32` newtype, so a
//! vertex id cannot index edge data by accident. Per-element arrays are [`Data<I, T>`], a `Vec<T>`
//! whose `Index` takes the id type `I`; the aliases [`VertexData`], [`EdgeData`], [`FaceData`]
//! and [`HalfedgeData`] name the four kinds.

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Index, IndexMut};

/// An element id: a dense index into the arrays of one mesh.
pub trait Id: Copy + Eq + Ord + std::hash::Hash + fmt::Debug {
    /// Short element name used in messages ("vertex", "edge", ...).
    const KIND: &'static str;
    /// The id with this index.
    fn new(index: usize) -> Self;
    /// The index of this id.
    fn index(self) -> usize;
}

macro_rules! define_id {
    ($(#[$doc:meta])* $name:ident, $kind:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl Id for $name {
            const KIND: &'static str = $kind;
            #[inline]
            fn new(index: usize) -> Self {
                debug_assert!(index <= u32::MAX as usize);
                Self(index as u32)
            }
            #[inline]
            fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl $name {
            /// The index of this id as `usize`.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{}{}", $kind, self.0)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{} {}", $kind, self.0)
            }
        }
    };
}

define_id!(
    /// A vertex (0-simplex) of a simplicial surface.
    VertexId,
    "vertex"
);
define_id!(
    /// An unoriented edge (1-simplex).
    EdgeId,
    "edge"
);
define_id!(
    /// A triangle (2-simplex).
    FaceId,
    "face"
);
define_id!(
    /// An oriented edge inside one face: halfedge `3f + k` runs from corner `k` to corner `k+1 mod 3` of face `f`.
    HalfedgeId,
    "halfedge"
);

/// Per-element data: a `Vec<T>` indexed by the id type `I`.
#[derive(Clone, PartialEq)]
pub struct Data<I, T> {
    values: Vec<T>,
    _id: PhantomData<fn(I) -> I>,
}

/// Data attached to vertices.
pub type VertexData<T> = Data<VertexId, T>;
/// Data attached to edges.
pub type EdgeData<T> = Data<EdgeId, T>;
/// Data attached to faces.
pub type FaceData<T> = Data<FaceId, T>;
/// Data attached to halfedges.
pub type HalfedgeData<T> = Data<HalfedgeId, T>;

impl<I: Id, T> Data<I, T> {
    /// Wraps a vector whose entry `k` belongs to the element with index `k`.
    pub fn from_vec(values: Vec<T>) -> Self {
        Self {
            values,
            _id: PhantomData,
        }
    }

    /// `n` copies of `value`.
    pub fn filled(n: usize, value: T) -> Self
    where
        T: Clone,
    {
        Self::from_vec(vec![value; n])
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The entries in id order.
    pub fn as_slice(&self) -> &[T] {
        &self.values
    }

    /// The entries in id order, mutably.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.values
    }

    /// Unwraps the underlying vector.
    pub fn into_vec(self) -> Vec<T> {
        self.values
    }

    /// Iterates over `(id, &value)` pairs.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (I, &T)> + '_ {
        self.values.iter().enumerate().map(|(k, v)| (I::new(k), v))
    }

    /// Iterates over the ids `0..len`.
    pub fn ids(&self) -> impl ExactSizeIterator<Item = I> {
        (0..self.values.len()).map(I::new)
    }

    /// Applies `f` to every entry.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> Data<I, U> {
        Data::from_vec(self.values.iter().map(f).collect())
    }

    /// The entry of `id`, or `None` if out of range.
    pub fn get(&self, id: I) -> Option<&T> {
        self.values.get(id.index())
    }
}

impl<I: Id, T> Index<I> for Data<I, T> {
    type Output = T;
    #[inline]
    #[track_caller]
    fn index(&self, id: I) -> &T {
        &self.values[id.index()]
    }
}

impl<I: Id, T> IndexMut<I> for Data<I, T> {
    #[inline]
    #[track_caller]
    fn index_mut(&mut self, id: I) -> &mut T {
        &mut self.values[id.index()]
    }
}

impl<I: Id, T: fmt::Debug> fmt::Debug for Data<I, T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.values.iter()).finish()
    }
}

impl<I: Id, T> FromIterator<T> for Data<I, T> {
    fn from_iter<It: IntoIterator<Item = T>>(iter: It) -> Self {
        Self::from_vec(iter.into_iter().collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_index_reads_the_right_slot() {
        let d: VertexData<f64> = Data::from_vec(vec![1.0, 2.0, 3.0]);
        assert_eq!(d[VertexId(2)], 3.0);
        assert_eq!(d.len(), 3);
        assert_eq!(d.get(VertexId(3)), None);
        assert_eq!(format!("{}", VertexId(7)), "vertex 7");
    }
}
