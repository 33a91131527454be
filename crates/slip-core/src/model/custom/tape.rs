//! A formula compiled to a straight-line program (a tape), evaluated over any number type.
//!
//! Compilation folds the parameters (and η0, once the law is bound to a hopper) into constants,
//! shares repeated subexpressions, and reads the compression `eta0 - eta` from the core's
//! accurate compression s instead of subtracting (near rest length s carries full
//! relative precision, η0 − η does not). The tape is evaluated by [`Tape::eval`] over `f64` and
//! dual numbers (values and exact derivatives) and by [`Tape::slope`] in divided-difference
//! arithmetic (the cancellation-free W[x, y] of the sweep quadrature).

use super::parse::{Bin, Cmp, Func, Node, fold};
use num_dual::DualNum;
use std::collections::HashMap;

/// One instruction; operands index earlier instructions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    Eta,
    /// The compression s = η0 − η.
    S,
    Eta0,
    Const(f64),
    Add(u16, u16),
    Sub(u16, u16),
    Mul(u16, u16),
    Div(u16, u16),
    AddC(u16, f64),
    MulC(u16, f64),
    /// c − a.
    CSub(f64, u16),
    /// a / c.
    DivC(u16, f64),
    /// c / a.
    CDiv(f64, u16),
    Neg(u16),
    Powi(u16, i32),
    Powf(u16, f64),
    Call(Func, u16),
    Min(u16, u16),
    Max(u16, u16),
    /// if a cmp b then x else y.
    Select(Cmp, u16, u16, u16, u16),
    /// f(η) − f(η0) for the k-th subtape f, as −s f[η, η0] (no cancellation near rest length).
    FromRest(u16),
}

impl Op {
    fn key(&self) -> (u8, [u64; 4]) {
        let b = |x: f64| x.to_bits();
        let u = |i: u16| u64::from(i);
        match *self {
            Op::Eta => (0, [0; 4]),
            Op::S => (1, [0; 4]),
            Op::Eta0 => (2, [0; 4]),
            Op::Const(c) => (3, [b(c), 0, 0, 0]),
            Op::Add(x, y) => (4, [u(x), u(y), 0, 0]),
            Op::Sub(x, y) => (5, [u(x), u(y), 0, 0]),
            Op::Mul(x, y) => (6, [u(x), u(y), 0, 0]),
            Op::Div(x, y) => (7, [u(x), u(y), 0, 0]),
            Op::AddC(x, c) => (8, [u(x), b(c), 0, 0]),
            Op::MulC(x, c) => (9, [u(x), b(c), 0, 0]),
            Op::CSub(c, x) => (10, [u(x), b(c), 0, 0]),
            Op::DivC(x, c) => (11, [u(x), b(c), 0, 0]),
            Op::CDiv(c, x) => (12, [u(x), b(c), 0, 0]),
            Op::Neg(x) => (13, [u(x), 0, 0, 0]),
            Op::Powi(x, n) => (14, [u(x), u64::from(n.cast_unsigned()), 0, 0]),
            Op::Powf(x, c) => (15, [u(x), b(c), 0, 0]),
            Op::Call(f, x) => (16, [u(x), f as u64, 0, 0]),
            Op::Min(x, y) => (17, [u(x), u(y), 0, 0]),
            Op::Max(x, y) => (18, [u(x), u(y), 0, 0]),
            Op::Select(c, a, b2, x, y) => (19, [u(a) | (c as u64) << 32, u(b2), u(x), u(y)]),
            Op::FromRest(k) => (20, [u(k), 0, 0, 0]),
        }
    }
}

/// The longest tape accepted (instructions after folding and sharing).
pub const MAX_LEN: usize = 512;

/// A compiled formula.
#[derive(Debug, Clone, PartialEq)]
pub struct Tape {
    ops: Vec<Op>,
    /// The functions f of the [`Op::FromRest`] differences, with f(η0).
    subs: Vec<(Tape, f64)>,
    /// The same formula without [`Op::FromRest`], for divided differences (when it has any).
    flat: Option<Box<Tape>>,
}

/// A compiled value: a constant (folded) or an instruction.
#[derive(Clone, Copy)]
enum Val {
    C(f64),
    R(u16),
}

/// The deepest nesting of differences from rest length read as such ([`Op::FromRest`] within
/// the subtape of another): each level is a nested call when the tape runs, so deeper ones are
/// plain subtractions. Laws nest two or three.
const MAX_REST_NESTING: usize = 2;

/// f(η0) for each left operand f of a subtraction that depends on η, by the operand's address.
type RestValues = HashMap<*const Node, f64>;

