//! What a distributed run adds to a step (docs/distributed.md): the ranks' share of the
//! particles, their halos and the reductions, behind one trait so that the step is written
//! once. A single process has no domain and runs exactly the code it ran before; the MPI
//! implementation is [`crate::distributed`] (cargo feature `mpi`).

use super::{Instability, SimSpace, Simulation};
use crate::body::Body;
use crate::neighbors::CellGrid;
use crate::neighbors::grid::bounding_box;
use crate::output::DistributedSummary;
use crate::particles::Fluid;
use crate::space::Coords;
use std::time::Instant;

/// A rank's part of a distributed run.
///
/// The particles of a rank are those of its columns of cells (along x) of the reordering
/// grid, laid out over the box of all ranks' particles; between reorderings the rank keeps
/// them and receives, before each neighbour build, the halo: every other rank's particles
/// within [`Domain::add_halo`]'s width of its own. The rank's arrays stay in the order of
/// the particles' global index (their index in a single process's arrays), so every sum
/// runs over the same terms in the same order as in one process.
pub trait Domain<S: SimSpace>: Send {
    /// This rank and the number of ranks.
    fn rank(&self) -> (usize, usize);

    /// The smallest box holding every rank's box `lo`..`hi` (a rank without points gives
    /// +∞..−∞).
    fn bounds(&self, lo: S::Vector, hi: S::Vector) -> (S::Vector, S::Vector);

    /// At the start, where every rank holds the whole fluid of a single process (its
    /// arrays in that order): keeps this rank's columns of cells of `grid`, the columns cut
    /// so that the ranks hold about as many particles each. `Err` names what cannot be
    /// distributed.
    fn split(&mut self, fluid: &mut Fluid<S>, grid: &CellGrid<S>) -> Result<(), String>;

    /// Gives each particle (the rank's own, no halo held) to the rank of its cell column
    /// of `grid`, the columns cut anew for balance; the arrays arrive in global-index
    /// order.
    fn migrate(&mut self, fluid: &mut Fluid<S>, grid: &CellGrid<S>);

    /// After the rank's own particles were sorted by the cells of `grid`: their global
    /// indices in the order a single process's sort gives.
    fn renumber(&mut self, fluid: &Fluid<S>, grid: &CellGrid<S>);

    /// Appends the other ranks' particles within `width` (m, along x) of this rank's own,
    /// the whole set kept in global-index order. `points` are the x of the points every
    /// rank holds (a body's dummies and wall particles, the sensors) whose sums one rank
    /// computes for all ([`Domain::share`]): each gets an owner, the rank whose particles
    /// span its x or lie nearest, and the owner's halo reaches `width` beyond it too.
    fn add_halo(&mut self, fluid: &mut Fluid<S>, width: f64, points: &[f64]);

    /// The owner of each point of the last [`Domain::add_halo`]'s list (kept until the
    /// next halo).
    fn point_owners(&self) -> &[u32];

    /// Overwrites `values` (`width` numbers a point, for the points `first`.. of the last
    /// halo's list) with their owners' on every rank.
    fn share(&self, first: usize, values: &mut [f64], width: usize);

    /// Every rank's `values` (`width` numbers for each of its `rows`, held rows of the
    /// arrays) on every rank, in the ascending global index of their rows: the order in
    /// which one process would sum them.
    fn in_global_order(&self, rows: &[u32], values: &[f64], width: usize) -> Vec<f64>;

    /// Which rows of the arrays are this rank's own while a halo is held (`None`: no halo).
    fn own_rows(&self) -> Option<&[bool]>;

    /// Ends the halo: which rows were the rank's own (`None`: no halo held), for the
    /// caller to keep only those ([`Fluid::keep_rows`]); [`Domain::last_own_rows`] then
    /// gives them.
    fn end_halo(&mut self) -> Option<&[bool]>;

    /// Which rows of the last halo's arrays (those the neighbour set was built from)
    /// were the rank's own, after [`Domain::end_halo`].
    fn last_own_rows(&self) -> &[bool];

    /// Overwrites the halo rows of `values` (`width` numbers a row, halo held) with their
    /// owners'.
    fn refresh_halo(&mut self, values: &mut [f64], width: usize);

    /// Largest of each entry over the ranks.
    fn max(&self, v: &mut [f64]);

    /// Sum of each entry over the ranks.
    fn sum(&self, v: &mut [u64]);

