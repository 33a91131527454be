//! Leg-spring laws given by the user: a formula compiled to a tape ([`CustomSpring`]), or
//! functions of the host language ([`CallableSpring`]).
//!
//! Only the quadrature (2.10) and the stance dynamics (2.4) see the potential, so a law is
//! complete with V, its derivatives and the divided difference W[x, y] of W = η² V. A formula's
//! derivatives are exact (dual numbers through the tape), and its W[x, y] comes from
//! divided-difference arithmetic, free of the cancellation of (W(x) − W(y))/(x − y) as x → y.

pub mod parse;
pub mod tape;

use crate::base::error::{Error, short};
use crate::model::spring::{Kinetic, Spring};
use crate::numerics::scalar::Scalar;
use num_dual::{Dual2_64, Dual3_64, Dual64};
use parse::{Node, RESERVED, fold, parse};
use std::any::Any;
use std::collections::HashSet;
use std::fmt;
use std::sync::Arc;
use tape::Tape;

/// A potential V(η) written as a formula in `eta`, `eta0` and named parameters, for example
/// `k/2*(eta - eta0)^2 + a/4*(eta - eta0)^4`.
///
/// The formula is parsed once and compiled to a tape with the parameters folded in; a hopper
/// binds it to its rest length η0 ([`Spring::bind`]), which folds η0 in too and checks the law
/// on (0, η0]. Cloning is cheap (the compiled law is shared).
///
/// Limits, far beyond real laws (a few hundred characters, a few dozen levels) and checked
/// before any other work: a formula has at most [`parse::MAX_CHARS`] (10 000) characters, nests
/// at most [`parse::MAX_DEPTH`] (256) operations, function calls and `if`s in one another (a sum
/// or product of n terms nests n − 1, as it is read left to right; parentheses alone do not
/// count), and compiles to at most [`tape::MAX_LEN`] (512) instructions. A formula beyond them
/// is refused with [`Error::InvalidLaw`], which names the limit and the position where it was
/// passed. Within them, parsing and compiling take time linear in the formula's length, and no
/// pass over it, nor dropping it, goes deep into the stack: the deepest law is built, bound and
/// run within 256 KiB of stack, in a debug build too (a thread's default is 2 MiB).
#[derive(Clone)]
pub struct CustomSpring {
    law: Arc<Law>,
}

struct Law {
    source: String,
    names: Vec<String>,
    values: Vec<f64>,
    checked: bool,
    /// The parse tree, shared by the law's bindings.
    node: Arc<Node>,
    /// η0 as an input: what an unbound law evaluates.
    free: Tape,
    /// The tape with η0 folded in, for the hopper's η0.
    bound: Option<(f64, Tape)>,
}

impl fmt::Debug for CustomSpring {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CustomSpring({:?}", self.law.source)?;
        for (n, v) in self.law.names.iter().zip(&self.law.values) {
            write!(f, ", {n}={v:?}")?;
        }
        if self.law.checked {
            write!(f, ", checked=true")?;
        }
        write!(f, ")")
    }
}

impl PartialEq for CustomSpring {
    fn eq(&self, other: &Self) -> bool {
        let (a, b) = (&self.law, &other.law);
        a.source == b.source && a.names == b.names && a.values == b.values && a.checked == b.checked
    }
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
}

/// Which of `n` parameters the formula uses, in one pass.
fn used(node: &Node, n: usize) -> Vec<bool> {
    let mut used = vec![false; n];
    fold(node, |node, _: &[()]| {
        if let Node::Param(i) = node {
            used[*i] = true;
        }
    });
    used
}