/// The values at rest length that the compiler needs, in one pass over the tree: what compiling
/// each subexpression with η replaced by η0 would fold to.
fn rest_values(root: &Node, params: &[f64], eta0: f64) -> RestValues {
    let mut out = RestValues::new();
    // (whether the subexpression depends on η, its value at rest length) for each node.
    fold(root, |n, c: &[(bool, f64)]| {
        let v = |i: usize| c[i].1;
        let value = match n {
            Node::Num(x) => *x,
            Node::Param(i) => params[*i],
            Node::Eta | Node::Eta0 => eta0,
            Node::Neg(_) => -v(0),
            Node::Call(f, _) => call(*f, v(0)),
            Node::Bin(op, a, _) => {
                if *op == Bin::Sub && c[0].0 {
                    out.insert(std::ptr::from_ref::<Node>(a), v(0));
                }
                constant(*op, v(0), v(1))
            }
            Node::If(cmp, _) => {
                if cmp.holds(v(0), v(1)) {
                    v(2)
                } else {
                    v(3)
                }
            }
        };
        (*n == Node::Eta || c.iter().any(|x| x.0), value)
    });
    out
}

/// A binary operation on constants, as folded.
fn constant(op: Bin, a: f64, b: f64) -> f64 {
    match op {
        Bin::Add => a + b,
        Bin::Sub => a - b,
        Bin::Mul => a * b,
        Bin::Div => a / b,
        Bin::Pow => a.powf(b),
        Bin::Min => a.min(b),
        Bin::Max => a.max(b),
    }
}

struct Builder<'a> {
    ops: Vec<Op>,
    subs: Vec<(Tape, f64)>,
    params: &'a [f64],
    eta0: Option<f64>,
    /// The values at rest length, when differences from rest length are read as such
    /// ([`Op::FromRest`]).
    rest: Option<&'a RestValues>,
    /// How deep this tape is within subtapes of [`Op::FromRest`].
    nesting: usize,
}

/// What remains to be done with the values of compiled subexpressions: the compiler walks the
/// tree with an explicit stack (whatever its depth), in the order of a recursive descent.
enum Task<'n> {
    Node(&'n Node),
    Neg,
    Call(Func),
    Bin(Bin),
    /// The right operand of a − b is compiled: read a difference from rest length or compile a.
    SubRight {
        a: &'n Node,
        at_rest: Option<f64>,
    },
    /// a − y, a compiled.
    SubLeft(Val),
    /// The condition's sides are compiled.
    IfCondition {
        cmp: Cmp,
        then: &'n Node,
        other: &'n Node,
    },
    /// The branches are compiled too.
    IfBranches {
        cmp: Cmp,
        a: Val,
        b: Val,
    },
}

