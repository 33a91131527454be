use super::*;
use crate::model::law::SpringLaw;
use crate::model::spring::{AirSpring, AirSpringLls, LinearSpring};
use crate::{Hopper, Params, sweep_angle};
use approx::assert_relative_eq;

fn custom(src: &str, params: &[(&str, f64)]) -> CustomSpring {
    CustomSpring::new(src, params, false)
        .unwrap()
        .bind(1.3)
        .unwrap()
}

fn pairs() -> Vec<(SpringLaw, CustomSpring)> {
    vec![
        (
            SpringLaw::Linear(LinearSpring { k: 37.0 }),
            custom("k/2*(eta-eta0)^2", &[("k", 37.0)]),
        ),
        (
            SpringLaw::Air(AirSpring { c: 2.5 }),
            custom("c/2*(1/eta^2 - 1/eta0^2)", &[("c", 2.5)]),
        ),
        (
            SpringLaw::AirLls(AirSpringLls { c: 4.0 }),
            custom("c/2*(1/eta - 1/eta0)^2", &[("c", 4.0)]),
        ),
    ]
}

#[test]
fn formulas_equal_to_the_built_ins_evaluate_like_them() {
    let eta0 = 1.3;
    for (builtin, law) in pairs() {
        for &eta in &[0.01, 0.2, 0.6, 1.1, 1.29, 1.3 - 1e-9] {
            let s = eta0 - eta;
            assert_relative_eq!(
                law.potential(eta, s, eta0),
                builtin.potential(eta, s, eta0),
                max_relative = 1e-13
            );
            assert_relative_eq!(
                law.dpotential(eta, s, eta0),
                builtin.dpotential(eta, s, eta0),
                max_relative = 1e-13
            );
            assert_relative_eq!(
                law.d2potential(eta, s, eta0),
                builtin.d2potential(eta, s, eta0),
                max_relative = 1e-13
            );
            let dual: Dual64 = law.potential(Dual64::new(eta, 1.0), Dual64::new(s, -1.0), eta0);
            assert_relative_eq!(
                dual.eps,
                builtin.dpotential(eta, s, eta0),
                max_relative = 1e-13
            );
        }
    }
}

#[test]
fn divided_differences_are_free_of_cancellation() {
    let eta0 = 1.3;
    for (builtin, law) in pairs() {
        for &(x, y) in &[
            (0.9, 0.3),
            (1.2, 1.1999),
            (0.5, 0.5 + 1e-12),
            (1.29, 0.01),
            (0.7, 0.7),
        ] {
            let (sx, sy) = (eta0 - x, eta0 - y);
            let exact = builtin.w_divided_difference(x, sx, y, sy, eta0);
            let ours = law.w_divided_difference(x, sx, y, sy, eta0);
            assert_relative_eq!(ours, exact, max_relative = 1e-13);
        }
    }
}

#[test]
fn slopes_of_every_function_match_the_limit_and_the_quotient() {
    // For each function: at far-apart points the slope is the difference quotient; at
    // nearly equal points it tends to the derivative without losing digits.
    for src in [
        "sqrt(eta)",
        "cbrt(eta)",
        "exp(eta)",
        "expm1(-eta)",
        "log(eta)",
        "log1p(eta)",
        "sin(3*eta)",
        "cos(3*eta)",
        "tan(eta)",
        "sinh(eta)",
        "cosh(eta)",
        "tanh(2*eta)",
        "atan(eta)",
        "asinh(eta)",
        "abs(eta - 0.5)",
        "eta^2.5",
        "eta^-3",
        "eta/(1 + eta)",
        "min(eta, 0.6)",
        "max(eta, 0.6)",
        "if(eta < 0.6, eta^2, 0.36)",
        "eta^eta",
    ] {
        let law = CustomSpring::new(src, &[], false).unwrap();
        let tape = &law.law.free;
        let f = |e: f64| tape.eval(e, 1.0 - e, 1.0);
        let df = |e: f64| {
            tape.eval(
                Dual64::new(e, 1.0),
                Dual64::new(1.0 - e, -1.0),
                Dual64::from(1.0),
            )
            .eps
        };
        for &(x, y) in &[(0.9, 0.3), (0.2, 0.45), (0.8, 0.7)] {
            let s = tape.slope(x, 1.0 - x, y, 1.0 - y, 1.0);
            assert_relative_eq!(s.d, (f(x) - f(y)) / (x - y), max_relative = 1e-12);
        }
        for &y in &[0.3, 0.8] {
            let x = y + 1e-9;
            let s = tape.slope(x, 1.0 - x, y, 1.0 - y, 1.0);
            assert_relative_eq!(s.d, df(y + 0.5e-9), max_relative = 1e-12);
        }
    }
}