/// The formula with a caret under character `position`.
fn pointed(source: &str, position: usize) -> String {
    let pad: String = source
        .chars()
        .take(position)
        .map(|c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    format!("\n    {source}\n    {pad}^")
}

impl CustomSpring {
    /// Parses and compiles `source` with the parameters `params` (name, value).
    ///
    /// With `checked`, binding to a hopper also refuses a law whose force −V′ does not push
    /// the leg outwards at every sampled η in (0, η0).
    pub fn new(source: &str, params: &[(&str, f64)], checked: bool) -> Result<Self, Error> {
        let mut names: Vec<String> = Vec::with_capacity(params.len());
        let mut seen = HashSet::with_capacity(params.len());
        for &(name, value) in params {
            if !is_identifier(name) || RESERVED.contains(&name) {
                return Err(Error::InvalidLaw(format!(
                    "parameter name {name:?} is not allowed: a parameter is named by a letter or \
                     '_' followed by letters, digits or '_', and not by one of {}",
                    RESERVED.join(", ")
                )));
            }
            if !seen.insert(name) {
                return Err(Error::InvalidLaw(format!(
                    "parameter {name} is given twice"
                )));
            }
            if !value.is_finite() {
                return Err(Error::InvalidLaw(format!(
                    "parameter {name} must be finite; got {}",
                    short(value)
                )));
            }
            names.push(name.to_owned());
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let node = parse(source, &refs).map_err(|e| {
            // A formula over a limit is long: one line says where, a picture of it would not.
            let picture = if e.limit {
                String::new()
            } else {
                format!(":{}", pointed(source, e.position))
            };
            Error::InvalidLaw(format!(
                "expression: {} at position {}{picture}",
                e.message, e.position
            ))
        })?;
        if let Some(i) = used(&node, names.len()).iter().position(|u| !u) {
            return Err(Error::InvalidLaw(format!(
                "parameter {} does not appear in the expression {source:?}",
                names[i]
            )));
        }
        let values: Vec<f64> = params.iter().map(|p| p.1).collect();
        let free = Tape::compile(&node, &values, None).map_err(Error::InvalidLaw)?;
        Ok(Self {
            law: Arc::new(Law {
                source: source.to_owned(),
                names,
                values,
                checked,
                node: Arc::new(node),
                free,
                bound: None,
            }),
        })
    }

    /// The formula as given.
    pub fn source(&self) -> &str {
        &self.law.source
    }

    /// The parameters, in the order given.
    pub fn parameters(&self) -> impl Iterator<Item = (&str, f64)> {
        self.law
            .names
            .iter()
            .map(String::as_str)
            .zip(self.law.values.iter().copied())
    }

    /// Whether binding checks the force's direction.
    pub fn checked(&self) -> bool {
        self.law.checked
    }

    /// The rest length the law is bound to, if any.
    pub fn bound_to(&self) -> Option<f64> {
        self.law.bound.as_ref().map(|b| b.0)
    }

    /// The number of tape instructions evaluated per call (after folding and sharing).
    pub fn tape_len(&self, eta0: f64) -> usize {
        self.tape(eta0).len()
    }

    /// V with its first derivative, from one pass in dual numbers (s's seed is −1: s = η0 − η).
    #[inline]
    fn first_order(&self, eta: f64, s: f64, eta0: f64) -> Dual64 {
        self.tape(eta0).eval(
            Dual64::new(eta, 1.0),
            Dual64::new(s, -1.0),
            Dual64::from(eta0),
        )
    }

    #[inline]
    fn tape(&self, eta0: f64) -> &Tape {
        match &self.law.bound {
            Some((e, t)) if *e == eta0 => t,
            _ => &self.law.free,
        }
    }
}

impl Spring for CustomSpring {
    fn constant(&self, name: &str) -> Option<f64> {
        let i = self.law.names.iter().position(|n| n == name)?;
        Some(self.law.values[i])
    }

    fn with_constant(&self, name: &str, value: f64) -> Option<Result<Self, Error>> {
        let i = self.law.names.iter().position(|n| n == name)?;
        let mut params: Vec<(&str, f64)> = self.parameters().collect();
        params[i].1 = value;
        Some(Self::new(&self.law.source, &params, self.law.checked))
    }

    fn bind(self, eta0: f64) -> Result<Self, Error> {
        if self.bound_to() == Some(eta0) {
            return Ok(self);
        }
        let law = &self.law;
        let tape = Tape::compile(&law.node, &law.values, Some(eta0)).map_err(Error::InvalidLaw)?;
        let bound = Self {
            law: Arc::new(Law {
                source: law.source.clone(),
                names: law.names.clone(),
                values: law.values.clone(),
                checked: law.checked,
                node: Arc::clone(&law.node),
                free: law.free.clone(),
                bound: Some((eta0, tape)),
            }),
        };
        validate(
            &bound,
            eta0,
            law.checked,
            &format!("V(eta) = {}", law.source),
        )?;
        Ok(bound)
    }

    #[inline]
    fn potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        if T::DERIVATIVES {
            let d = self.first_order(eta.value(), s.value(), eta0);
            eta.lift(d.re, d.eps, 0.0)
        } else {
            T::from(self.tape(eta0).eval(eta.value(), s.value(), eta0))
        }
    }

    #[inline]
    fn dpotential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        let t = self.tape(eta0);
        if T::DERIVATIVES {
            let d = t.eval(
                Dual2_64::new(eta.value(), 1.0, 0.0),
                Dual2_64::new(s.value(), -1.0, 0.0),
                Dual2_64::from(eta0),
            );
            eta.lift(d.v1, d.v2, 0.0)
        } else {
            T::from(self.first_order(eta.value(), s.value(), eta0).eps)
        }
    }

    #[inline]
    fn potential_and_derivative(&self, eta: f64, s: f64, eta0: f64) -> (f64, f64) {
        let d = self.first_order(eta, s, eta0);
        (d.re, d.eps)
    }

    #[inline]
    fn d2potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        let t = self.tape(eta0);
        let d = t.eval(
            Dual3_64::new(eta.value(), 1.0, 0.0, 0.0),
            Dual3_64::new(s.value(), -1.0, 0.0, 0.0),
            Dual3_64::from(eta0),
        );
        eta.lift(d.v2, d.v3, 0.0)
    }

    #[inline]
    fn w_divided_difference<T: Scalar>(&self, x: T, sx: T, y: T, sy: T, eta0: f64) -> T {
        if x.value() == y.value() {
            // W′(x) = 2 x V + x² V′.
            return x * self.potential(x, sx, eta0) * 2.0 + x * x * self.dpotential(x, sx, eta0);
        }
        // (η² V)[x, y] = (x + y) V(x) + y² V[x, y].
        let v = self.tape(eta0).slope(x, sx, y, sy, eta0);
        (x + y) * v.x + y * y * v.d
    }

    #[inline]
    fn g_divided_difference_panel<T: Scalar, const N: usize>(
        &self,
        k: &Kinetic<T>,
        x: &[T; N],
        sx: &[T; N],
        y: T,
        sy: T,
        eta0: f64,
    ) -> [T; N] {
        let v = self.tape(eta0).slope_panel(x, sx, y, sy, eta0);
        std::array::from_fn(|l| {
            if x[l].value() == y.value() {
                return self.g_divided_difference(k, x[l], sx[l], y, sy, eta0);
            }
            let w = (x[l] + y) * v[l].x + y * y * v[l].d;
            x[l] + y - k.eps * w
        })
    }
}

