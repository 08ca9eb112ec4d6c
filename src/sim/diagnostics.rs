//! What a simulation can tell about itself for benchmarks and diagnosis: the heap it holds
//! and the neighbours its particles see.

use super::{SimSpace, Simulation};
use crate::physics::reference::count_pairs;

impl<S: SimSpace> Simulation<S> {
    /// Heap bytes held by the simulation's per-particle data: the fluid arrays, the images,
    /// the neighbour set, the sort grid and the scratch buffers (the body's and the walls'
    /// few arrays are left out).
    pub fn heap_bytes(&self) -> usize {
        self.heap_parts().iter().map(|p| p.1).sum()
    }

    /// [`Simulation::heap_bytes`] by part: the fluid arrays, the images, the neighbour
    /// set's parts ([`SourceSet::heap_parts`]) and the reorder scratch.
    pub fn heap_parts(&self) -> Vec<(&'static str, usize)> {
        let mut parts = vec![
            ("fluid", self.fluid.heap_bytes()),
            ("images", self.images.heap_bytes()),
        ];
        parts.extend(self.sources.heap_parts());
        parts.push(("reorder scratch", self.scratch.heap_bytes()));
        parts
    }

    /// Mean number of neighbours within the support per fluid particle (self excluded), on
    /// the neighbour set of the last evaluation.
    pub fn mean_neighbours(&mut self) -> f64 {
        self.prepare();
        let pairs = count_pairs(&self.sources, &self.fluid, self.radius());
        pairs as f64 / self.fluid.len().max(1) as f64
    }

    /// Neighbour-set figures for diagnosis: the sources near `x` within the support.
    pub fn neighbours_of(&self, x: S::Vector) -> usize {
        self.sources.count_within(x, self.radius(), true) as usize
    }
}