impl Builder<'_> {
    fn push(&mut self, op: Op) -> Result<Val, String> {
        let key = op.key();
        if let Some(i) = self.ops.iter().position(|o| o.key() == key) {
            return Ok(Val::R(i as u16));
        }
        if self.ops.len() >= MAX_LEN {
            return Err(format!(
                "the formula is too long ({MAX_LEN} operations at most)"
            ));
        }
        self.ops.push(op);
        Ok(Val::R((self.ops.len() - 1) as u16))
    }

    fn reg(&mut self, v: Val) -> Result<u16, String> {
        match v {
            Val::R(i) => Ok(i),
            Val::C(c) => match self.push(Op::Const(c))? {
                Val::R(i) => Ok(i),
                Val::C(_) => unreachable!("push returns a register"),
            },
        }
    }

    fn node(&mut self, root: &Node) -> Result<Val, String> {
        let mut tasks = vec![Task::Node(root)];
        let mut vals: Vec<Val> = Vec::new();
        while let Some(task) = tasks.pop() {
            if let Task::Node(n) = task {
                self.enter(n, &mut tasks, &mut vals)?;
                continue;
            }
            let Some(y) = vals.pop() else {
                unreachable!("a task follows its operands");
            };
            let v = match task {
                Task::Node(_) => unreachable!("handled above"),
                Task::Neg => match y {
                    Val::C(c) => Val::C(-c),
                    Val::R(r) => self.push(Op::Neg(r))?,
                },
                Task::Call(f) => match y {
                    Val::C(c) => Val::C(call(f, c)),
                    Val::R(r) => self.push(Op::Call(f, r))?,
                },
                Task::SubRight { a, at_rest } => match (at_rest, y) {
                    (Some(fa), Val::C(cb)) if fa == cb => self.push_rest_difference(a, fa)?,
                    _ => {
                        tasks.push(Task::SubLeft(y));
                        tasks.push(Task::Node(a));
                        continue;
                    }
                },
                Task::SubLeft(right) => self.binary(Bin::Sub, y, right)?,
                Task::Bin(op) => {
                    let Some(x) = vals.pop() else {
                        unreachable!("a task follows its operands");
                    };
                    self.binary(op, x, y)?
                }
                Task::IfCondition { cmp, then, other } => {
                    let Some(a) = vals.pop() else {
                        unreachable!("a task follows its operands");
                    };
                    if let (Val::C(a), Val::C(b)) = (a, y) {
                        tasks.push(Task::Node(if cmp.holds(a, b) { then } else { other }));
                    } else {
                        tasks.push(Task::IfBranches { cmp, a, b: y });
                        tasks.push(Task::Node(other));
                        tasks.push(Task::Node(then));
                    }
                    continue;
                }
                Task::IfBranches { cmp, a, b } => {
                    let Some(t) = vals.pop() else {
                        unreachable!("a task follows its operands");
                    };
                    let (a, b, t, o) = (self.reg(a)?, self.reg(b)?, self.reg(t)?, self.reg(y)?);
                    self.push(Op::Select(cmp, a, b, t, o))?
                }
            };
            vals.push(v);
        }
        match (vals.pop(), vals.is_empty()) {
            (Some(v), true) => Ok(v),
            _ => unreachable!("the formula leaves one value"),
        }
    }

    /// Compiles a leaf, or schedules a node's operands and then the node.
    fn enter<'n>(
        &mut self,
        n: &'n Node,
        tasks: &mut Vec<Task<'n>>,
        vals: &mut Vec<Val>,
    ) -> Result<(), String> {
        // The compression, read from s: η0 − η, −η + η0, and (negated) η − η0.
        if let Some(sign) = compression(n) {
            let s = self.push(Op::S)?;
            let v = if sign > 0.0 {
                s
            } else {
                let r = self.reg(s)?;
                self.push(Op::Neg(r))?
            };
            vals.push(v);
            return Ok(());
        }
        let v = match n {
            Node::Num(x) => Val::C(*x),
            Node::Param(i) => Val::C(self.params[*i]),
            Node::Eta => self.push(Op::Eta)?,
            Node::Eta0 => match self.eta0 {
                Some(e) => Val::C(e),
                None => self.push(Op::Eta0)?,
            },
            Node::Neg(a) => {
                tasks.extend([Task::Neg, Task::Node(a)]);
                return Ok(());
            }
            Node::Call(f, a) => {
                tasks.extend([Task::Call(*f), Task::Node(a)]);
                return Ok(());
            }
            Node::Bin(Bin::Sub, a, b) => {
                // f(η) − f(η0), written out: read it from rest length instead of subtracting
                // (b first, then, unless it is f(η0), a).
                let at_rest = self.rest_value(a);
                tasks.extend([Task::SubRight { a, at_rest }, Task::Node(b)]);
                return Ok(());
            }
            Node::Bin(op, a, b) => {
                tasks.extend([Task::Bin(*op), Task::Node(b), Task::Node(a)]);
                return Ok(());
            }
            Node::If(cmp, parts) => {
                let [a, b, then, other] = &**parts;
                let cmp = *cmp;
                tasks.extend([
                    Task::IfCondition { cmp, then, other },
                    Task::Node(b),
                    Task::Node(a),
                ]);
                return Ok(());
            }
        };
        vals.push(v);
        Ok(())
    }

    /// f(η0) for a subexpression f of η that is not itself constant, when η0 is bound and
    /// differences from rest length are read as such here.
    fn rest_value(&self, f: &Node) -> Option<f64> {
        if self.nesting >= MAX_REST_NESTING {
            return None;
        }
        self.rest?.get(&std::ptr::from_ref(f)).copied()
    }

    fn push_rest_difference(&mut self, f: &Node, at_rest: f64) -> Result<Val, String> {
        // Only the tape itself runs the differences (not their flat form), so a subtape needs
        // none of its own.
        let sub = Tape::build(f, self.params, self.eta0, self.rest, self.nesting + 1)?;
        let k = u16::try_from(self.subs.len()).map_err(|_| "the formula is too long".to_owned())?;
        self.subs.push((sub, at_rest));
        self.push(Op::FromRest(k))
    }

    fn binary(&mut self, op: Bin, x: Val, y: Val) -> Result<Val, String> {
        use Val::{C, R};
        Ok(match (op, x, y) {
            (op, C(a), C(b)) => C(constant(op, a, b)),
            (Bin::Add, R(r), C(c)) | (Bin::Add, C(c), R(r)) => {
                if c == 0.0 {
                    R(r)
                } else {
                    self.push(Op::AddC(r, c))?
                }
            }
            (Bin::Sub, R(r), C(c)) => {
                if c == 0.0 {
                    R(r)
                } else {
                    self.push(Op::AddC(r, -c))?
                }
            }
            (Bin::Sub, C(c), R(r)) => self.push(Op::CSub(c, r))?,
            (Bin::Mul, R(r), C(c)) | (Bin::Mul, C(c), R(r)) => {
                if c == 1.0 {
                    R(r)
                } else {
                    self.push(Op::MulC(r, c))?
                }
            }
            (Bin::Div, R(r), C(c)) => {
                if c == 1.0 {
                    R(r)
                } else {
                    self.push(Op::DivC(r, c))?
                }
            }
            (Bin::Div, C(c), R(r)) => self.push(Op::CDiv(c, r))?,
            (Bin::Pow, R(r), C(c)) => self.power(r, c)?,
            (Bin::Pow, x, y) => {
                // x^y = exp(y ln x) when the exponent varies.
                let x = self.reg(x)?;
                let ln = self.push(Op::Call(Func::Ln, x))?;
                let prod = self.binary(Bin::Mul, y, ln)?;
                let p = self.reg(prod)?;
                self.push(Op::Call(Func::Exp, p))?
            }
            (op, x, y) => {
                let (a, b) = (self.reg(x)?, self.reg(y)?);
                self.push(match op {
                    Bin::Add => Op::Add(a, b),
                    Bin::Sub => Op::Sub(a, b),
                    Bin::Mul => Op::Mul(a, b),
                    Bin::Div => Op::Div(a, b),
                    Bin::Min => Op::Min(a, b),
                    Bin::Max => Op::Max(a, b),
                    Bin::Pow => unreachable!("handled above"),
                })?
            }
        })
    }

    fn power(&mut self, r: u16, c: f64) -> Result<Val, String> {
        if c == 1.0 {
            return Ok(Val::R(r));
        }
        if c == 0.5 {
            return self.push(Op::Call(Func::Sqrt, r));
        }
        if c.fract() == 0.0 && c.abs() <= 64.0 {
            return self.push(Op::Powi(r, c as i32));
        }
        self.push(Op::Powf(r, c))
    }
}