/// A potential known through functions of the host (Python functions, in the bindings).
pub trait Potential: Send + Sync + fmt::Debug {
    /// [V, V′, V″, V‴] at η: those up to `order` must be set (the rest may be anything); NaN
    /// where the law is undefined or its function failed.
    fn eval(&self, eta: f64, order: usize) -> [f64; 4];

    /// The object itself, so that the host can recover its own type (and its errors).
    fn as_any(&self) -> &dyn Any;
}

/// A law given by functions V, V′ (and V″) of the host language: as general as the host, and as
/// slow (each evaluation is a call into it).
#[derive(Clone, Debug)]
pub struct CallableSpring {
    f: Arc<dyn Potential>,
    checked: bool,
}

impl PartialEq for CallableSpring {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::addr_eq(Arc::as_ptr(&self.f), Arc::as_ptr(&other.f))
            && self.checked == other.checked
    }
}

impl CallableSpring {
    /// A law evaluated by `f`; `checked` as for [`CustomSpring::new`].
    pub fn new(f: Arc<dyn Potential>, checked: bool) -> Self {
        Self { f, checked }
    }

    /// The host's functions.
    pub fn potential_fn(&self) -> &Arc<dyn Potential> {
        &self.f
    }

    /// Whether binding checks the force's direction.
    pub fn checked(&self) -> bool {
        self.checked
    }
}

