//! The one map abstraction every analysis is written over: a return map on an energy level,
//! x ↦ P(x) with x ∈ ℝᴺ, its exact linearisation, and families of such maps in one parameter.
//!
//! Every map of the model conserves energy, so each is written on one energy level, where its
//! state has N dimensions: N = 1 for the point mass (the touchdown angle δ at the conserved
//! speed, (2.20) and (2.6)), N = 3 for the pitching body ((δ, θ, θ̇), section 2.3). An analysis
//! that needs a fixed point, a multiplier, a tangent iteration or a branch asks the map for
//! [`ReturnMap::step`] and [`ReturnMap::linearise`] only, and so works for any map: another
//! Poincaré section, or a map with a leg-placement policy, is one more implementation (or an
//! adapter over one), not another case in every analysis.
//!
//! What only some maps have is a capability they declare: [`ReturnMap::inside`] for a domain
//! with edges (the touchdown range), [`Family::boundary`] for a branch that ends at such an
//! edge, and the point mass's stumble margin ([`crate::maps::point_mass::Gap`]).

use crate::base::error::Error;
use crate::base::status::Status;
use nalgebra::{SMatrix, SVector};

/// A state on the energy level.
pub type State<const N: usize> = SVector<f64, N>;
/// A Jacobian on the energy level.
pub type Jacobian<const N: usize> = SMatrix<f64, N, N>;

/// A step with its exact derivatives.
pub trait Linearisation<const N: usize>: Clone + Send + Sync {
    /// P(x).
    fn next(&self) -> State<N>;
    /// ∂P/∂x in the map's own coordinates (what a Newton iteration on P(x) = x needs).
    fn jacobian(&self) -> Jacobian<N>;
    /// The return map's Jacobian on the energy level, whose eigenvalues are the multipliers.
    /// It is [`Linearisation::jacobian`] where the map's coordinates are the level's (see
    /// [`ReturnMap::coordinates_on_level`]).
    fn on_level(&self) -> Jacobian<N> {
        self.jacobian()
    }
    /// ∂(P(x) − x)/∂x, the Jacobian of the fixed-point residual.
    fn residual_jacobian(&self) -> Jacobian<N> {
        self.jacobian() - Jacobian::<N>::identity()
    }
}

/// The plain linearisation: P(x) and ∂P/∂x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearised<const N: usize> {
    /// P(x).
    pub next: State<N>,
    /// ∂P/∂x.
    pub jacobian: Jacobian<N>,
}

impl<const N: usize> Linearisation<N> for Linearised<N> {
    fn next(&self) -> State<N> {
        self.next
    }
    fn jacobian(&self) -> Jacobian<N> {
        self.jacobian
    }
}

/// A return map on an energy level, its parameters fixed.
pub trait ReturnMap<const N: usize>: Sync {
    /// What [`ReturnMap::linearise`] returns: at least P and its Jacobian; a map may keep more
    /// (the pitching body keeps its touchdown states and the full four-dimensional Jacobian).
    type Linear: Linearisation<N>;
    /// The full state the level is a reduction of.
    type Full;

    /// Whether the map's coordinates are those of the energy level: its Newton Jacobian is the
    /// multipliers' matrix, so that a multiplier 1 is a fold of its fixed points in any
    /// parameter. (The pitching map at a given touchdown speed is not: the speed is fixed, the
    /// level is not.)
    fn coordinates_on_level(&self) -> bool {
        true
    }

    /// One step x ↦ P(x), or the status where P is undefined.
    fn step(&self, x: &State<N>) -> Result<State<N>, Status>;

    /// One step with its exact Jacobian.
    fn linearise(&self, x: &State<N>) -> Result<Self::Linear, Status>;

    /// a − b as a fixed-point residual: a coordinate that is an angle compares on the circle.
    fn difference(&self, a: &State<N>, b: &State<N>) -> State<N> {
        a - b
    }

    /// The scale of each coordinate near `x` (radians for angles; a rate's error grows with
    /// it): Newton steps and arclengths are measured in x / scale.
    fn scale(&self, _x: &State<N>) -> State<N> {
        State::<N>::repeat(1.0)
    }