/// Whether a compression is small enough (under a quarter of the leg) for f(η) − f(η0) to lose
/// more than a couple of bits as a plain difference.
#[inline(always)]
fn near_rest<A: Arith>(s: A, eta0: f64) -> bool {
    s.re().abs() < 0.25 * eta0
}

/// ±1 when `n` is the compression η0 − η (+1) or η − η0 (−1).
fn compression(n: &Node) -> Option<f64> {
    match n {
        Node::Bin(Bin::Sub, a, b) => match (&**a, &**b) {
            (Node::Eta0, Node::Eta) => Some(1.0),
            (Node::Eta, Node::Eta0) => Some(-1.0),
            _ => None,
        },
        Node::Bin(Bin::Add, a, b) => match (&**a, &**b) {
            (Node::Neg(x), Node::Eta0) if **x == Node::Eta => Some(1.0),
            (Node::Eta0, Node::Neg(x)) if **x == Node::Eta => Some(1.0),
            (Node::Neg(x), Node::Eta) if **x == Node::Eta0 => Some(-1.0),
            (Node::Eta, Node::Neg(x)) if **x == Node::Eta0 => Some(-1.0),
            _ => None,
        },
        _ => None,
    }
}

/// The number types a tape evaluates in: `f64` and num-dual's dual numbers.
pub trait Arith: DualNum<f64> + Copy {}
impl<D: DualNum<f64> + Copy> Arith for D {}

/// x^k by multiplication for the small powers laws use, else by the library.
#[inline(always)]
fn powi<A: Arith>(x: A, k: i32) -> A {
    match k {
        2 => x * x,
        3 => x * x * x,
        4 => {
            let x2 = x * x;
            x2 * x2
        }
        -1 => x.recip(),
        -2 => (x * x).recip(),
        _ => x.powi(k),
    }
}

#[inline(always)]
fn call<A: Arith>(f: Func, x: A) -> A {
    match f {
        Func::Sqrt => x.sqrt(),
        Func::Cbrt => x.cbrt(),
        Func::Exp => x.exp(),
        Func::Expm1 => x.exp_m1(),
        Func::Ln => x.ln(),
        Func::Ln1p => x.ln_1p(),
        Func::Sin => x.sin(),
        Func::Cos => x.cos(),
        Func::Tan => x.tan(),
        Func::Sinh => x.sinh(),
        Func::Cosh => x.cosh(),
        Func::Tanh => x.tanh(),
        Func::Atan => x.atan(),
        Func::Asinh => x.asinh(),
        Func::Abs => {
            if x.re() < 0.0 {
                -x
            } else {
                x
            }
        }
    }
}

impl Tape {
    /// Compiles `node` with the parameter values `params`, and η0 folded in when given.
    ///
    /// The work is linear in the size of the tree, and no pass recurses over it.
    pub fn compile(node: &Node, params: &[f64], eta0: Option<f64>) -> Result<Self, String> {
        let rest = eta0.map(|e| rest_values(node, params, e));
        let mut tape = Self::build(node, params, eta0, rest.as_ref(), 0)?;
        if !tape.subs.is_empty() {
            // Divided differences need only the differences' slopes (a constant apart), so
            // they run a flat tape with the differences written out.
            tape.flat = Some(Box::new(Self::build(node, params, eta0, None, 0)?));
        }
        Ok(tape)
    }

