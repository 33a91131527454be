//! The formula language of a custom potential V(η): a small operator-precedence parser.
//!
//! No maintained expression crate with a permissive licence fits: evalexpr is AGPL-3.0,
//! exmex reads `-x^2` as `(-x)^2`, `2^3^2` as `(2^3)^2`, cannot read `1e-3` and keeps its parse
//! tree private, and meval and fasteval have had no release for six years or more. A formula here
//! needs a parse tree that the tape compiler can rewrite (compressions, constants) and errors that
//! point at a character, which is a page of code.
//!
//! Grammar (the usual precedence; `^` and `**` are right-associative and bind tighter than a
//! unary minus, so `-x^2 = -(x^2)` and `2^-1 = 0.5`):
//!
//! ```text
//! sum     := product (("+" | "-") product)*
//! product := unary (("*" | "/") unary)*
//! unary   := ("-" | "+") unary | power
//! power   := atom (("^" | "**") unary)?
//! atom    := number | name | name "(" args ")" | "(" sum ")"
//! if(a < b, x, y)   with <, <=, >, >= (the only place a comparison may stand)
//! ```

use std::fmt;

/// A binary operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Min,
    Max,
}

/// A comparison (the condition of `if`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
}

impl Cmp {
    #[inline]
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
        }
    }
}

/// A function of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    Sqrt,
    Cbrt,
    Exp,
    Expm1,
    Ln,
    Ln1p,
    Sin,
    Cos,
    Tan,
    Sinh,
    Cosh,
    Tanh,
    Atan,
    Asinh,
    Abs,
}

/// The parse tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Num(f64),
    Eta,
    Eta0,
    /// The i-th named parameter.
    Param(usize),
    Neg(Box<Node>),
    Bin(Bin, Box<Node>, Box<Node>),
    Call(Func, Box<Node>),
    /// `if(a cmp b, then, else)`.
    If(Cmp, Box<[Node; 4]>),
}

impl Node {
    /// The operands, in order.
    pub fn children(&self) -> impl DoubleEndedIterator<Item = &Node> {
        let c: [Option<&Node>; 4] = match self {
            Node::Num(_) | Node::Eta | Node::Eta0 | Node::Param(_) => [None; 4],
            Node::Neg(a) | Node::Call(_, a) => [Some(a), None, None, None],
            Node::Bin(_, a, b) => [Some(a), Some(b), None, None],
            Node::If(_, p) => [Some(&p[0]), Some(&p[1]), Some(&p[2]), Some(&p[3])],
        };
        c.into_iter().flatten()
    }
}

/// `f` of every node of the tree, children first (in order), given its children's values: a
/// pass over the tree with explicit stacks, whatever its depth.
pub fn fold<T>(root: &Node, mut f: impl FnMut(&Node, &[T]) -> T) -> Option<T> {
    enum Step<'a> {
        Enter(&'a Node),
        Leave(&'a Node, usize),
    }
    let mut steps = vec![Step::Enter(root)];
    let mut values: Vec<T> = Vec::new();
    while let Some(step) = steps.pop() {
        match step {
            Step::Enter(n) => {
                steps.push(Step::Leave(n, values.len()));
                steps.extend(n.children().rev().map(Step::Enter));
            }
            Step::Leave(n, start) => {
                let v = f(n, &values[start..]);
                values.truncate(start);
                values.push(v);
            }
        }
    }
    values.pop()
}

/// A syntax error or an unknown name, at a character position (0-based, in characters).
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    pub position: usize,
    pub message: String,
    /// Whether the formula is too long or too deep ([`MAX_CHARS`], [`MAX_DEPTH`]) rather than
    /// malformed.
    pub limit: bool,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at position {}", self.message, self.position)
    }
}

/// The names a formula may use besides its parameters.
pub const RESERVED: &[&str] = &[
    "eta", "eta0", "η", "η0", "η₀", "pi", "π", "if", "min", "max", "pow", "sqrt", "cbrt", "exp",
    "expm1", "log", "ln", "log1p", "sin", "cos", "tan", "sinh", "cosh", "tanh", "atan", "asinh",
    "abs",
];

fn function(name: &str) -> Option<Func> {
    Some(match name {
        "sqrt" => Func::Sqrt,
        "cbrt" => Func::Cbrt,
        "exp" => Func::Exp,
        "expm1" => Func::Expm1,
        "log" | "ln" => Func::Ln,
        "log1p" => Func::Ln1p,
        "sin" => Func::Sin,
        "cos" => Func::Cos,
        "tan" => Func::Tan,
        "sinh" => Func::Sinh,
        "cosh" => Func::Cosh,
        "tanh" => Func::Tanh,
        "atan" => Func::Atan,
        "asinh" => Func::Asinh,
        "abs" => Func::Abs,
        _ => return None,
    })
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Op(&'static str),
    LParen,
    RParen,
    Comma,
    End,
}

struct Lexer {
    toks: Vec<(Tok, usize)>,
}

fn is_name_start(c: char) -> bool {
    c.is_alphabetic() || c == '_'
}

fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_' || c == '₀'
}