#[test]
fn sweep_angles_match_the_built_ins() {
    let p = Params::new(1.0, 1.3, 1.1);
    for (builtin, law) in pairs() {
        let hb = Hopper::new(builtin, p).unwrap();
        let hc = Hopper::new(SpringLaw::Custom(law), p).unwrap();
        for &(v, d) in &[(4.0, 0.3), (9.0, -0.3), (2.0, 1.05), (20.0, 0.05)] {
            let a: f64 = sweep_angle(&hb, v, d);
            let b: f64 = sweep_angle(&hc, v, d);
            assert!((a - b).abs() < 1e-13, "{v} {d}: {a} vs {b}");
            let da: Dual64 = sweep_angle(&hb, Dual64::from(v), Dual64::new(d, 1.0));
            let db: Dual64 = sweep_angle(&hc, Dual64::from(v), Dual64::new(d, 1.0));
            assert_relative_eq!(da.eps, db.eps, max_relative = 1e-11);
        }
    }
}

#[test]
fn binding_folds_eta0_and_shares_subexpressions() {
    let law = CustomSpring::new(
        "c/2*(1/eta^2 - 1/eta0^2) + 0*(eta0-eta)^2",
        &[("c", 2.0)],
        false,
    )
    .unwrap();
    let free = law.tape_len(f64::NAN);
    let bound = law.clone().bind(1.5).unwrap();
    assert!(
        bound.tape_len(1.5) < free,
        "{} vs {free}",
        bound.tape_len(1.5)
    );
    assert_eq!(bound.tape_len(2.0), free);
    let lin = custom(
        "k/2*(eta0-eta)^2 + a/4*(eta0 - eta)^4",
        &[("k", 3.0), ("a", 3.0)],
    );
    // s, s², k/2 s², s⁴, a/4 s⁴, sum.
    assert_eq!(lin.tape_len(1.3), 6);
}

#[test]
fn continuation_changes_a_named_parameter() {
    let law = custom(
        "k/2*(eta-eta0)^2 + a*(eta-eta0)^4",
        &[("k", 2.0), ("a", 3.0)],
    );
    assert_eq!(law.constant("a"), Some(3.0));
    assert_eq!(law.constant("eta0"), None);
    let changed = law
        .with_constant("a", 5.0)
        .unwrap()
        .unwrap()
        .bind(1.3)
        .unwrap();
    assert_eq!(changed.constant("a"), Some(5.0));
    assert_relative_eq!(
        changed.potential(1.0, 0.3, 1.3),
        0.09 + 5.0 * 0.0081,
        max_relative = 1e-14
    );
    assert!(law.with_constant("b", 1.0).is_none());
}