    fn build(
        node: &Node,
        params: &[f64],
        eta0: Option<f64>,
        rest: Option<&RestValues>,
        nesting: usize,
    ) -> Result<Self, String> {
        let mut b = Builder {
            ops: Vec::new(),
            subs: Vec::new(),
            params,
            eta0,
            rest,
            nesting,
        };
        let out = b.node(node)?;
        // The result is the last instruction.
        match out {
            Val::C(c) => {
                b.ops.push(Op::Const(c));
            }
            Val::R(r) if usize::from(r) + 1 != b.ops.len() => {
                b.ops.push(Op::AddC(r, 0.0));
            }
            Val::R(_) => {}
        }
        Ok(Self {
            ops: b.ops,
            subs: b.subs,
            flat: None,
        })
    }

    /// The number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether the tape is empty (never: a compiled tape has a result).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// The formula at leg length `eta`, compression `s`, rest length `eta0`.
    #[inline]
    pub fn eval<A: Arith>(&self, eta: A, s: A, eta0: A) -> A {
        // Registers on the stack, sized to the tape (most laws take a handful).
        match self.ops.len() {
            0..=4 => self.run(&mut [A::zero(); 4], eta, s, eta0),
            5..=8 => self.run(&mut [A::zero(); 8], eta, s, eta0),
            9..=16 => self.run(&mut [A::zero(); 16], eta, s, eta0),
            17..=64 => self.run(&mut [A::zero(); 64], eta, s, eta0),
            n => self.run(&mut vec![A::zero(); n], eta, s, eta0),
        }
    }

    #[inline(always)]
    fn run<A: Arith>(&self, r: &mut [A], eta: A, s: A, eta0: A) -> A {
        let n = self.ops.len();
        for (i, op) in self.ops.iter().enumerate() {
            let g = |j: u16| r[usize::from(j)];
            let v = match *op {
                Op::Eta => eta,
                Op::S => s,
                Op::Eta0 => eta0,
                Op::Const(c) => A::from(c),
                Op::Add(a, b) => g(a) + g(b),
                Op::Sub(a, b) => g(a) - g(b),
                Op::Mul(a, b) => g(a) * g(b),
                Op::Div(a, b) => g(a) / g(b),
                Op::AddC(a, c) => g(a) + c,
                Op::MulC(a, c) => g(a) * c,
                Op::CSub(c, a) => -g(a) + c,
                Op::DivC(a, c) => g(a) / c,
                Op::CDiv(c, a) => g(a).recip() * c,
                Op::Neg(a) => -g(a),
                Op::Powi(a, k) => powi(g(a), k),
                Op::Powf(a, c) => g(a).powf(c),
                Op::Call(f, a) => call(f, g(a)),
                Op::Min(a, b) => {
                    if g(b).re() < g(a).re() {
                        g(b)
                    } else {
                        g(a)
                    }
                }
                Op::Max(a, b) => {
                    if g(b).re() > g(a).re() {
                        g(b)
                    } else {
                        g(a)
                    }
                }
                Op::Select(c, a, b, x, y) => {
                    if c.holds(g(a).re(), g(b).re()) {
                        g(x)
                    } else {
                        g(y)
                    }
                }
                Op::FromRest(k) => {
                    let (sub, rest) = &self.subs[usize::from(k)];
                    if near_rest(s, eta0.re()) {
                        sub.minus_rest(eta, s, eta0.re())
                    } else {
                        sub.eval(eta, s, eta0) - *rest
                    }
                }
            };
            r[i] = v;
        }
        r[n - 1]
    }

    /// The formula f at x and y and its divided difference f[x, y] = (f(x) − f(y)) / (x − y),
    /// computed without cancellation as x → y (η's slope is 1, s's is −1).
    #[inline]
    pub fn slope<T: Arith>(&self, x: T, sx: T, y: T, sy: T, eta0: f64) -> Slope<T> {
        self.slope_panel(&[x], &[sx], y, sy, eta0)[0]
    }

    /// [`Tape::slope`] at N points x against one y, in one pass of the tape: each instruction
    /// is dispatched once for all N lanes (the nodes of a quadrature panel).
    #[inline]
    pub fn slope_panel<T: Arith, const N: usize>(
        &self,
        x: &[T; N],
        sx: &[T; N],
        y: T,
        sy: T,
        eta0: f64,
    ) -> [Slope<T>; N] {
        let h: [T; N] = std::array::from_fn(|l| x[l] - y);
        self.flat
            .as_deref()
            .unwrap_or(self)
            .slope_panel_h(x, sx, y, sy, &h, eta0)
    }

    /// [`Tape::slope_panel`] with the differences h = x − y given (when they are known more
    /// accurately than by subtraction).
    #[inline]
    fn slope_panel_h<T: Arith, const N: usize>(
        &self,
        x: &[T; N],
        sx: &[T; N],
        y: T,
        sy: T,
        h: &[T; N],
        eta0: f64,
    ) -> [Slope<T>; N] {
        let z = [Slope::constant(T::zero()); N];
        match self.ops.len() {
            0..=4 => self.run_slope(&mut [z; 4], x, sx, y, sy, h, eta0),
            5..=8 => self.run_slope(&mut [z; 8], x, sx, y, sy, h, eta0),
            9..=24 => self.run_slope(&mut [z; 24], x, sx, y, sy, h, eta0),
            n => self.run_slope(&mut vec![z; n], x, sx, y, sy, h, eta0),
        }
    }

