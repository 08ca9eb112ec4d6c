//! What the rows of `series.csv` and `body.csv` read of the whole fluid, reduced over a
//! distributed run's ranks so that an output row does not gather the fluid.

use super::{SimSpace, Simulation};
use crate::space::Coords;
use rayon::prelude::*;

/// Figures of the whole fluid at one instant, equal to one process's.
#[derive(Debug, Clone, Copy)]
pub struct FluidFigures {
    /// Σ ½ m |u|² (J per metre in 2D, J in 3D), summed in one process's order.
    pub kinetic_energy: f64,
    /// Largest particle speed (m/s).
    pub max_speed: f64,
    /// Smallest density (kg/m³).
    pub rho_min: f64,
    /// Largest density (kg/m³).
    pub rho_max: f64,
    /// Fluid particles inside the body (0 without one).
    pub fluid_inside: usize,
}

impl<S: SimSpace> Simulation<S> {
    /// The figures of the whole fluid (all ranks of a distributed run call it, no halo
    /// held): rank 0 and a single process get them, the other ranks `None`. Extremes and
    /// counts are reduced over the ranks; the kinetic energy's terms are gathered on rank 0
    /// and summed there in global-index order, as one process sums them.
    pub fn fluid_figures(&self) -> Option<FluidFigures> {
        let f = &self.fluid;
        let (mut rmin, mut rmax, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for i in 0..f.len() {
            rmin = rmin.min(f.rho[i]);
            rmax = rmax.max(f.rho[i]);
            vmax = vmax.max(f.vel[i].length());
        }
        let inside = self.body.as_ref().map_or(0, |b| {
            f.pos.par_iter().filter(|&&x| S::inside_body(b, x)).count()
        });
        let Some(d) = &self.domain else {
            return Some(FluidFigures {
                kinetic_energy: f.kinetic_energy(),
                max_speed: vmax,
                rho_min: rmin,
                rho_max: rmax,
                fluid_inside: inside,
            });
        };
        let mut extremes = [-rmin, rmax, vmax];
        d.max(&mut extremes);
        let mut count = [inside as u64];
        d.sum(&mut count);
        let terms: Vec<f64> = f.kinetic_energy_terms().collect();
        let terms = d.gather_values(&terms)?;
        Some(FluidFigures {
            kinetic_energy: terms.iter().sum(),
            max_speed: extremes[2],
            rho_min: -extremes[0],
            rho_max: extremes[1],
            fluid_inside: count[0] as usize,
        })
    }
}