    /// `v` as rank 0 has it.
    fn broadcast(&self, v: f64) -> f64;

    /// The message of the lowest rank that has one, on every rank (`None` if no rank has).
    fn first_message(&self, mine: Option<String>) -> Option<String>;

    /// Rank 0 gets every rank's own particles in global-index order; the others `None`.
    fn gather(&self, fluid: &Fluid<S>) -> Option<Fluid<S>>;

    /// Rank 0 gets every rank's `values` (one for each own row, no halo held) in
    /// global-index order, the order in which one process would sum them; the others
    /// `None`.
    fn gather_values(&self, values: &[f64]) -> Option<Vec<f64>>;

    /// The global index of each of the rank's own rows (no halo held).
    fn global_indices(&self) -> &[u64];
}

/// The smallest box holding the points of `parts` on every rank (the single process's
/// [`crate::neighbors::CellGrid`] box: the empty parts left out, a unit box if all are).
pub(super) fn global_box<S: SimSpace>(
    d: &dyn Domain<S>,
    parts: &[&[S::Vector]],
) -> (S::Vector, S::Vector) {
    let (lo, hi) = parts
        .iter()
        .filter(|p| !p.is_empty())
        .map(|p| bounding_box(p))
        .fold(
            (
                S::Vector::splat(f64::INFINITY),
                S::Vector::splat(f64::NEG_INFINITY),
            ),
            |(a, b), (c, e)| (a.min(c), b.max(e)),
        );
    let (lo, hi) = d.bounds(lo, hi);
    if lo[0] > hi[0] {
        (S::Vector::ZERO, S::Vector::splat(1.0))
    } else {
        (lo, hi)
    }
}

/// How many of the images mirror one of the rank's own particles.
pub(super) fn own_images<S: SimSpace>(d: &dyn Domain<S>, source: &[u32]) -> u64 {
    d.own_rows().map_or(source.len(), |own| {
        source.iter().filter(|&&i| own[i as usize]).count()
    }) as u64
}

/// The x of a body's points whose sums one rank computes for all, in the order of the
/// halo's point list: its dummies (their extrapolated state and reaction), then its wall
/// particles (their pressure). The sensors' points follow them.
fn body_points<S: SimSpace>(body: Option<&Body<S>>) -> Vec<f64> {
    body.map_or_else(Vec::new, |b| {
        let dummies = b.dummies.pos.iter().map(|p| p[0]);
        dummies
            .chain((0..b.local.len()).map(|k| b.wall_pos(k)[0]))
            .collect()
    })
}

/// The extrapolated state of the body's dummies (method.md (6.6)) as their owners
/// computed it, on every rank.
pub(super) fn share_dummy_state<S: SimSpace>(d: &dyn Domain<S>, b: &mut Body<S>) {
    let dm = &mut b.dummies;
    d.share(0, &mut dm.p, 1);
    d.share(0, &mut dm.rho, 1);
    d.share(0, bytemuck::cast_slice_mut(&mut dm.vel), S::DIM);
}

/// The body's loads of a distributed evaluation on every rank as one process computes
/// them: the repulsion's reaction summed over every rank's pushes in global order, the
/// dummies' reactions and the wall pressures (and sample counts) from their owners.
pub(super) fn share_body_loads<S: SimSpace>(d: &dyn Domain<S>, b: &mut Body<S>) {
    if b.boundary.repels() {
        let (rows, am): (Vec<u32>, Vec<S::Vector>) = b.repelled().iter().copied().unzip();
        let all = d.in_global_order(&rows, bytemuck::cast_slice(&am), S::DIM);
        let all: Vec<S::Vector> = bytemuck::pod_collect_to_vec(&all);
        b.force_interaction = Body::<S>::reaction(all.into_iter());
    }
    let nd = b.dummies.len();
    d.share(0, bytemuck::cast_slice_mut(&mut b.dummy_force), S::DIM);
    let mut pm: Vec<f64> = b
        .wall_p
        .iter()
        .zip(&b.samples)
        .flat_map(|(&p, &n)| [p, f64::from(n)])
        .collect();
    d.share(nd, &mut pm, 2);
    for (k, row) in pm.chunks_exact(2).enumerate() {
        (b.wall_p[k], b.samples[k]) = (row[0], row[1] as u32);
    }
}