    /// f(η) − f(η0) = −s f[η, η0] for this tape f, without the cancellation of the difference.
    #[inline]
    fn minus_rest<A: Arith>(&self, eta: A, s: A, eta0: f64) -> A {
        let d = self.slope_panel_h(&[eta], &[s], A::from(eta0), A::zero(), &[-s], eta0)[0].d;
        -s * d
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn run_slope<T: Arith, const N: usize>(
        &self,
        r: &mut [[Slope<T>; N]],
        x: &[T; N],
        sx: &[T; N],
        y: T,
        sy: T,
        h: &[T; N],
        eta0: f64,
    ) -> [Slope<T>; N] {
        let n = self.ops.len();
        for (i, op) in self.ops.iter().enumerate() {
            // Earlier registers are read, this one written in place, lane by lane.
            let (done, rest) = r.split_at_mut(i);
            let out = &mut rest[0];
            macro_rules! lanes {
                (|$l:ident| $e:expr) => {{
                    for $l in 0..N {
                        out[$l] = $e;
                    }
                }};
            }
            let u = |j: u16, l: usize| done[usize::from(j)][l];
            match *op {
                Op::Eta => lanes!(|l| Slope {
                    x: x[l],
                    y,
                    d: T::one(),
                }),
                Op::S => lanes!(|l| Slope {
                    x: sx[l],
                    y: sy,
                    d: -T::one(),
                }),
                Op::Eta0 => *out = [Slope::constant(T::from(eta0)); N],
                Op::Const(c) => *out = [Slope::constant(T::from(c)); N],
                Op::Add(a, b) => lanes!(|l| u(a, l).add(u(b, l))),
                Op::Sub(a, b) => lanes!(|l| u(a, l).add(u(b, l).scale(-1.0))),
                Op::Mul(a, b) => lanes!(|l| u(a, l).mul(u(b, l))),
                Op::Div(a, b) => lanes!(|l| u(a, l).div(u(b, l))),
                Op::AddC(a, c) => lanes!(|l| u(a, l).shift(c)),
                Op::MulC(a, c) => lanes!(|l| u(a, l).scale(c)),
                Op::CSub(c, a) => lanes!(|l| u(a, l).scale(-1.0).shift(c)),
                Op::DivC(a, c) => lanes!(|l| {
                    let w = u(a, l);
                    Slope {
                        x: w.x / c,
                        y: w.y / c,
                        d: w.d / c,
                    }
                }),
                Op::CDiv(c, a) => lanes!(|l| u(a, l).recip().scale(c)),
                Op::Neg(a) => lanes!(|l| u(a, l).scale(-1.0)),
                Op::Powi(a, k) => lanes!(|l| u(a, l).powi(k)),
                Op::Powf(a, c) => lanes!(|l| u(a, l).powf(c, h[l])),
                Op::Call(f, a) => lanes!(|l| u(a, l).call(f, h[l])),
                Op::Min(a, b) => lanes!(|l| {
                    let (p, q) = (u(a, l), u(b, l));
                    Slope::select(p, q, q.x.re() < p.x.re(), q.y.re() < p.y.re(), h[l])
                }),
                Op::Max(a, b) => lanes!(|l| {
                    let (p, q) = (u(a, l), u(b, l));
                    Slope::select(p, q, q.x.re() > p.x.re(), q.y.re() > p.y.re(), h[l])
                }),
                Op::Select(c, a, b, p, q) => lanes!(|l| {
                    let (ua, ub) = (u(a, l), u(b, l));
                    Slope::select(
                        u(q, l),
                        u(p, l),
                        c.holds(ua.x.re(), ub.x.re()),
                        c.holds(ua.y.re(), ub.y.re()),
                        h[l],
                    )
                }),
                Op::FromRest(k) => {
                    // The slope is the subtape's own (f − f(η0) differs from f by a constant);
                    // here the values need only absolute accuracy (they multiply slopes), so
                    // they are plain differences.
                    let (sub, at_rest) = &self.subs[usize::from(k)];
                    let inner = sub.slope_panel_h(x, sx, y, sy, h, eta0);
                    lanes!(|l| Slope {
                        x: inner[l].x - *at_rest,
                        y: inner[l].y - *at_rest,
                        d: inner[l].d,
                    })
                }
            }
        }
        r[n - 1]
    }
}

/// A function's values at x and y and its divided difference d = f[x, y].
#[derive(Debug, Clone, Copy)]
pub struct Slope<T> {
    pub x: T,
    pub y: T,
    pub d: T,
}

/// sin(t)/t, 1 at t = 0.
fn sinc<T: Arith>(t: T) -> T {
    if t.re().abs() < 1e-4 {
        let t2 = t * t;
        -(t2 * (-(t2 / 20.0) + 1.0)) / 6.0 + 1.0
    } else {
        t.sin() / t
    }
}

/// sinh(t)/t, 1 at t = 0.
fn sinhc<T: Arith>(t: T) -> T {
    if t.re().abs() < 1e-4 {
        let t2 = t * t;
        t2 * (t2 / 20.0 + 1.0) / 6.0 + 1.0
    } else {
        t.sinh() / t
    }
}

/// (e^t − 1)/t, 1 at t = 0.
fn expm1c<T: Arith>(t: T) -> T {
    if t.re() == 0.0 {
        T::one()
    } else {
        t.exp_m1() / t
    }
}

/// ln(1 + t)/t, 1 at t = 0.
fn ln1pc<T: Arith>(t: T) -> T {
    if t.re() == 0.0 {
        T::one()
    } else {
        t.ln_1p() / t
    }
}

impl<T: Arith> Slope<T> {
    #[inline(always)]
    fn constant(c: T) -> Self {
        Slope {
            x: c,
            y: c,
            d: T::zero(),
        }
    }

    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Slope {
            x: self.x + o.x,
            y: self.y + o.y,
            d: self.d + o.d,
        }
    }

