//! The formula language of a custom potential V(η): a small recursive-descent parser.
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

/// A syntax error or an unknown name, at a character position (0-based, in characters).
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    pub position: usize,
    pub message: String,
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

struct Parser<'a> {
    toks: Vec<(Tok, usize)>,
    at: usize,
    params: &'a [&'a str],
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

    fn sum(&mut self) -> Result<Node, SyntaxError> {
        let mut lhs = self.product()?;
        loop {
            let op = match self.peek() {
                Tok::Op("+") => Bin::Add,
                Tok::Op("-") => Bin::Sub,
                _ => return Ok(lhs),
            };
            self.bump();
            let rhs = self.product()?;
            lhs = Node::Bin(op, Box::new(lhs), Box::new(rhs));
        }
    }

    fn product(&mut self) -> Result<Node, SyntaxError> {
        let mut lhs = self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Op("*") => Bin::Mul,
                Tok::Op("/") => Bin::Div,
                _ => return Ok(lhs),
            };
            self.bump();
            let rhs = self.unary()?;
            lhs = Node::Bin(op, Box::new(lhs), Box::new(rhs));
        }
    }

    fn unary(&mut self) -> Result<Node, SyntaxError> {
        match self.peek() {
            Tok::Op("-") => {
                self.bump();
                Ok(Node::Neg(Box::new(self.unary()?)))
            }
            Tok::Op("+") => {
                self.bump();
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Node, SyntaxError> {
        let base = self.atom()?;
        if self.peek() == &Tok::Op("^") {
            self.bump();
            let exponent = self.unary()?;
            return Ok(Node::Bin(Bin::Pow, Box::new(base), Box::new(exponent)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Node, SyntaxError> {
        let start = self.pos();
        match self.bump() {
            Tok::Num(x) => Ok(Node::Num(x)),
            Tok::LParen => {
                let inner = self.sum()?;
                self.expect(&Tok::RParen, "')'")?;
                Ok(inner)
            }
            Tok::Name(name) => {
                if self.peek() == &Tok::LParen {
                    self.bump();
                    return self.call(&name, start);
                }
                self.name(&name, start)
            }
            other => Err(SyntaxError {
                position: start,
                message: format!(
                    "expected a number, a name or '(', found {}",
                    describe(&other)
                ),
            }),
        }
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
        })
    }

    fn args(&mut self, name: &str, n: usize) -> Result<Vec<Node>, SyntaxError> {
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            if i > 0 {
                self.expect(&Tok::Comma, &format!("',' ({name} takes {n} arguments)"))?;
            }
            out.push(self.sum()?);
        }
        self.expect(&Tok::RParen, &format!("')' ({name} takes {n} argument(s))"))?;
        Ok(out)
    }

    fn call(&mut self, name: &str, start: usize) -> Result<Node, SyntaxError> {
        if let Some(f) = function(name) {
            let mut a = self.args(name, 1)?;
            return Ok(Node::Call(f, Box::new(a.remove(0))));
        }
        let bin = match name {
            "min" => Some(Bin::Min),
            "max" => Some(Bin::Max),
            "pow" => Some(Bin::Pow),
            _ => None,
        };
        if let Some(op) = bin {
            let mut a = self.args(name, 2)?;
            let y = a.remove(1);
            let x = a.remove(0);
            return Ok(Node::Bin(op, Box::new(x), Box::new(y)));
        }
        if name == "if" {
            let a = self.sum()?;
            let cmp = match self.peek() {
                Tok::Op("<") => Cmp::Lt,
                Tok::Op("<=") => Cmp::Le,
                Tok::Op(">") => Cmp::Gt,
                Tok::Op(">=") => Cmp::Ge,
                other => {
                    return self.error(format!(
                        "expected a comparison (<, <=, >, >=) as the condition of if, found {}",
                        describe(other)
                    ));
                }
            };
            self.bump();
            let b = self.sum()?;
            self.expect(
                &Tok::Comma,
                "',' (if takes a condition, a value and a value)",
            )?;
            let then = self.sum()?;
            self.expect(
                &Tok::Comma,
                "',' (if takes a condition, a value and a value)",
            )?;
            let other = self.sum()?;
            self.expect(&Tok::RParen, "')' (if takes three arguments)")?;
            return Ok(Node::If(cmp, Box::new([a, b, then, other])));
        }
        Err(SyntaxError {
            position: start,
            message: format!("unknown function '{name}'"),
        })
    }
}

/// Parses `src`, resolving names against `params`.
pub fn parse(src: &str, params: &[&str]) -> Result<Node, SyntaxError> {
    let lexer = lex(src)?;
    let mut p = Parser {
        toks: lexer.toks,
        at: 0,
        params,
    };
    if p.peek() == &Tok::End {
        return p.error("the formula is empty".into());
    }
    let node = p.sum()?;
    match p.peek() {
        Tok::End => Ok(node),
        Tok::Op(o) if ["<", "<=", ">", ">="].contains(o) => p.error(format!(
            "a comparison '{o}' may stand only in if(condition, a, b)"
        )),
        Tok::RParen => p.error("unmatched ')'".into()),
        other => p.error(format!(
            "expected an operator, found {} (multiplication is written '*')",
            describe(other)
        )),
    }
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
