use super::*;
use crate::spring::{AirSpring, AirSpringLls, LinearSpring, SpringLaw};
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