fn refused(src: &str, params: &[(&str, f64)]) -> String {
    match CustomSpring::new(src, params, false).and_then(|l| l.bind(1.5)) {
        Ok(_) => panic!("{src} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_laws_are_refused_with_the_reason() {
    let e = refused("k/2*(eta-eta0)^^2", &[("k", 1.0)]);
    assert!(e.contains("position 15") && e.contains('^'), "{e}");
    assert!(refused("k*eta", &[("k", 1.0), ("k", 2.0)]).contains("twice"));
    assert!(refused("k*(eta0-eta)", &[("k", f64::NAN)]).contains("finite"));
    assert!(refused("k*(eta0-eta)", &[("eta", 1.0)]).contains("not allowed"));
    assert!(refused("k*(eta0-eta)", &[("k", 1.0), ("b", 1.0)]).contains("does not appear"));
    let e = refused("log(eta - 0.5)", &[]);
    assert!(e.contains("not finite"), "{e}");
    let e = refused("1/eta", &[]);
    assert!(e.contains("stores energy at rest length"), "{e}");
    // Rounding at rest length is not energy stored.
    assert!(
        CustomSpring::new("(eta/eta0)^-2 - 1", &[], false)
            .unwrap()
            .bind(0.3)
            .is_ok()
    );
    let pulls = CustomSpring::new("(eta-eta0)^3", &[], true)
        .unwrap()
        .bind(1.5);
    assert!(pulls.unwrap_err().to_string().contains("outwards"));
    assert!(
        CustomSpring::new("(eta-eta0)^2", &[], true)
            .unwrap()
            .bind(1.5)
            .is_ok()
    );
}

#[test]
fn hoppers_bind_their_law() {
    let law = CustomSpring::new("1/eta - 1/eta0", &[], false).unwrap();
    assert!(Hopper::new(law.clone(), Params::new(1.0, 1.5, 1.0)).is_ok());
    let bad = CustomSpring::new("1/eta - 1/1.5", &[], false).unwrap();
    assert!(Hopper::new(bad.clone(), Params::new(1.0, 1.5, 1.0)).is_ok());
    assert!(Hopper::new(bad, Params::new(1.0, 1.2, 1.0)).is_err());
}

#[test]
fn differences_from_rest_length_keep_their_relative_precision() {
    // f(η) − f(η0) written out cancels near rest length; the compiler reads it as
    // −s f[η, η0] instead, so V and V′ keep full relative precision there.
    let eta0 = 1.3;
    for (builtin, law) in pairs() {
        for k in 3..15 {
            let s = 10f64.powi(-k);
            let eta = eta0 - s;
            assert_relative_eq!(
                law.potential(eta, s, eta0),
                builtin.potential(eta, s, eta0),
                max_relative = 1e-12
            );
            assert_relative_eq!(
                law.dpotential(eta, s, eta0),
                builtin.dpotential(eta, s, eta0),
                max_relative = 1e-12
            );
            let dual: Dual64 = law.potential(Dual64::new(eta, 1.0), Dual64::new(s, -1.0), eta0);
            assert_relative_eq!(
                dual.eps,
                builtin.dpotential(eta, s, eta0),
                max_relative = 1e-12
            );
        }
    }
    let quotient = custom("(eta/eta0)^-2 - 1", &[]);
    let s = 1e-9;
    let exact = (1.3f64 / (1.3 - s)).powi(2) - 1.0;
    let series = 2.0 * s / 1.3 + 3.0 * (s / 1.3).powi(2);
    assert!(
        (exact - series).abs() > 1e-17,
        "the plain formula does lose digits here"
    );
    assert_relative_eq!(
        quotient.potential(1.3 - s, s, 1.3),
        series,
        max_relative = 1e-12
    );
}

#[test]
fn near_glancing_contact_formulas_sweep_like_the_built_ins() {
    let p = Params::new(1.0, 1.3, 1.1);
    for (builtin, law) in pairs() {
        let hb = Hopper::new(builtin, p).unwrap();
        let hc = Hopper::new(SpringLaw::Custom(law), p).unwrap();
        for &gap in &[1e-3, 1e-5, 1e-7, 1e-9] {
            let d = 1.1 - std::f64::consts::FRAC_PI_2 + gap;
            let a: f64 = sweep_angle(&hb, 5.0, d);
            let b: f64 = sweep_angle(&hc, 5.0, d);
            assert!((a - b).abs() <= 4e-16 + 1e-13 * a, "{gap}: {a} vs {b}");
            let da: Dual64 = sweep_angle(&hb, Dual64::from(5.0), Dual64::new(d, 1.0));
            let db: Dual64 = sweep_angle(&hc, Dual64::from(5.0), Dual64::new(d, 1.0));
            assert_relative_eq!(da.eps, db.eps, max_relative = 1e-11);
        }
    }
}

use super::parse::{MAX_CHARS, MAX_DEPTH, parse};

#[test]
fn tapes_of_ordinary_formulas_are_those_of_the_recursive_compiler() {
    // (formula, tape with η0 free, tape bound to η0 = 1.3), as compiled before the compiler
    // walked the tree with explicit stacks.
    let cases = [
        (
            "k/2*(eta0-eta)^2 + a/4*(eta0 - eta)^4",
            "[S, Powi(0, 2), Powi(0, 4), MulC(2, 0.75), Add(1, 3)]",
            "[S, Powi(0, 2), Powi(0, 4), MulC(2, 0.75), Add(1, 3)]",
        ),
        (
            "k/2*(1/eta - 1/eta0)^2",
            "[Eta0, CDiv(1.0, 0), Eta, CDiv(1.0, 2), Sub(3, 1), Powi(4, 2)]",
            "[FromRest(0), Powi(0, 2)] sub[0.7692307692307692: [Eta, CDiv(1.0, 0)]] flat[[Eta, CDiv(1.0, 0), AddC(1, -0.7692307692307692), Powi(2, 2)]]",
        ),
        (
            "k*a^2*(exp((eta0-eta)/a) - 1 - (eta0-eta)/a)",
            "[S, DivC(0, 3.0), Call(Exp, 1), AddC(2, -1.0), Sub(3, 1), MulC(4, 18.0)]",
            "[S, DivC(0, 3.0), FromRest(0), Sub(2, 1), MulC(3, 18.0)] sub[1.0: [S, DivC(0, 3.0), Call(Exp, 1)]] flat[[S, DivC(0, 3.0), Call(Exp, 1), AddC(2, -1.0), Sub(3, 1), MulC(4, 18.0)]]",
        ),
        (
            "k*(exp(1/eta - 1/eta0) - 1)",
            "[Eta0, CDiv(1.0, 0), Eta, CDiv(1.0, 2), Sub(3, 1), Call(Exp, 4), AddC(5, -1.0), MulC(6, 2.0)]",
            "[FromRest(0), MulC(0, 2.0)] sub[1.0: [FromRest(0), Call(Exp, 0)] sub[0.7692307692307692: [Eta, CDiv(1.0, 0)]]] flat[[Eta, CDiv(1.0, 0), AddC(1, -0.7692307692307692), Call(Exp, 2), AddC(3, -1.0), MulC(4, 2.0)]]",
        ),
        (
            "if(eta < 1, k*(eta0-eta)^2 + a*(1-eta)^3, k*(eta0-eta)^2)",
            "[Eta, S, Powi(1, 2), MulC(2, 2.0), CSub(1.0, 0), Powi(4, 3), MulC(5, 3.0), Add(3, 6), Const(1.0), Select(Lt, 0, 8, 7, 3)]",
            "[Eta, S, Powi(1, 2), MulC(2, 2.0), CSub(1.0, 0), Powi(4, 3), MulC(5, 3.0), Add(3, 6), Const(1.0), Select(Lt, 0, 8, 7, 3)]",
        ),
        (
            "eta^eta + min(eta, 0.6) - max(eta0 - eta, 0.1) + a - k",
            "[S, Const(0.1), Max(0, 1), Eta, Call(Ln, 3), Mul(3, 4), Call(Exp, 5), Const(0.6), Min(3, 7), Add(6, 8), Sub(9, 2), AddC(10, 3.0), AddC(11, -2.0)]",
            "[S, Const(0.1), Max(0, 1), Eta, Call(Ln, 3), Mul(3, 4), Call(Exp, 5), Const(0.6), Min(3, 7), Add(6, 8), Sub(9, 2), AddC(10, 3.0), AddC(11, -2.0)]",
        ),
        (
            "k*(eta0/eta)^1.7 - k + 0*a",
            "[Eta0, Eta, Div(0, 1), Powf(2, 1.7), MulC(3, 2.0), AddC(4, -2.0)]",
            "[FromRest(0)] sub[2.0: [Eta, CDiv(1.3, 0), Powf(1, 1.7), MulC(2, 2.0)]] flat[[Eta, CDiv(1.3, 0), Powf(1, 1.7), MulC(2, 2.0), AddC(3, -2.0)]]",
        ),
        (
            "k*log(eta0/eta) - k*(eta0-eta)/eta0 + a*sin(eta0-eta)^2",
            "[S, MulC(0, 2.0), Eta0, Div(1, 2), Eta, Div(2, 4), Call(Ln, 5), MulC(6, 2.0), Sub(7, 3), Call(Sin, 0), Powi(9, 2), MulC(10, 3.0), Add(8, 11)]",
            "[S, MulC(0, 2.0), DivC(1, 1.3), Eta, CDiv(1.3, 3), Call(Ln, 4), MulC(5, 2.0), Sub(6, 2), Call(Sin, 0), Powi(8, 2), MulC(9, 3.0), Add(7, 10)]",
        ),
    ];
    for (src, free, bound) in cases {
        let node = parse(src, &["k", "a"]).unwrap();
        assert_eq!(
            Tape::compile(&node, &[2.0, 3.0], None).unwrap().describe(),
            free,
            "{src}"
        );
        let tape = Tape::compile(&node, &[2.0, 3.0], Some(1.3)).unwrap();
        assert_eq!(tape.describe(), bound, "{src}");
    }
}

/// A formula of `n` operations nested in one another, of the given shape; for the shapes that
/// end in a law, `(eta0-eta)^2` counts 2 of them and the formula is V = m s² for some m.
fn nested(shape: &str, n: usize) -> String {
    let law = "(eta0-eta)^2";
    match shape {
        "sum" => format!("{law}{}", "+(eta0-eta)^2".repeat(n - 2)),
        "product" => format!("{law}{}", "*1".repeat(n - 2)),
        "difference" => format!("{law}{}", "-0".repeat(n - 2)),
        "minus" => format!("{}{law}", "-".repeat(n - 2)),
        "power" => format!("(eta0-eta){}", "^1".repeat(n)).replacen("^1", "^2", 1),
        "call" => format!("{}{law}{}", "abs(".repeat(n - 2), ")".repeat(n - 2)),
        "if" => format!("{}{law}{}", "if(eta<2,".repeat(n - 2), ",0)".repeat(n - 2)),
        "right sum" => format!("{}{law}{}", "(0*eta+".repeat(n - 2), ")".repeat(n - 2)),
        _ => unreachable!(),
    }
}

const SHAPES: [&str; 8] = [
    "sum",
    "product",
    "difference",
    "minus",
    "power",
    "call",
    "if",
    "right sum",
];

/// m of V = m s² for [`nested`].
fn multiple(shape: &str, n: usize) -> f64 {
    match shape {
        "sum" => (n - 1) as f64,
        "minus" if n % 2 == 1 => -1.0,
        _ => 1.0,
    }
}

#[test]
fn formulas_nested_too_deep_are_refused_at_the_operation_with_the_limit() {
    for shape in SHAPES {
        assert!(parse(&nested(shape, MAX_DEPTH), &[]).is_ok(), "{shape}");
        let src = nested(shape, MAX_DEPTH + 1);
        let e = parse(&src, &[]).unwrap_err();
        assert!(e.limit, "{shape}");
        assert!(e.message.contains(&format!("more than {MAX_DEPTH}")), "{e}");
        let at = src.chars().nth(e.position).unwrap();
        let operation = "+-*^".contains(at) || at.is_alphabetic();
        assert!(operation, "{shape}: {at:?} at {}", e.position);
    }
    // A sum of MAX_DEPTH + 2 terms: the error is at the operator that nests one too many.
    let src = format!("eta{}", "+1".repeat(MAX_DEPTH + 1));
    let e = CustomSpring::new(&src, &[], false).unwrap_err().to_string();
    let at = 3 + 2 * MAX_DEPTH;
    assert!(e.contains(&format!("at position {at}")), "{e}");
    assert!(e.contains("more than 256 operations"), "{e}");
    assert!(!e.contains('\n'), "one line: {e}");
}

#[test]
fn formulas_longer_than_the_limit_are_refused_with_the_position_and_the_limit() {
    let law = "k/2*(eta0-eta)^2";
    let longest = format!("{law}{}", " ".repeat(MAX_CHARS - law.len()));
    assert!(CustomSpring::new(&longest, &[("k", 1.0)], false).is_ok());
    let e = CustomSpring::new(&format!("{longest}+"), &[("k", 1.0)], false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("longer than 10000 characters (it has 10001)"),
        "{e}"
    );
    assert!(e.contains("at position 10000"), "{e}");
    assert!(!e.contains('\n'), "one line: {e}");
    // Characters, not bytes.
    let wide = format!("{law}{}", "\u{a0}".repeat(MAX_CHARS - law.len()));
    assert_eq!(wide.chars().count(), MAX_CHARS);
    assert!(CustomSpring::new(&wide, &[("k", 1.0)], false).is_ok());
    // A syntax error keeps its picture.
    let e = CustomSpring::new("eta +", &[], false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("position 5:\n"), "{e}");
}

/// Runs `f` on a thread with a small stack: the deepest formulas must not need more.
fn on_small_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn the_deepest_formulas_compile_bind_evaluate_and_drop_on_a_small_stack() {
    on_small_stack(|| {
        for shape in SHAPES {
            let n = MAX_DEPTH;
            let src = nested(shape, n);
            let law = CustomSpring::new(&src, &[], false).unwrap();
            let law = law.bind(1.5).unwrap();
            let m = multiple(shape, n);
            for &eta in &[0.2, 1.0, 1.5 - 1e-9] {
                let s: f64 = 1.5 - eta;
                let v = law.potential(eta, s, 1.5);
                assert_relative_eq!(v, m * s * s, max_relative = 1e-12);
                let dv = law.dpotential(eta, s, 1.5);
                assert_relative_eq!(dv, -2.0 * m * s, max_relative = 1e-12);
                let w = law.w_divided_difference(eta, s, 0.7, 0.8, 1.5);
                assert!(w.is_finite(), "{shape}");
            }
            if m > 0.0 {
                let h = Hopper::new(SpringLaw::Custom(law), Params::new(1.0, 1.5, 1.25)).unwrap();
                let a: f64 = sweep_angle(&h, 5.0, 0.1);
                assert!(a.is_finite(), "{shape}");
            }
        }
    });
}

#[test]
fn parentheses_nest_as_deep_as_the_length_allows() {
    on_small_stack(|| {
        let n = (MAX_CHARS - 12) / 2;
        let src = format!("{}(eta0-eta)^2{}", "(".repeat(n), ")".repeat(n));
        let law = CustomSpring::new(&src, &[], false)
            .unwrap()
            .bind(1.5)
            .unwrap();
        assert_relative_eq!(law.potential(1.0, 0.5, 1.5), 0.25, max_relative = 1e-15);
        // Signs in front of an operand are read without recursion too.
        let src = format!("{}(eta0-eta)^2", "+".repeat(MAX_CHARS - 12));
        assert_eq!(parse(&src, &[]), parse("(eta0-eta)^2", &[]));
    });
}

#[test]
fn the_hostile_formulas_of_the_issue_are_refused_without_a_crash() {
    on_small_stack(|| {
        for src in [
            format!("{}eta{}", "(".repeat(9000), ")".repeat(9000)),
            format!("{}+eta", ["1"; 40000].join("+")),
            format!("{}eta", "-".repeat(40000)),
            format!("{}eta", "2^".repeat(40000)),
            format!("{}eta", "-".repeat(9000)),
            format!("{}eta", "2^".repeat(4000)),
            format!("{}+eta", ["1"; 4000].join("+")),
            format!("{}eta{}", "sqrt(".repeat(1500), ")".repeat(1500)),
        ] {
            let e = CustomSpring::new(&src, &[], false).unwrap_err().to_string();
            let limit = e.contains("more than 256") || e.contains("longer than 10000");
            assert!(e.contains("at position") && limit, "{e}");
        }
    });
}

#[test]
fn differences_from_rest_length_nest_a_bounded_number_of_tapes() {
    // k/2 s² − 0 − 0 ...: each − 0 is a difference from rest length; beyond a few levels they
    // are plain subtractions, which a tape's slopes read the same way.
    let longest = (MAX_CHARS - 16) / 2;
    for n in [1, 2, 3, 10, longest] {
        let src = format!("k/2*(eta0-eta)^2{}", "-0".repeat(n.min(MAX_DEPTH - 4)));
        let law = CustomSpring::new(&src, &[("k", 4.0)], false).unwrap();
        let node = parse(&src, &["k"]).unwrap();
        let tape = Tape::compile(&node, &[4.0], Some(1.5)).unwrap();
        assert_eq!(tape.rest_nesting(), n.min(2), "{n}");
        let law = law.bind(1.5).unwrap();
        for k in 1..15 {
            let s = 10f64.powi(-k);
            assert_relative_eq!(
                law.potential(1.5 - s, s, 1.5),
                2.0 * s * s,
                max_relative = 1e-15
            );
        }
    }
}

#[test]
fn the_largest_formulas_compile_and_bind() {
    // As large as the limits allow, in shapes that make the compiler work: many differences
    // from rest length (nested) and many shared subexpressions. Groups of 100 terms keep them
    // within the depth; each group's sum is 100 instructions, and 4 are within MAX_LEN.
    let largest = |term: &str, tail: &str, groups: usize| {
        let group = format!("+(({}){tail})", vec![term; 100].join("+"));
        let mut src = String::from("(eta0-eta)^2");
        while src.len() + group.len() <= MAX_CHARS && src.matches("+((").count() < groups {
            src += &group;
        }
        src
    };
    let s: f64 = 0.5;
    for (src, term) in [
        (largest("(eta0-eta)^2", "-0-0-0", 4), s * s),
        // Each difference from rest length its own subtape: 100 of them.
        (
            largest("(1/eta-1/eta0)^2", "", 1),
            (1.0 - 1.0 / 1.5_f64).powi(2),
        ),
        // Folded constants, as many as the length allows.
        (largest("1", "*(eta0-eta)^2", usize::MAX), s * s),
    ] {
        let n = 100.0 * src.matches("+((").count() as f64;
        let law = CustomSpring::new(&src, &[], false)
            .unwrap()
            .bind(1.5)
            .unwrap();
        let v = law.potential(1.0, s, 1.5);
        assert_relative_eq!(v, s * s + n * term, max_relative = 1e-12);
    }
    // Distinct operations run into the limit on the tape's length first.
    let distinct: Vec<String> = (1..200).map(|i| format!("{i}*eta^{i}")).collect();
    let e = CustomSpring::new(&distinct.join("+"), &[], false).unwrap_err();
    assert!(e.to_string().contains("512 operations at most"), "{e}");
}

#[test]
fn every_parameter_must_appear_however_many_are_given() {
    let names: Vec<String> = (0..20_000).map(|i| format!("p{i}")).collect();
    let mut params: Vec<(&str, f64)> = names.iter().map(|n| (n.as_str(), 1.0)).collect();
    let e = CustomSpring::new("p0*(eta0-eta)^2", &params, false).unwrap_err();
    assert!(
        e.to_string().contains("parameter p1 does not appear"),
        "{e}"
    );
    params.push(("p7", 2.0));
    let e = CustomSpring::new("p0*(eta0-eta)^2", &params, false).unwrap_err();
    assert!(e.to_string().contains("p7 is given twice"), "{e}");
}
