//! The analysis layer, over the maps: fixed points and periodic orbits, continuation of
//! branches and their bifurcations, Lyapunov exponents, basins and orbit diagrams, for the
//! point mass and the pitching body, and the atlas of all of them over many speeds.

pub mod arclength;
pub mod atlas;
pub mod basins;
pub mod continuation;
pub mod fixed_points;
pub mod lyapunov;
pub mod orbit_diagram;
pub mod pitch_branches;
pub mod pitch_gaits;
pub mod pitch_symmetric;
pub mod starts;