fn lex(src: &str) -> Result<Lexer, SyntaxError> {
    let chars: Vec<char> = src.chars().collect();
    let mut toks = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit)) {
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = chars[start..i].iter().collect();
            let value: f64 = text.parse().map_err(|_| SyntaxError {
                position: start,
                message: format!("malformed number '{text}'"),
                limit: false,
            })?;
            toks.push((Tok::Num(value), start));
            continue;
        }
        if is_name_start(c) {
            while i < chars.len() && is_name_char(chars[i]) {
                i += 1;
            }
            toks.push((Tok::Name(chars[start..i].iter().collect()), start));
            continue;
        }
        let two: String = chars[i..(i + 2).min(chars.len())].iter().collect();
        let (tok, len) = match two.as_str() {
            "**" => (Tok::Op("^"), 2),
            "<=" => (Tok::Op("<="), 2),
            ">=" => (Tok::Op(">="), 2),
            _ => match c {
                '+' => (Tok::Op("+"), 1),
                '-' | '−' => (Tok::Op("-"), 1),
                '*' | '·' | '×' => (Tok::Op("*"), 1),
                '/' => (Tok::Op("/"), 1),
                '^' => (Tok::Op("^"), 1),
                '<' => (Tok::Op("<"), 1),
                '>' => (Tok::Op(">"), 1),
                '(' => (Tok::LParen, 1),
                ')' => (Tok::RParen, 1),
                ',' => (Tok::Comma, 1),
                other => {
                    return Err(SyntaxError {
                        position: start,
                        message: format!("unexpected character '{other}'"),
                        limit: false,
                    });
                }
            },
        };
        toks.push((tok, start));
        i += len;
    }
    toks.push((Tok::End, chars.len()));
    Ok(Lexer { toks })
}

fn describe(tok: &Tok) -> String {
    match tok {
        Tok::Num(x) => format!("number {x}"),
        Tok::Name(n) => format!("name '{n}'"),
        Tok::Op(o) => format!("'{o}'"),
        Tok::LParen => "'('".into(),
        Tok::RParen => "')'".into(),
        Tok::Comma => "','".into(),
        Tok::End => "the end of the formula".into(),
    }
}

/// The longest formula accepted, in characters (a real law takes a few hundred at most).
pub const MAX_CHARS: usize = 10_000;

/// The deepest parse tree accepted: operations, function calls and `if`s nested in one another,
/// where a sum or product of n terms nests n − 1 operations (it is read left to right). Real laws
/// nest a few dozen at most; the bound keeps every pass over the tree, and dropping it, far from
/// the end of a thread's stack.
pub const MAX_DEPTH: usize = 256;

/// A parsed operand with the depth of its tree (a leaf is 0 deep).
struct Operand {
    node: Node,
    depth: usize,
}

/// What a function call's parentheses hold.
#[derive(Clone, Copy)]
enum Callee {
    Func(Func),
    /// `min`, `max` or `pow`.
    Bin(Bin),
    If,
}

/// An operator waiting for its operands, or an open parenthesis; `at` is its position.
enum Pending {
    Neg {
        at: usize,
    },
    Infix {
        op: Bin,
        at: usize,
    },
    Paren,
    Call {
        callee: Callee,
        name: String,
        at: usize,
        /// The arguments read so far (whole, on the operand stack).
        done: usize,
        /// The condition's comparison, for `if`.
        cmp: Option<Cmp>,
    },
}

impl Pending {
    /// The binding strength of an operator (a parenthesis binds nothing across it).
    fn precedence(&self) -> u8 {
        match self {
            Pending::Infix {
                op: Bin::Add | Bin::Sub,
                ..
            } => 1,
            Pending::Infix {
                op: Bin::Mul | Bin::Div,
                ..
            } => 2,
            Pending::Neg { .. } => 3,
            Pending::Infix { .. } => 4,
            Pending::Paren | Pending::Call { .. } => 0,
        }
    }
}

fn infix(tok: &Tok) -> Option<Bin> {
    Some(match tok {
        Tok::Op("+") => Bin::Add,
        Tok::Op("-") => Bin::Sub,
        Tok::Op("*") => Bin::Mul,
        Tok::Op("/") => Bin::Div,
        Tok::Op("^") => Bin::Pow,
        _ => return None,
    })
}

