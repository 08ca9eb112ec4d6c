//! Structure-of-arrays particle storage.

use crate::eos::Tait;
use crate::rheology::deformation;
use crate::space::{Coords, CoordsTensor, D2, Space};

/// The fluid particles: state, the state at the start of the step, and the time
/// derivatives of the last force evaluation. Every array has one entry per particle, but
/// method.md §8 needs three sets only during the second evaluation, and there the state's
/// position and density are held by the neighbour set
/// ([`crate::neighbors::SourceSet::fluid_state`]), so the arrays are moved between
/// the roles instead (a set fewer, and no copy of the state; docs/performance.md): between steps the state and the derivatives are held, the start-of-step arrays
/// are empty; the predictor ([`crate::integrate::predict`]) writes the state at n + ½ over
/// the derivatives and keeps the state at n as the start-of-step state; before the second
/// evaluation the position and density arrays pass to the derivatives, with a spare array
/// for the acceleration ([`Fluid::lend_state`]); the final advance
/// ([`crate::integrate::advance`]) gives them back.
///
/// The arrays are those of the space `S` (vectors and tensors of `S::DIM` components).
#[derive(Debug, Default, Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
pub struct Fluid<S: Space = D2> {
    /// Stable particle id (its index at creation); survives reordering.
    pub id: Vec<u32>,
    /// Position r (m). Empty during a step's second evaluation, as is `rho`.
    pub pos: Vec<S::Vector>,
    /// Velocity u (m/s).
    pub vel: Vec<S::Vector>,
    /// Density ρ (kg/m³).
    pub rho: Vec<f64>,
    /// Mass m (kg; per metre of span in 2D). Constant in time.
    pub mass: Vec<f64>,

    /// Position at the start of the step, held from the predictor
    /// ([`crate::integrate::predict`]) to the final advance; empty between steps.
    pub pos_n: Vec<S::Vector>,
    /// Velocity at the start of the step (as `pos_n`); with the Verlet scheme
    /// ([`crate::integrate::verlet`]) u^{n−1}, held between steps.
    pub vel_n: Vec<S::Vector>,
    /// Density at the start of the step (as `vel_n`).
    pub rho_n: Vec<f64>,

    /// Du/Dt of the last evaluation (m/s²).
    pub acc: Vec<S::Vector>,
    /// Dρ/Dt of the last evaluation (kg/m³/s).
    pub drho: Vec<f64>,
    /// dr/dt of the last evaluation, XSPH included (m/s).
    pub drdt: Vec<S::Vector>,
    /// Velocity gradient ∂u_a/∂x_b of the last evaluation (1/s).
    pub vel_grad: Vec<S::Tensor>,
    /// The array the second evaluation writes Du/Dt to ([`Fluid::lend_state`]); between
    /// steps it holds no state. Not saved: sized again where it is needed.
    #[serde(skip)]
    pub spare: Vec<S::Vector>,
    /// Balsara-type switch k_i of the last evaluation (–). Empty while the symmetric fused
    /// pass runs (no term reads k there: k = 1); read it with [`Fluid::switch_of`].
    pub switch: Vec<f64>,
    /// Effective viscosity μ(|D|) of the last evaluation (Pa·s), method.md §7. Empty without
    /// physical viscosity (μ = 0); read it with [`Fluid::mu_of`].
    pub mu: Vec<f64>,
}