/// A distributed run's figures that a single process does not need.
pub(super) struct Distributed<S: SimSpace> {
    /// Images of the rank's own particles at the last neighbour build.
    pub(super) own_images: u64,
    /// Fluid particles over all ranks.
    total: usize,
    /// The rank's own particles while rank 0 holds the gathered fluid
    /// ([`Simulation::enter_global`]).
    stash: Option<Fluid<S>>,
    /// Wall time in halo exchanges and in migrations (s), halo exchanges made and halo
    /// particles received in all.
    halo_s: f64,
    migration_s: f64,
    exchanges: u64,
    halo_rows: u64,
    /// The figures over all ranks, once [`Simulation::reduce_distributed_figures`] ran.
    summary: Option<DistributedSummary>,
    /// The sensors' and gauges' points ([`Simulation::set_field_points`]).
    pub(super) field_points: Vec<S::Vector>,
    /// Their sums at the last [`Simulation::sample_field_points`].
    pub(super) shared_sums: Option<super::sampling::SharedSums>,
}

impl<S: SimSpace> Default for Distributed<S> {
    fn default() -> Self {
        Self {
            own_images: 0,
            total: 0,
            stash: None,
            halo_s: 0.0,
            migration_s: 0.0,
            exchanges: 0,
            halo_rows: 0,
            summary: None,
            field_points: Vec::new(),
            shared_sums: None,
        }
    }
}

impl<S: SimSpace> Simulation<S> {
    /// Makes this simulation a rank's part of a distributed run: keeps the rank's share of
    /// the fluid. `Err` names a case that cannot run distributed (yet) or a number of
    /// ranks that cannot share it.
    pub fn distribute(&mut self, mut domain: Box<dyn Domain<S>>) -> Result<(), String> {
        let c = &self.case;
        let refuse = |what: &str| {
            Err(format!(
                "{what} does not run distributed yet (docs/distributed.md); run it in one process"
            ))
        };
        if c.shifting.is_on() {
            return refuse("particle shifting ([shifting])");
        }
        if c.tank.periodic_x {
            return refuse("tank.periodic_x = true");
        }
        let (radius, per) = (self.radius(), self.case.numerics.cells_per_support);
        self.distributed.total = self.fluid.len();
        let (lo, hi) = bounding_box(&self.fluid.pos);
        self.sources.grid.set_bounds(Some((lo, hi)));
        self.sources.grid.lay_out(lo, hi, radius, per);
        domain.split(&mut self.fluid, &self.sources.grid)?;
        self.domain = Some(domain);
        Ok(())
    }

    /// This rank and the number of ranks ((0, 1) in a single process).
    pub fn rank(&self) -> (usize, usize) {
        self.domain.as_ref().map_or((0, 1), |d| d.rank())
    }

    /// Fluid particles in the whole run (over all ranks).
    pub fn total_particles(&self) -> usize {
        match &self.domain {
            Some(_) => self.distributed.total,
            None => self.fluid.len(),
        }
    }

    /// `v` as rank 0 has it (`v` itself in a single process).
    pub fn from_rank_0(&self, v: f64) -> f64 {
        self.domain.as_ref().map_or(v, |d| d.broadcast(v))
    }

    /// Gathers the whole fluid, in a single process's order, for the outputs: on rank 0
    /// the simulation holds it until [`Simulation::leave_global`] (true: this rank writes
    /// the outputs); the other ranks get false. A single process holds it already.
    pub fn enter_global(&mut self) -> bool {
        let Some(d) = &self.domain else {
            return true;
        };
        match d.gather(&self.fluid) {
            Some(all) => {
                self.distributed.stash = Some(std::mem::replace(&mut self.fluid, all));
                true
            }
            None => false,
        }
    }

    /// A distributed rank's global index of each of its own particles (their index in a
    /// single process's arrays); none in a single process.
    pub fn global_indices(&self) -> Option<&[u64]> {
        self.domain.as_ref().map(|d| d.global_indices())
    }

    /// The message of the lowest rank that has one, on every rank (all ranks call it); a
    /// single process's own.
    pub fn first_message(&self, mine: Option<String>) -> Option<String> {
        match &self.domain {
            Some(d) => d.first_message(mine),
            None => mine,
        }
    }

    /// Whether this simulation is a rank's part of a distributed run (`mpirun -n 1`
    /// included).
    pub fn is_distributed(&self) -> bool {
        self.domain.is_some()
    }