fn comparison(tok: &Tok) -> Option<Cmp> {
    Some(match tok {
        Tok::Op("<") => Cmp::Lt,
        Tok::Op("<=") => Cmp::Le,
        Tok::Op(">") => Cmp::Gt,
        Tok::Op(">=") => Cmp::Ge,
        _ => return None,
    })
}

/// The grammar above read with explicit stacks (operator precedence), not by recursion, so
/// that no formula, however nested, runs the parser out of stack.
struct Parser<'a> {
    toks: Vec<(Tok, usize)>,
    at: usize,
    params: &'a [&'a str],
    operands: Vec<Operand>,
    pending: Vec<Pending>,
}

/// What comes after a complete operand.
enum Next {
    /// An infix operator was read: an operand follows.
    Operand,
    /// The formula is complete.
    Done,
}

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        &self.toks[self.at].0
    }

    fn pos(&self) -> usize {
        self.toks[self.at].1
    }

    fn bump(&mut self) -> Tok {
        let t = self.toks[self.at].0.clone();
        if self.at + 1 < self.toks.len() {
            self.at += 1;
        }
        t
    }

    fn error<T>(&self, message: String) -> Result<T, SyntaxError> {
        Err(SyntaxError {
            position: self.pos(),
            message,
            limit: false,
        })
    }

    fn expect(&mut self, want: &Tok, what: &str) -> Result<(), SyntaxError> {
        if self.peek() == want {
            self.bump();
            Ok(())
        } else {
            self.error(format!("expected {what}, found {}", describe(self.peek())))
        }
    }

    fn formula(&mut self) -> Result<Node, SyntaxError> {
        loop {
            self.operand()?;
            if let Next::Done = self.after_operand()? {
                let Some(Operand { node, .. }) = self.operands.pop() else {
                    unreachable!("a complete formula leaves one operand");
                };
                return Ok(node);
            }
        }
    }

    /// Reads prefix signs and open parentheses up to an atom, and pushes the atom.
    fn operand(&mut self) -> Result<(), SyntaxError> {
        let node = loop {
            let start = self.pos();
            match self.bump() {
                Tok::Op("-") => self.pending.push(Pending::Neg { at: start }),
                Tok::Op("+") => {}
                Tok::LParen => self.pending.push(Pending::Paren),
                Tok::Num(x) => break Node::Num(x),
                Tok::Name(name) => {
                    if self.peek() != &Tok::LParen {
                        break self.name(&name, start)?;
                    }
                    self.bump();
                    self.open_call(name, start)?;
                }
                other => {
                    return Err(SyntaxError {
                        position: start,
                        message: format!(
                            "expected a number, a name or '(', found {}",
                            describe(&other)
                        ),
                        limit: false,
                    });
                }
            }
        };
        self.operands.push(Operand { node, depth: 0 });
        Ok(())
    }

    fn open_call(&mut self, name: String, start: usize) -> Result<(), SyntaxError> {
        let callee = match function(&name) {
            Some(f) => Callee::Func(f),
            None => match name.as_str() {
                "min" => Callee::Bin(Bin::Min),
                "max" => Callee::Bin(Bin::Max),
                "pow" => Callee::Bin(Bin::Pow),
                "if" => Callee::If,
                _ => {
                    return Err(SyntaxError {
                        position: start,
                        message: format!("unknown function '{name}'"),
                        limit: false,
                    });
                }
            },
        };
        self.pending.push(Pending::Call {
            callee,
            name,
            at: start,
            done: 0,
            cmp: None,
        });
        Ok(())
    }

    /// After an operand: an infix operator, or what closes the innermost parenthesis (or the
    /// formula), reducing the operators bound tighter first.
    fn after_operand(&mut self) -> Result<Next, SyntaxError> {
        loop {
            let at = self.pos();
            if let Some(op) = infix(self.peek()) {
                self.bump();
                // `^` is right-associative; the others are left-associative.
                let strength = Pending::Infix { op, at }.precedence();
                while self.pending.last().is_some_and(|p| {
                    let q = p.precedence();
                    q > strength || (q == strength && op != Bin::Pow)
                }) {
                    self.reduce()?;
                }
                self.pending.push(Pending::Infix { op, at });
                return Ok(Next::Operand);
            }
            while self.pending.last().is_some_and(|p| p.precedence() > 0) {
                self.reduce()?;
            }
            match self.pending.last_mut() {
                None => return self.end().map(|()| Next::Done),
                Some(Pending::Paren) => {
                    self.expect(&Tok::RParen, "')'")?;
                    self.pending.pop();
                }
                Some(Pending::Call { .. }) => {
                    if self.argument()? {
                        return Ok(Next::Operand);
                    }
                }
                Some(Pending::Neg { .. } | Pending::Infix { .. }) => {
                    unreachable!("operators were reduced")
                }
            }
        }
    }

    /// The end of the whole formula, or why it is not.
    fn end(&self) -> Result<(), SyntaxError> {
        match self.peek() {
            Tok::End => Ok(()),
            Tok::Op(o) if ["<", "<=", ">", ">="].contains(o) => self.error(format!(
                "a comparison '{o}' may stand only in if(condition, a, b)"
            )),
            Tok::RParen => self.error("unmatched ')'".into()),
            other => self.error(format!(
                "expected an operator, found {} (multiplication is written '*')",
                describe(other)
            )),
        }
    }

    /// An argument of the innermost call is complete: reads what follows it. True when another
    /// argument follows, false when the call is complete (it is then an operand).
    fn argument(&mut self) -> Result<bool, SyntaxError> {
        let Some(Pending::Call { callee, done, .. }) = self.pending.last_mut() else {
            unreachable!("the innermost parenthesis is a call");
        };
        *done += 1;
        let (callee, done) = (*callee, *done);
        let n = match callee {
            Callee::Func(_) => 1,
            Callee::Bin(_) => 2,
            Callee::If => 4,
        };
        if let (Callee::If, 1) = (callee, done) {
            let Some(c) = comparison(self.peek()) else {
                return self.error(format!(
                    "expected a comparison (<, <=, >, >=) as the condition of if, found {}",
                    describe(self.peek())
                ));
            };
            if let Some(Pending::Call { cmp, .. }) = self.pending.last_mut() {
                *cmp = Some(c);
            }
            self.bump();
            return Ok(true);
        }
        let more = done < n;
        let want = if more { Tok::Comma } else { Tok::RParen };
        if self.peek() != &want {
            let name = match self.pending.last() {
                Some(Pending::Call { name, .. }) => name.as_str(),
                _ => "",
            };
            let what = match (callee, more) {
                (Callee::If, true) => "',' (if takes a condition, a value and a value)".to_owned(),
                (Callee::If, false) => "')' (if takes three arguments)".to_owned(),
                (_, true) => format!("',' ({name} takes {n} arguments)"),
                (_, false) => format!("')' ({name} takes {n} argument(s))"),
            };
            return self.error(format!("expected {what}, found {}", describe(self.peek())));
        }
        self.bump();
        if !more {
            self.close_call()?;
        }
        Ok(more)
    }

    /// Replaces the innermost call and its arguments by the call's node.
    fn close_call(&mut self) -> Result<(), SyntaxError> {
        let Some(Pending::Call {
            callee, at, cmp, ..
        }) = self.pending.pop()
        else {
            unreachable!("the innermost parenthesis is a call");
        };
        let n = match callee {
            Callee::Func(_) => 1,
            Callee::Bin(_) => 2,
            Callee::If => 4,
        };
        let args = self.operands.split_off(self.operands.len() - n);
        let depth = args.iter().map(|a| a.depth).max().unwrap_or(0);
        let mut nodes = args.into_iter().map(|a| a.node);
        let node = match (
            callee,
            cmp,
            nodes.next(),
            nodes.next(),
            nodes.next(),
            nodes.next(),
        ) {
            (Callee::Func(f), _, Some(x), None, None, None) => Node::Call(f, Box::new(x)),
            (Callee::Bin(op), _, Some(x), Some(y), None, None) => {
                Node::Bin(op, Box::new(x), Box::new(y))
            }
            (Callee::If, Some(c), Some(a), Some(b), Some(x), Some(y)) => {
                Node::If(c, Box::new([a, b, x, y]))
            }
            _ => unreachable!("a call has its arguments"),
        };
        self.nest(node, depth, at)
    }

    /// Applies the innermost operator to its operands.
    fn reduce(&mut self) -> Result<(), SyntaxError> {
        match self.pending.pop() {
            Some(Pending::Neg { at }) => {
                let Some(a) = self.operands.pop() else {
                    unreachable!("an operator has its operand");
                };
                self.nest(Node::Neg(Box::new(a.node)), a.depth, at)
            }
            Some(Pending::Infix { op, at }) => {
                let (Some(b), Some(a)) = (self.operands.pop(), self.operands.pop()) else {
                    unreachable!("an operator has its operands");
                };
                let node = Node::Bin(op, Box::new(a.node), Box::new(b.node));
                self.nest(node, a.depth.max(b.depth), at)
            }
            _ => unreachable!("only operators are reduced"),
        }
    }

    /// Pushes `node`, whose deepest operand is `depth` deep, unless that makes it too deep.
    fn nest(&mut self, node: Node, depth: usize, at: usize) -> Result<(), SyntaxError> {
        if depth >= MAX_DEPTH {
            return Err(SyntaxError {
                position: at,
                message: format!(
                    "the formula nests more than {MAX_DEPTH} operations in one another \
                     (a sum or product of n terms nests n - 1)"
                ),
                limit: true,
            });
        }
        self.operands.push(Operand {
            node,
            depth: depth + 1,
        });
        Ok(())
    }

    fn name(&self, name: &str, start: usize) -> Result<Node, SyntaxError> {
        match name {
            "eta" | "η" => return Ok(Node::Eta),
            "eta0" | "η0" | "η₀" => return Ok(Node::Eta0),
            "pi" | "π" => return Ok(Node::Num(std::f64::consts::PI)),
            _ => {}
        }
        if let Some(i) = self.params.iter().position(|p| *p == name) {
            return Ok(Node::Param(i));
        }
        let known = if self.params.is_empty() {
            "eta, eta0 and pi (no parameters were given)".to_owned()
        } else {
            format!(
                "eta, eta0, pi and the parameters {}",
                self.params.join(", ")
            )
        };
        let hint = if function(name).is_some() || ["if", "min", "max", "pow"].contains(&name) {
            format!("; '{name}' is a function: write {name}(...)")
        } else {
            String::new()
        };
        Err(SyntaxError {
            position: start,
            message: format!("unknown name '{name}' (the formula may use {known}){hint}"),
            limit: false,
        })
    }
}