impl<S: Space> Fluid<S> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// The arrays of the first evaluation of a step, at the state the fluid holds: what it
    /// reads of the fluid and what it writes ([`Derivatives`]). The position and density
    /// are not among them (the evaluation reads them from the neighbour set).
    pub fn derivatives(&mut self) -> Derivatives<'_, S> {
        let n = self.len();
        assert!(
            self.pos.len() == n && self.acc.len() == n && self.drho.len() == n,
            "derivatives: the state and the derivatives must be held"
        );
        Derivatives::of(self)
    }

    /// Before the second evaluation: the position and density arrays pass to the
    /// derivatives (dr/dt, Dρ/Dt), and the spare array takes Du/Dt (the predictor took
    /// the derivatives' arrays for the state at n + ½). The second evaluation writes its
    /// derivatives over the position and density it is evaluated at, which from then on
    /// only the neighbour set holds, until the final advance ([`crate::integrate::advance`]) gives them
    /// back. The fluid is borrowed until then, so nothing reads its position or density
    /// in between: a reader fails to compile. The velocity stays (the XSPH velocity is read
    /// with it).
    ///
    /// ```compile_fail
    /// use rheosph::{particles::Fluid, space::D2};
    /// let mut fluid = Fluid::<D2>::default();
    /// let lent = fluid.lend_state();
    /// let n = fluid.pos.len(); // error: the fluid is lent
    /// rheosph::integrate::advance(lent, 1e-4, |_, _, _| (0, false));
    /// ```
    pub fn lend_state(&mut self) -> Lent<'_, S> {
        let n = self.len();
        assert!(
            self.acc.is_empty() && self.drho.is_empty() && self.drdt.is_empty(),
            "lend_state: the derivatives are held (lend the state after the predictor)"
        );
        if self.spare.len() != n {
            // Once (the first step of a run, or after a restart): the spare is not saved.
            self.spare = vec![S::Vector::ZERO; n];
        }
        self.drdt = std::mem::take(&mut self.pos);
        self.drho = std::mem::take(&mut self.rho);
        self.acc = std::mem::take(&mut self.spare);
        Lent { fluid: self }
    }

    /// Pressure p_i (Pa): the equation of state at ρ_i (method.md §2), computed where it is read
    /// (no array of its own).
    #[inline]
    pub fn pressure(&self, i: usize, eos: &Tait) -> f64 {
        eos.pressure(self.rho[i])
    }

    /// Every particle's [`Fluid::pressure`], in index order.
    pub fn pressures(&self, eos: &Tait) -> Vec<f64> {
        use rayon::prelude::*;
        self.rho.par_iter().map(|&r| eos.pressure(r)).collect()
    }

    /// The switch k_i (1 where the array is not held: no term reads it).
    #[inline]
    pub fn switch_of(&self, i: usize) -> f64 {
        switch_at(&self.switch, i)
    }

    /// μ_i (0 where the array is not held: no physical viscosity).
    #[inline]
    pub fn mu_of(&self, i: usize) -> f64 {
        mu_at(&self.mu, i)
    }

    /// Viscous stress τ_i = μ_i D_i of the last evaluation (Pa), method.md §7, with D = ∇u + ∇uᵀ:
    /// computed from ∇u and μ as the viscous state computes it (no array of its own); 0 without physical viscosity (μ not held).
    #[inline]
    pub fn tau_of(&self, i: usize) -> S::Tensor {
        tau(&self.mu, &self.vel_grad, i)
    }

    /// Holds the arrays that only some passes write (∇u, the switch, μ) exactly when
    /// they are needed: sized to the particles (new entries zero) or freed. The passes that
    /// write an array need it sized; the rest read the accessors' defaults.
    pub fn hold_optional(&mut self, grad_u: bool, switch: bool, viscous: bool) {
        Derivatives::of(self).hold_optional(grad_u, switch, viscous);
    }

    /// Gives back the spare capacity of every array (after the particles are created).
    pub fn shrink_to_fit(&mut self) {
        self.id.shrink_to_fit();
        self.pos.shrink_to_fit();
        self.vel.shrink_to_fit();
        self.rho.shrink_to_fit();
        self.mass.shrink_to_fit();
        self.pos_n.shrink_to_fit();
        self.vel_n.shrink_to_fit();
        self.rho_n.shrink_to_fit();
        self.acc.shrink_to_fit();
        self.drho.shrink_to_fit();
        self.drdt.shrink_to_fit();
        self.vel_grad.shrink_to_fit();
        self.switch.shrink_to_fit();
        self.mu.shrink_to_fit();
    }

    /// Appends one particle at rest.
    pub fn push(&mut self, pos: S::Vector, rho: f64, mass: f64) {
        self.id.push(self.pos.len() as u32);
        self.pos.push(pos);
        self.vel.push(S::Vector::ZERO);
        self.rho.push(rho);
        self.mass.push(mass);
        self.acc.push(S::Vector::ZERO);
        self.drho.push(0.0);
        self.drdt.push(S::Vector::ZERO);
        // The optional arrays grow only where they are held (length n > 0 before the push):
        // a new fluid holds none of them until the passes ask ([`Fluid::hold_optional`]),
        // so the first evaluation reads the accessors' defaults (k = 1, μ = 0), not zeros.
        let n = self.id.len() - 1;
        if n > 0 && self.vel_grad.len() == n {
            self.vel_grad.push(S::Tensor::ZERO);
        }
        if n > 0 && self.switch.len() == n {
            self.switch.push(0.0);
        }
        if n > 0 && self.mu.len() == n {
            self.mu.push(0.0);
        }
    }

    /// Reorders every per-particle array so that new index `k` holds old index `order[k]`.
    /// Used to keep particles sorted by neighbour cell, so a particle's neighbours sit close
    /// to it in memory.
    ///
    /// Between steps (where it is called) the derivatives are about to be rewritten by the
    /// next evaluation, so they serve as the buffers of a parallel gather for the state
    /// and the mass and are then set to zero (as for new particles); the rest (the ids,
    /// and the optional arrays where held) are permuted in place, following the cycles.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        let n = self.len();
        assert_eq!(order.len(), n);
        assert!(
            self.pos.len() == n && self.acc.len() == n && self.drho.len() == n,
            "permute: call it between steps (state and derivatives held)"
        );
        gather_swap(&mut self.pos, &mut self.acc, order);
        gather_swap(&mut self.vel, &mut self.acc, order);
        gather_swap(&mut self.rho, &mut self.drho, order);
        gather_swap(&mut self.mass, &mut self.drho, order);
        // The Verlet scheme's u^{n−1}, ρ^{n−1} (method.md (8.4)), where held.
        if self.vel_n.len() == n {
            gather_swap(&mut self.vel_n, &mut self.acc, order);
        }
        if self.rho_n.len() == n {
            gather_swap(&mut self.rho_n, &mut self.drho, order);
        }
        {
            use rayon::prelude::*;
            self.acc.par_iter_mut().for_each(|a| *a = S::Vector::ZERO);
            self.drdt.par_iter_mut().for_each(|a| *a = S::Vector::ZERO);
            self.drho.par_iter_mut().for_each(|a| *a = 0.0);
        }
        let seen = &mut scratch.seen;
        permute_in_place(&mut self.id, order, seen);
        // Empty where no pass writes them (see `hold_optional`).
        if !self.vel_grad.is_empty() {
            permute_in_place(&mut self.vel_grad, order, seen);
        }
        if !self.switch.is_empty() {
            permute_in_place(&mut self.switch, order, seen);
        }
        if !self.mu.is_empty() {
            permute_in_place(&mut self.mu, order, seen);
        }
    }

    /// Total mass (kg per metre in 2D), summed in index order.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Kinetic energy ½ Σ m u² (J per metre in 2D), summed in index order.
    pub fn kinetic_energy(&self) -> f64 {
        self.kinetic_energy_terms().sum()
    }

    /// Each particle's ½ m |u|², in the arrays' order (J per metre in 2D, J in 3D).
    pub fn kinetic_energy_terms(&self) -> impl Iterator<Item = f64> + '_ {
        self.mass
            .iter()
            .zip(&self.vel)
            .map(|(m, v)| 0.5 * m * v.length_squared())
    }
}