    /// Whether x is inside the map's domain (the touchdown range, for the point mass): a branch
    /// of fixed points that leaves it ends there.
    fn inside(&self, _x: &State<N>) -> bool {
        true
    }

    /// The full state of x (touchdown speed included), or `None` where the level holds none.
    fn full(&self, x: &State<N>) -> Option<Self::Full>;

    /// The state on this map's level of a full state, or `None` off the level.
    fn reduce(&self, full: &Self::Full) -> Option<State<N>>;
}

/// Where a branch of fixed points meets the edge of the map's domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Boundary<const N: usize> {
    /// Not at an edge.
    None,
    /// At the edge: the branch ends at its last point.
    Reached,
    /// Approaching the edge at `at`, where the map's derivative diverges and steps shrink: the
    /// branch's limit is the parameter value at which the map at `at` becomes undefined.
    Limit {
        /// The edge's state.
        at: State<N>,
    },
}

/// A family of return maps in one parameter p: what continuation and parameter scans follow.
pub trait Family<const N: usize>: Sync {
    /// The map at one parameter value.
    type Map<'a>: ReturnMap<N>
    where
        Self: 'a;

    /// The map at parameter value `p` (an error where p is outside its valid range).
    fn at(&self, p: f64) -> Result<Self::Map<'_>, Error>;

    /// The linearisation at (x, p) with the exact ∂P/∂p, for the parameters whose derivative
    /// the map carries (the speed); `None` for the others, whose derivative is a central
    /// difference of relative step [`Family::difference_step`].
    #[allow(clippy::type_complexity)]
    fn with_parameter_derivative(
        &self,
        _p: f64,
        _x: &State<N>,
    ) -> Option<Result<(<Self::Map<'_> as ReturnMap<N>>::Linear, State<N>), Status>> {
        None
    }

    /// The relative step of the central difference in p: about the square root of the map's
    /// rounding level, smaller where a branch's end is a boundary layer.
    fn difference_step(&self) -> f64;

    /// The noise level of a corrector's Newton update (the map's rounding level, in scaled
    /// units), below which a stalled iteration has converged.
    fn noise(&self) -> f64;

    /// Whether the fixed point x at p is at the edge of the map's domain.
    fn boundary(&self, _x: &State<N>, _p: f64) -> Boundary<N> {
        Boundary::None
    }
}

/// The n-th iterate of a map whose coordinates are its level's: Pⁿ with the chain rule.
pub struct Iterate<'a, M> {
    /// The map.
    pub map: &'a M,
    /// n ≥ 1.
    pub n: usize,
}

impl<const N: usize, M: ReturnMap<N, Linear = Linearised<N>>> ReturnMap<N> for Iterate<'_, M> {
    type Linear = Linearised<N>;
    type Full = M::Full;

    fn step(&self, x: &State<N>) -> Result<State<N>, Status> {
        let mut y = *x;
        for _ in 0..self.n {
            y = self.map.step(&y)?;
        }
        Ok(y)
    }

    fn linearise(&self, x: &State<N>) -> Result<Linearised<N>, Status> {
        let mut out = Linearised {
            next: *x,
            jacobian: Jacobian::<N>::identity(),
        };
        for _ in 0..self.n {
            let l = self.map.linearise(&out.next)?;
            out = Linearised {
                next: l.next,
                jacobian: l.jacobian * out.jacobian,
            };
        }
        Ok(out)
    }

    fn difference(&self, a: &State<N>, b: &State<N>) -> State<N> {
        self.map.difference(a, b)
    }

    fn scale(&self, x: &State<N>) -> State<N> {
        self.map.scale(x)
    }

    fn inside(&self, x: &State<N>) -> bool {
        self.map.inside(x)
    }

    fn full(&self, x: &State<N>) -> Option<Self::Full> {
        self.map.full(x)
    }

    fn reduce(&self, full: &Self::Full) -> Option<State<N>> {
        self.map.reduce(full)
    }
}