/// Parses `src`, resolving names against `params`. A formula longer than [`MAX_CHARS`]
/// characters or nested deeper than [`MAX_DEPTH`] is refused, so that the tree returned is at
/// most [`MAX_DEPTH`] deep.
pub fn parse(src: &str, params: &[&str]) -> Result<Node, SyntaxError> {
    if src.chars().nth(MAX_CHARS).is_some() {
        return Err(SyntaxError {
            position: MAX_CHARS,
            message: format!(
                "the formula is longer than {MAX_CHARS} characters (it has {})",
                src.chars().count()
            ),
            limit: true,
        });
    }
    let lexer = lex(src)?;
    let mut p = Parser {
        toks: lexer.toks,
        at: 0,
        params,
        operands: Vec::new(),
        pending: Vec::new(),
    };
    if p.peek() == &Tok::End {
        return p.error("the formula is empty".into());
    }
    p.formula()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(src: &str) -> SyntaxError {
        parse(src, &["k", "a"]).unwrap_err()
    }

    #[test]
    fn precedence_and_associativity() {
        use Node::*;
        let n = parse("-2^2", &[]).unwrap();
        assert_eq!(
            n,
            Neg(Box::new(Bin(
                super::Bin::Pow,
                Box::new(Num(2.0)),
                Box::new(Num(2.0))
            )))
        );
        let n = parse("2^3^2", &[]).unwrap();
        let Bin(super::Bin::Pow, _, rhs) = n else {
            panic!()
        };
        assert!(matches!(*rhs, Bin(super::Bin::Pow, _, _)));
        assert!(parse("2**-1", &[]).is_ok());
        assert_eq!(parse("1.5e-3", &[]).unwrap(), Num(1.5e-3));
        assert_eq!(parse(".5E+1", &[]).unwrap(), Num(5.0));
        assert_eq!(parse("η₀", &[]).unwrap(), Eta0);
    }

    #[test]
    fn errors_point_at_the_offending_character() {
        assert_eq!(err("k/2*(eta-eta0))^2").position, 14);
        assert_eq!(err("k*eta +").position, 7);
        assert_eq!(err("2*(eta").position, 6);
        let e = err("kk*eta");
        assert_eq!(e.position, 0);
        assert!(e.message.contains("unknown name 'kk'"), "{}", e.message);
        assert!(e.message.contains("k, a"), "{}", e.message);
        assert_eq!(err("k eta").position, 2);
        assert_eq!(err("3 $ 4").position, 2);
        assert_eq!(err("").position, 0);
        assert_eq!(err("1.2.3").position, 0);
        assert!(err("eta < 1").message.contains("if("));
        assert!(err("if(eta, 1, 2)").message.contains("comparison"));
        assert!(err("min(eta)").message.contains("2 arguments"));
        assert!(err("exp").message.contains("is a function"));
        assert!(err("foo(eta)").message.contains("unknown function"));
    }
}