/// The fluid's arrays a force evaluation works on: what it reads of the fluid besides the
/// neighbour set (velocity, mass) and what it writes (the derivatives, and ∇u, the switch
/// and μ where the passes write them). No position and no density: the neighbour set holds
/// the state the evaluation is at, and in a step's second evaluation the fluid's position
/// and density arrays hold the derivatives being written ([`Fluid::lend_state`]).
#[derive(Debug)]
pub struct Derivatives<'a, S: Space = D2> {
    /// Velocity u (m/s).
    pub vel: &'a [S::Vector],
    /// Mass m (kg).
    pub mass: &'a [f64],
    /// Du/Dt (m/s²).
    pub acc: &'a mut Vec<S::Vector>,
    /// Dρ/Dt (kg/m³/s).
    pub drho: &'a mut Vec<f64>,
    /// dr/dt, XSPH included (m/s).
    pub drdt: &'a mut Vec<S::Vector>,
    /// ∂u_a/∂x_b (1/s), where held ([`Fluid::hold_optional`]).
    pub vel_grad: &'a mut Vec<S::Tensor>,
    /// The switch k_i (–), where held.
    pub switch: &'a mut Vec<f64>,
    /// μ_i (Pa·s), where held.
    pub mu: &'a mut Vec<f64>,
}