    #[inline(always)]
    fn shift(self, c: f64) -> Self {
        Slope {
            x: self.x + c,
            y: self.y + c,
            d: self.d,
        }
    }

    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        Slope {
            x: self.x * c,
            y: self.y * c,
            d: self.d * c,
        }
    }

    // (fg)[x, y] = f[x, y] g(x) + f(y) g[x, y].
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Slope {
            x: self.x * o.x,
            y: self.y * o.y,
            d: self.d * o.x + self.y * o.d,
        }
    }

    // (1/g)[x, y] = −g[x, y] / (g(x) g(y)).
    #[inline(always)]
    fn recip(self) -> Self {
        // One reciprocal, of f(x) f(y), where that product is representable.
        let p = self.x * self.y;
        if p.re().is_normal() {
            let r = p.recip();
            return Slope {
                x: self.y * r,
                y: self.x * r,
                d: -self.d * r,
            };
        }
        Slope {
            x: self.x.recip(),
            y: self.y.recip(),
            d: -self.d / (self.x * self.y),
        }
    }

    // (f/g)[x, y] = (f[x, y] g(y) − f(y) g[x, y]) / (g(x) g(y)).
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let p = o.x * o.y;
        if p.re().is_normal() {
            let r = p.recip();
            return Slope {
                x: self.x * o.y * r,
                y: self.y * o.x * r,
                d: (self.d * o.y - self.y * o.d) * r,
            };
        }
        Slope {
            x: self.x / o.x,
            y: self.y / o.y,
            d: (self.d * o.y - self.y * o.d) / p,
        }
    }

    /// The divided difference of `yes` or `no`, chosen separately at x and y: the branch's own
    /// when both choices agree, else the plain difference quotient (a kink between x and y).
    #[inline(always)]
    fn select(no: Self, yes: Self, at_x: bool, at_y: bool, h: T) -> Self {
        let (bx, by) = (if at_x { yes } else { no }, if at_y { yes } else { no });
        let d = if at_x == at_y {
            bx.d
        } else {
            (bx.x - by.y) / h
        };
        Slope {
            x: bx.x,
            y: by.y,
            d,
        }
    }

    // f^k[x, y] = f[x, y] Σ_{j<k} f(x)^j f(y)^{k−1−j}, exact term by term (Horner in f(x)).
    #[inline(always)]
    fn powi(self, k: i32) -> Self {
        match k {
            0 => return Slope::constant(T::one()),
            1 => return self,
            2 => {
                return Slope {
                    x: self.x * self.x,
                    y: self.y * self.y,
                    d: self.d * (self.x + self.y),
                };
            }
            k if k < 0 => return self.powi(-k).recip(),
            _ => {}
        }
        let mut sum = T::one();
        let mut py = T::one();
        for _ in 1..k {
            py *= self.y;
            sum = sum * self.x + py;
        }
        Slope {
            x: powi(self.x, k),
            y: py * self.y,
            d: self.d * sum,
        }
    }

    /// Δ = f(x) − f(y) = h f[x, y], accurate when the slope is.
    #[inline(always)]
    fn delta(self, h: T) -> T {
        h * self.d
    }

    // f^c[x, y] = f(y)^(c−1) · expm1(c ln1p(r))/r · f[x, y], r = Δ/f(y).
    #[inline(always)]
    fn powf(self, c: f64, h: T) -> Self {
        let (fx, fy) = (self.x.powf(c), self.y.powf(c));
        let d = if self.x.re() > 0.0 && self.y.re() > 0.0 {
            let r = self.delta(h) / self.y;
            let t = r.ln_1p() * c;
            let phi = if r.re() == 0.0 {
                T::from(c)
            } else {
                expm1c(t) * t / r
            };
            self.y.powf(c - 1.0) * phi * self.d
        } else {
            (fx - fy) / h
        };
        Slope { x: fx, y: fy, d }
    }

    #[inline]
    fn call(self, f: Func, h: T) -> Self {
        let (u, v) = (self.x, self.y);
        let half = self.delta(h) * 0.5;
        let mean = (u + v) * 0.5;
        let (fx, fy, factor) = match f {
            Func::Sqrt => {
                let (a, b) = (u.sqrt(), v.sqrt());
                (a, b, (a + b).recip())
            }
            Func::Cbrt => {
                let (a, b) = (u.cbrt(), v.cbrt());
                (a, b, (a * a + a * b + b * b).recip())
            }
            // e^u − e^v = e^v expm1(Δ).
            Func::Exp => (u.exp(), v.exp(), v.exp() * expm1c(self.delta(h))),
            Func::Expm1 => (u.exp_m1(), v.exp_m1(), v.exp() * expm1c(self.delta(h))),
            Func::Ln => (u.ln(), v.ln(), ln1pc(self.delta(h) / v) / v),
            Func::Ln1p => {
                let one_v = v + 1.0;
                (u.ln_1p(), v.ln_1p(), ln1pc(self.delta(h) / one_v) / one_v)
            }
            Func::Sin => (u.sin(), v.sin(), mean.cos() * sinc(half)),
            Func::Cos => (u.cos(), v.cos(), -mean.sin() * sinc(half)),
            Func::Sinh => (u.sinh(), v.sinh(), mean.cosh() * sinhc(half)),
            Func::Cosh => (u.cosh(), v.cosh(), mean.sinh() * sinhc(half)),
            Func::Tan => (u.tan(), v.tan(), sinc(half * 2.0) / (u.cos() * v.cos())),
            Func::Tanh if u.re().abs() < 300.0 && v.re().abs() < 300.0 => (
                u.tanh(),
                v.tanh(),
                sinhc(half * 2.0) / (u.cosh() * v.cosh()),
            ),
            Func::Atan if (u * v).re() > -0.5 => {
                let q = u * v + 1.0;
                (u.atan(), v.atan(), atanc(half * 2.0 / q) / q)
            }
            Func::Abs if u.re() * v.re() > 0.0 || (u.re() == v.re()) => {
                let sign = if v.re() < 0.0 { -1.0 } else { 1.0 };
                (u * sign, v * sign, T::from(sign))
            }
            Func::Asinh => {
                // asinh u − asinh v = asinh(u √(1+v²) − v √(1+u²)), and that difference is
                // Δ (u + v)/(u √(1+v²) + v √(1+u²)) when u v > 0.
                let (a, b) = (u.asinh(), v.asinh());
                let (ru, rv) = ((u * u + 1.0).sqrt(), (v * v + 1.0).sqrt());
                if u.re() * v.re() >= 0.0 && (u + v).re() != 0.0 {
                    let z = self.delta(h) * (u + v) / (u * rv + v * ru);
                    (a, b, asinhc(z) * (u + v) / (u * rv + v * ru))
                } else {
                    (a, b, (a - b) / self.delta(h))
                }
            }
            _ => {
                let (a, b) = (call(f, u), call(f, v));
                return Slope {
                    x: a,
                    y: b,
                    d: (a - b) / h,
                };
            }
        };
        Slope {
            x: fx,
            y: fy,
            d: factor * self.d,
        }
    }
}

