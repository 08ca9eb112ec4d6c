//! Row operations on every per-particle array of a [`Fluid`] at once: take some rows out,
//! keep some, append another fluid's rows, reorder. A distributed run (docs/distributed.md)
//! moves particles between ranks with them; every array the fluid holds at that moment
//! (the state, the derivatives, the optional arrays, whatever is lent) follows, and an
//! array not held (empty) stays empty.

use crate::particles::{Fluid, Lent};
use crate::space::Space;

/// Calls the macro `$m` with the names of every per-particle array of a [`Fluid`].
macro_rules! with_fields {
    ($m:ident) => {
        $m!(
            id, pos, vel, rho, mass, pos_n, vel_n, rho_n, acc, drho, drdt, vel_grad, spare, switch,
            mu
        )
    };
}

/// What the row operations do to one array of `n` rows (an array of another length is
/// not held and is left alone).
trait Rows {
    fn keep_rows(&mut self, n: usize, keep: &[bool]);
    fn reorder_rows(&mut self, n: usize, order: &[u32]);
}

impl<T: Copy> Rows for Vec<T> {
    fn keep_rows(&mut self, n: usize, keep: &[bool]) {
        if self.len() == n && n > 0 {
            let mut k = keep.iter();
            self.retain(|_| *k.next().expect("one flag a row"));
        }
    }

    fn reorder_rows(&mut self, n: usize, order: &[u32]) {
        if self.len() == n && n > 0 {
            *self = order.iter().map(|&i| self[i as usize]).collect();
        }
    }
}

impl<S: Space> Fluid<S> {
    /// Keeps the rows whose flag is set, in order, in every array the fluid holds.
    pub fn keep_rows(&mut self, keep: &[bool]) {
        let n = self.len();
        assert_eq!(keep.len(), n, "keep_rows: one flag a particle");
        macro_rules! keep {
            ($($field:ident),*) => {$(self.$field.keep_rows(n, keep);)*};
        }
        with_fields!(keep);
    }

    /// Sorts the rows and their global indices `g` (one a row) by global index; returns
    /// the new row of each old one.
    pub fn sort_by_global(&mut self, g: &mut Vec<u64>) -> Vec<u32> {
        let mut order: Vec<u32> = (0..g.len() as u32).collect();
        order.sort_unstable_by_key(|&i| g[i as usize]);
        self.reorder_rows(&order);
        *g = order.iter().map(|&i| g[i as usize]).collect();
        let mut new_row = vec![0u32; order.len()];
        for (k, &i) in order.iter().enumerate() {
            new_row[i as usize] = k as u32;
        }
        new_row
    }

    /// Reorders every array the fluid holds so that new row `k` is old row `order[k]`.
    pub fn reorder_rows(&mut self, order: &[u32]) {
        let n = self.len();
        assert_eq!(order.len(), n, "reorder_rows: one index a particle");
        macro_rules! reorder {
            ($($field:ident),*) => {$(self.$field.reorder_rows(n, order);)*};
        }
        with_fields!(reorder);
    }

    /// The rows `rows` (in that order) of every array the fluid holds, as a fluid of their
    /// own.
    pub fn take_rows(&self, rows: &[u32]) -> Fluid<S> {
        let n = self.len();
        macro_rules! pick {
            ($($field:ident),*) => {
                Fluid {
                    $($field: if self.$field.len() == n {
                        rows.iter().map(|&i| self.$field[i as usize]).collect()
                    } else {
                        Vec::new()
                    },)*
                }
            };
        }
        with_fields!(pick)
    }

    /// The rows `rows` of the state a neighbour build reads (id, position, velocity,
    /// density, mass) as a fluid of their own: a halo.
    pub fn take_state_rows(&self, rows: &[u32]) -> Fluid<S> {
        let pick = |v: &Vec<_>| -> Vec<_> { rows.iter().map(|&i| v[i as usize]).collect() };
        Fluid {
            id: rows.iter().map(|&i| self.id[i as usize]).collect(),
            pos: pick(&self.pos),
            vel: pick(&self.vel),
            rho: rows.iter().map(|&i| self.rho[i as usize]).collect(),
            mass: rows.iter().map(|&i| self.mass[i as usize]).collect(),
            ..Fluid::default()
        }
    }

    /// Appends the rows of `other` to every array the fluid holds; an array `other` does
    /// not hold gets default values for its rows.
    pub fn append_rows(&mut self, other: &Fluid<S>) {
        let (n, m) = (self.len(), other.len());
        macro_rules! append {
            ($($field:ident),*) => {$(
                if self.$field.len() == n && (n > 0 || other.$field.len() == m) {
                    if other.$field.len() == m {
                        self.$field.extend_from_slice(&other.$field);
                    } else {
                        self.$field.resize(n + m, Default::default());
                    }
                }
            )*};
        }
        with_fields!(append);
    }
}

impl<S: Space> Lent<'_, S> {
    /// [`Fluid::keep_rows`] on the lent fluid (its arrays hold the state and the
    /// derivatives, whichever way they are lent).
    pub fn keep_rows(&mut self, keep: &[bool]) {
        self.fluid_mut().keep_rows(keep);
    }
}