impl<'a, S: Space> Derivatives<'a, S> {
    fn of(f: &'a mut Fluid<S>) -> Self {
        Self {
            vel: &f.vel,
            mass: &f.mass,
            acc: &mut f.acc,
            drho: &mut f.drho,
            drdt: &mut f.drdt,
            vel_grad: &mut f.vel_grad,
            switch: &mut f.switch,
            mu: &mut f.mu,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// As [`Fluid::switch_of`].
    #[inline]
    pub fn switch_of(&self, i: usize) -> f64 {
        switch_at(self.switch, i)
    }

    /// As [`Fluid::mu_of`].
    #[inline]
    pub fn mu_of(&self, i: usize) -> f64 {
        mu_at(self.mu, i)
    }

    /// As [`Fluid::tau_of`].
    #[inline]
    pub fn tau_of(&self, i: usize) -> S::Tensor {
        tau(self.mu, self.vel_grad, i)
    }

    /// As [`Fluid::hold_optional`].
    pub fn hold_optional(&mut self, grad_u: bool, switch: bool, viscous: bool) {
        hold_optional(self, grad_u, switch, viscous);
    }
}

/// The fluid between [`Fluid::lend_state`] and the final advance: its position and density
/// arrays hold the second evaluation's derivatives, and only [`Lent::derivatives`] and
/// the final advance ([`crate::integrate::advance`]) reach them.
#[derive(Debug)]
#[must_use = "the lent fluid gives its state back only in `Lent::advance`"]
pub struct Lent<'a, S: Space = D2> {
    fluid: &'a mut Fluid<S>,
}

impl<'a, S: Space> Lent<'a, S> {
    /// The arrays of the second evaluation.
    pub fn derivatives(&mut self) -> Derivatives<'_, S> {
        Derivatives::of(self.fluid)
    }

    /// The fluid back, for the step's final advance ([`crate::integrate::advance`], which
    /// takes the [`Lent`] and gives the position and density back).
    pub(crate) fn give_back(self) -> &'a mut Fluid<S> {
        self.fluid
    }

    /// The lent fluid itself, for the row operations of a distributed run
    /// ([`crate::particle_rows`]), which treat every array alike.
    pub(crate) fn fluid_mut(&mut self) -> &mut Fluid<S> {
        self.fluid
    }
}

/// k_i from the switch array, 1 where it is not held.
#[inline]
fn switch_at(switch: &[f64], i: usize) -> f64 {
    switch.get(i).copied().unwrap_or(1.0)
}

/// μ_i from its array, 0 where it is not held.
#[inline]
fn mu_at(mu: &[f64], i: usize) -> f64 {
    mu.get(i).copied().unwrap_or(0.0)
}

/// τ_i = μ_i D_i (Pa) from the arrays μ and ∇u, 0 where μ is not held.
#[inline]
fn tau<M: CoordsTensor>(mu: &[f64], vel_grad: &[M], i: usize) -> M {
    match mu.get(i) {
        Some(&mu) => deformation(&vel_grad[i]) * mu,
        None => M::ZERO,
    }
}

/// [`Fluid::hold_optional`] on the evaluation's arrays.
fn hold_optional<S: Space>(d: &mut Derivatives<'_, S>, grad_u: bool, switch: bool, viscous: bool) {
    fn hold<T: Clone>(v: &mut Vec<T>, n: usize, need: bool, zero: T) {
        if !need {
            *v = Vec::new();
        } else if v.len() != n {
            v.resize(n, zero);
            v.shrink_to_fit();
        }
    }
    let n = d.len();
    hold(d.vel_grad, n, grad_u, S::Tensor::ZERO);
    hold(d.switch, n, switch, 0.0);
    hold(d.mu, n, viscous, 0.0);
}

