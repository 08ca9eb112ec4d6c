//! Parallel writes to disjoint entries of one array: the symmetric passes' second particles
//! (written by strips of one colour at a time, which never share a particle) and the
//! inverse of a permutation.

/// An array written through a raw pointer by several threads at once, each entry by one
/// thread only (the caller guarantees it); whoever makes it holds the array borrowed
/// mutably while the writes run.
#[derive(Clone, Copy)]
pub struct Scatter<T> {
    ptr: *mut T,
    n: usize,
}

// SAFETY: the pointer is only dereferenced by strips of one colour, which write to
// disjoint particles, while the pass that made it holds the array borrowed mutably.
unsafe impl<T: Send> Send for Scatter<T> {}
unsafe impl<T: Send> Sync for Scatter<T> {}

impl<T: Copy + std::ops::AddAssign> Scatter<T> {
    /// The array `v`, which the caller must not touch while the strips run.
    pub fn new(v: &mut [T]) -> Self {
        Self {
            ptr: v.as_mut_ptr(),
            n: v.len(),
        }
    }

    /// Adds `x` to entry `i`.
    ///
    /// # Safety
    /// `i` is below the array's length, and no other thread touches entry `i` meanwhile.
    #[inline(always)]
    pub unsafe fn add(&self, i: usize, x: T) {
        debug_assert!(i < self.n);
        // SAFETY: in bounds and unshared, as the caller guarantees.
        unsafe { *self.ptr.add(i) += x };
    }

    /// Sets entry `i` to `x`.
    ///
    /// # Safety
    /// As [`Scatter::add`].
    #[inline(always)]
    pub unsafe fn set(&self, i: usize, x: T) {
        debug_assert!(i < self.n);
        // SAFETY: in bounds and unshared, as the caller guarantees.
        unsafe { *self.ptr.add(i) = x };
    }
}
