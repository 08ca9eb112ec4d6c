//! The body's wall pressure p_M (method.md §6): the sampling rectangle (6.1)–(6.2) or the
//! kernel extrapolation (6.6) at every wall particle, and the pressure force (6.3); the
//! dummies' part of the interaction force (6.4).

use super::{Body, Extrapolated};
use crate::case::PressureReading;
use crate::dim::Vector;
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::neighbors::SourceSet;
use crate::space::{Coords, D2, Space};
use rayon::prelude::*;

impl<S: Space> Body<S> {
    /// The dummies' part of the interaction force (6.4): the sum of
    /// [`Body::dummy_force`] in the dummies' order.
    pub fn dummies_reaction(&self) -> S::Vector {
        self.dummy_force
            .iter()
            .fold(S::Vector::ZERO, |acc, &f| acc + f)
    }

    /// The pressure force (6.3) F = −Σ_M (p_M − P0) n_M dS_M from the wall pressures just
    /// read.
    pub fn set_pressure_force(&mut self) {
        let mut f = S::Vector::ZERO;
        for k in 0..self.local.len() {
            f -= self.normal[k] * ((self.wall_p[k] - self.p0) * self.ds[k]);
        }
        self.force_pressure = f;
    }

    /// method.md (6.6): p_M extrapolated to the wall particle by the dummies' formula
    /// ([`Extrapolated`]); dry (P0) where Σ_f W V_f < `pressure_min_kernel_sum`. The count of
    /// fluid particles in the support is `samples`.
    pub fn read_kernel<K: Kernel>(&mut self, kernel: &K, sources: &SourceSet<S>, eos: &Tait) {
        let ga = self.gravity - self.acceleration();
        let (pos, local, p0, min_sum) = (self.pos, &self.local, self.p0, self.min_kernel_sum);
        self.wall_p
            .par_iter_mut()
            .zip(self.samples.par_iter_mut())
            .enumerate()
            .for_each(|(k, (pm, count))| {
                let e = Extrapolated::at(kernel, sources, eos, local[k] + pos, ga);
                *count = e.count;
                *pm = if e.sum_wv >= min_sum { e.p } else { p0 };
            });
    }
}

impl Body<D2> {
    /// method.md §6 wall pressure p_M at every wall particle, by `body.pressure_reading`
    /// ([`Body::set_pressure_force`] then makes the force of it).
    pub fn read_wall_pressure<K: Kernel>(&mut self, kernel: &K, sources: &SourceSet, eos: &Tait) {
        match self.reading {
            PressureReading::Rectangle => self.read_rectangles(sources, eos),
            PressureReading::Kernel => self.read_kernel(kernel, sources, eos),
        }
    }

    /// method.md (6.1)–(6.2) wall pressure: every fluid particle i in the rectangle of length S_sensor
    /// along the wall and depth d on the fluid side of wall particle M is projected onto the
    /// wall (i'), corrected hydrostatically, p_i' = p_i + ρ_i g·(x_i' − x_i), and averaged
    /// with its projected length dS_i' = sqrt(m_i/ρ_i).
    fn read_rectangles(&mut self, sources: &SourceSet, eos: &Tait) {
        let (hl, d, g) = (self.sensor_half_length, self.sensor_depth, self.gravity);
        let reach = (hl * hl + 0.25 * d * d).sqrt();
        let p0 = self.p0;
        let pos = self.pos;
        let (local, normal) = (&self.local, &self.normal);
        self.wall_p
            .par_iter_mut()
            .zip(self.samples.par_iter_mut())
            .enumerate()
            .for_each(|(k, (pm, count))| {
                let (xm, n) = (local[k] + pos, normal[k]);
                let t = Vector::new(-n.y, n.x);
                let (mut sum, mut wsum, mut c) = (0.0, 0.0, 0u32);
                sources.for_each_fluid_neighbor(xm + n * (0.5 * d), reach, |x, _, hi| {
                    let rel = x - xm;
                    let dn = rel.dot(n);
                    if dn > 0.0 && dn <= d && rel.dot(t).abs() <= hl {
                        let (rho, p) = (hi.rho, eos.pressure(hi.rho));
                        let p = p - rho * dn * g.dot(n);
                        // The source's volume m/ρ, as the neighbour set computes it.
                        let w = (hi.m / rho).sqrt();
                        sum += p * w;
                        wsum += w;
                        c += 1;
                    }
                });
                *count = c;
                *pm = if c > 0 { sum / wsum } else { p0 };
            });
    }
}