/// Resizes `v` to `n` (new entries `fill`), growing its allocation to n and 1/256 more
/// rather than doubling it as `Vec::resize` may: the per-source arrays grow by a few images
/// between builds, and a doubled capacity would be held from then on.
pub fn resize_tight<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
    if n > v.capacity() {
        v.reserve_exact(n + n / 256 - v.len());
    }
    v.resize(n, fill);
}

/// Heap bytes a vector holds (its capacity, not its length).
pub fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

impl<S: Space> Fluid<S> {
    /// Heap bytes of all per-particle arrays.
    pub fn heap_bytes(&self) -> usize {
        vec_bytes(&self.id)
            + vec_bytes(&self.pos)
            + vec_bytes(&self.vel)
            + vec_bytes(&self.rho)
            + vec_bytes(&self.mass)
            + vec_bytes(&self.pos_n)
            + vec_bytes(&self.vel_n)
            + vec_bytes(&self.rho_n)
            + vec_bytes(&self.acc)
            + vec_bytes(&self.drho)
            + vec_bytes(&self.drdt)
            + vec_bytes(&self.spare)
            + vec_bytes(&self.vel_grad)
            + vec_bytes(&self.switch)
            + vec_bytes(&self.mu)
    }
}

/// Reusable buffer for [`Fluid::permute`]: one bit per particle.
#[derive(Debug, Default, Clone)]
pub struct PermuteScratch {
    seen: Vec<u64>,
}

impl PermuteScratch {
    /// Heap bytes of the buffer.
    pub fn heap_bytes(&self) -> usize {
        vec_bytes(&self.seen)
    }
}

/// `v[k] = old v[order[k]]` for every k, gathered in parallel into `buf` (as long as `v`;
/// its contents are overwritten), whose allocation is then swapped with `v`'s.
fn gather_swap<T: Copy + Send + Sync>(v: &mut Vec<T>, buf: &mut Vec<T>, order: &[u32]) {
    use rayon::prelude::*;
    assert_eq!(buf.len(), v.len());
    let src = &*v;
    buf.par_iter_mut()
        .zip(order.par_iter())
        .with_min_len(8192)
        .for_each(|(b, &k)| *b = src[k as usize]);
    std::mem::swap(v, buf);
}

/// Reorders `v` in place so that new index `k` holds old index `order[k]`, following the
/// permutation's cycles (one element held aside per cycle, a bit per element to mark the
/// done ones): no second copy of the array.
fn permute_in_place<T: Copy>(v: &mut [T], order: &[u32], seen: &mut Vec<u64>) {
    let n = v.len();
    seen.clear();
    seen.resize(n.div_ceil(64), 0);
    for start in 0..n {
        if seen[start / 64] >> (start % 64) & 1 == 1 {
            continue;
        }
        let held = v[start];
        let mut j = start;
        loop {
            seen[j / 64] |= 1 << (j % 64);
            let k = order[j] as usize;
            if k == start {
                v[j] = held;
                break;
            }
            v[j] = v[k];
            j = k;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn in_place_permutation_equals_the_gather() {
        // A permutation with long and short cycles and fixed points.
        let n = 1000u32;
        let order: Vec<u32> = (0..n).map(|k| (k * 7 + 3) % n).collect();
        let v: Vec<f64> = (0..n).map(|k| k as f64 * 1.5).collect();
        let gathered: Vec<f64> = order.iter().map(|&i| v[i as usize]).collect();
        let mut w = v.clone();
        let mut seen = Vec::new();
        permute_in_place(&mut w, &order, &mut seen);
        assert_eq!(w, gathered);
        let identity: Vec<u32> = (0..n).collect();
        permute_in_place(&mut w, &identity, &mut seen);
        assert_eq!(w, gathered);
    }
}