/// atan(t)/t, 1 at t = 0.
fn atanc<T: Arith>(t: T) -> T {
    if t.re().abs() < 1e-4 {
        -(t * t) / 3.0 + 1.0
    } else {
        t.atan() / t
    }
}

/// asinh(t)/t, 1 at t = 0.
fn asinhc<T: Arith>(t: T) -> T {
    if t.re().abs() < 1e-4 {
        -(t * t) / 6.0 + 1.0
    } else {
        t.asinh() / t
    }
}

#[cfg(test)]
impl Tape {
    /// The instructions, the subtapes with their values at rest length, and (at the top) the
    /// flat tape, as text.
    pub(crate) fn describe(&self) -> String {
        let mut s = self.describe_ops();
        if let Some(f) = &self.flat {
            s += &format!(" flat[{}]", f.describe_ops());
        }
        s
    }

    fn describe_ops(&self) -> String {
        let mut s = format!("{:?}", self.ops);
        for (sub, r) in &self.subs {
            s += &format!(" sub[{r:?}: {}]", sub.describe_ops());
        }
        s
    }

    /// How deep subtapes nest within this one.
    pub(crate) fn rest_nesting(&self) -> usize {
        let subs = self.subs.iter().map(|(sub, _)| 1 + sub.rest_nesting());
        subs.max().unwrap_or(0)
    }
}