impl Spring for CallableSpring {
    fn bind(self, eta0: f64) -> Result<Self, Error> {
        validate(&self, eta0, self.checked, "the potential function")?;
        Ok(self)
    }

    fn potential<T: Scalar>(&self, eta: T, _s: T, _eta0: f64) -> T {
        if T::DERIVATIVES {
            let r = self.f.eval(eta.value(), 1);
            eta.lift(r[0], r[1], 0.0)
        } else {
            T::from(self.f.eval(eta.value(), 0)[0])
        }
    }

    fn dpotential<T: Scalar>(&self, eta: T, _s: T, _eta0: f64) -> T {
        if T::DERIVATIVES {
            let r = self.f.eval(eta.value(), 2);
            eta.lift(r[1], r[2], 0.0)
        } else {
            T::from(self.f.eval(eta.value(), 1)[1])
        }
    }

    fn d2potential<T: Scalar>(&self, eta: T, _s: T, _eta0: f64) -> T {
        if T::DERIVATIVES {
            let r = self.f.eval(eta.value(), 3);
            eta.lift(r[2], r[3], 0.0)
        } else {
            T::from(self.f.eval(eta.value(), 2)[2])
        }
    }
}

/// The leg lengths at which a law is checked, as fractions of η0: geometric towards η = 0,
/// uniform over the leg, and geometric towards rest length.
fn sample_fractions() -> Vec<f64> {
    let mut t: Vec<f64> = (0..48)
        .map(|i| 10f64.powf(-6.0 + 6.0 * f64::from(i) / 48.0))
        .collect();
    t.extend((1..256).map(|i| f64::from(i) / 256.0));
    t.extend((1..=8).map(|k| 1.0 - 10f64.powi(-k)));
    t.sort_by(f64::total_cmp);
    t
}

/// Checks a law on (0, η0]: finite V, V′, V″ at the sampled lengths, V(η0) = 0 to rounding
/// (no energy stored at rest length, so touchdown and liftoff conserve kinetic energy), and,
/// when `checked`, V′ < 0 inside (the force pushes the leg outwards).
pub fn validate<S: Spring>(law: &S, eta0: f64, checked: bool, what: &str) -> Result<(), Error> {
    let mut scale: f64 = 0.0;
    let at = |eta: f64| {
        let s = eta0 - eta;
        (
            law.potential(eta, s, eta0),
            law.dpotential(eta, s, eta0),
            law.d2potential(eta, s, eta0),
        )
    };
    let fractions = sample_fractions();
    for (k, &t) in fractions.iter().chain(std::iter::once(&1.0)).enumerate() {
        let eta = if k == fractions.len() { eta0 } else { eta0 * t };
        let (v, dv, d2v) = at(eta);
        if !(v.is_finite() && dv.is_finite() && d2v.is_finite()) {
            return Err(Error::InvalidLaw(format!(
                "{what} is not finite at eta = {} (eta0 = {}): V = {}, V' = {}, V'' = {}; a \
                 leg-spring law must be finite with finite derivatives on (0, eta0]",
                short(eta),
                short(eta0),
                short(v),
                short(dv),
                short(d2v)
            )));
        }
        if eta >= 0.5 * eta0 {
            scale = scale.max(v.abs()).max((dv * eta0).abs());
        }
        if checked && eta < eta0 && dv >= 0.0 {
            return Err(Error::InvalidLaw(format!(
                "{what} does not push the leg outwards at eta = {} (eta0 = {}): V' = {} >= 0 \
                 (checked=True asks for V' < 0 on (0, eta0))",
                short(eta),
                short(eta0),
                short(dv)
            )));
        }
    }
    let v0 = at(eta0).0;
    if v0.abs() > 64.0 * f64::EPSILON * scale {
        return Err(Error::InvalidLaw(format!(
            "{what} stores energy at rest length: V(eta0) = {} at eta0 = {}, where it must be 0 \
             (subtract V(eta0), so that touchdown and liftoff conserve kinetic energy)",
            short(v0),
            short(eta0)
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