    /// Back to the rank's own particles after [`Simulation::enter_global`].
    pub fn leave_global(&mut self) {
        if let Some(own) = self.distributed.stash.take() {
            self.fluid = own;
        }
    }

    /// The reordering's first part in a distributed run: the box of every rank's fluid,
    /// the grid laid over it and the particles moved to the ranks of their columns.
    pub(super) fn migrate(&mut self) {
        let (radius, per) = (self.radius(), self.case.numerics.cells_per_support);
        let Some(d) = &mut self.domain else {
            return;
        };
        let (lo, hi) = global_box(d.as_ref(), &[&self.fluid.pos]);
        self.sources.grid.set_bounds(Some((lo, hi)));
        self.sources.grid.lay_out(lo, hi, radius, per);
        let t0 = Instant::now();
        d.migrate(&mut self.fluid, &self.sources.grid);
        self.distributed.migration_s += t0.elapsed().as_secs_f64();
    }

    /// The halo of a distributed run before a neighbour build: every particle of another
    /// rank whose cell, or whose mirror image's cell, can be within the support of one of
    /// this rank's: 2 (support + cell) from its own along x (docs/distributed.md). The
    /// points one rank reads for all ([`body_points`]) are owned and reached as particles.
    pub(super) fn add_halo(&mut self) {
        let (radius, per) = (self.radius(), self.case.numerics.cells_per_support);
        let width = 2.0 * (radius + radius / per as f64);
        if let Some(d) = &mut self.domain {
            let mut points = body_points(self.body.as_ref());
            points.extend(self.distributed.field_points.iter().map(|p| p[0]));
            let (t0, own) = (Instant::now(), self.fluid.len());
            d.add_halo(&mut self.fluid, width, &points);
            let f = &mut self.distributed;
            f.halo_s += t0.elapsed().as_secs_f64();
            f.exchanges += 1;
            f.halo_rows += (self.fluid.len() - own) as u64;
        }
    }

    /// Combines every rank's decomposition figures (all ranks call it, at the end of a
    /// run); [`Simulation::distributed_summary`] then gives them.
    pub fn reduce_distributed_figures(&mut self) {
        let Some(d) = &self.domain else {
            return;
        };
        let f = &self.distributed;
        let steps = self.step.max(1) as f64;
        let passes = self.times.rates + self.times.forces;
        let mut times = [f.halo_s / steps, f.migration_s / steps, passes, -passes];
        d.max(&mut times);
        let mut counts = [f.halo_rows, self.fluid.len() as u64];
        d.sum(&mut counts);
        let ranks = d.rank().1;
        let per_exchange = counts[0] as f64 / (f.exchanges.max(1) * ranks as u64) as f64;
        self.distributed.summary = Some(DistributedSummary {
            ranks,
            halo_s_per_step: times[0],
            migration_s_per_step: times[1],
            halo_particles_per_exchange: per_exchange,
            halo_fraction: per_exchange / (counts[1] as f64 / ranks as f64),
            force_pass_imbalance: times[2] / (-times[3]).max(1e-300),
        });
    }

    /// A distributed run's figures over all ranks (after
    /// [`Simulation::reduce_distributed_figures`]); none in a single process.
    pub fn distributed_summary(&self) -> Option<DistributedSummary> {
        self.distributed.summary
    }

    /// The end of a distributed step: the step's counts summed over the ranks, and one
    /// verdict for all (the lowest failing rank's reason). A single process keeps its own.
    pub(super) fn sum_over_ranks(
        &mut self,
        verdict: Result<(), Instability>,
    ) -> Result<(), Instability> {
        let Some(d) = &self.domain else {
            return verdict;
        };
        let mut e = [self.viscous.mu_max, self.viscous.nu_max];
        d.max(&mut e);
        (self.viscous.mu_max, self.viscous.nu_max) = (e[0], e[1]);
        let mut v = [
            self.last.shepard_fallbacks as u64,
            self.distributed.own_images,
            self.last.wall_reflections as u64,
        ];
        d.sum(&mut v);
        self.last.shepard_fallbacks = v[0] as usize;
        self.last.images = v[1] as usize;
        self.last.wall_reflections = v[2] as usize;
        let (rank, _) = d.rank();
        let mine = verdict.err().map(|e| format!("{} (rank {rank})", e.reason));
        match d.first_message(mine) {
            None => Ok(()),
            Some(reason) => Err(Instability {
                reason,
                particles: Vec::new(),
            }),
        }
    }
}
