//! The one error type of the core.

use thiserror::Error;

/// Why a computation could not start or finish.
///
/// Physical outcomes (a stumble, a reversal, ...) are not errors: they are a
/// [`Status`](crate::Status) on a result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A model parameter or an argument is outside its valid range.
    #[error("{name} must be {range}; got {}", short(*value))]
    InvalidParameter {
        /// The parameter's public name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range, in words.
        range: &'static str,
    },
    /// An option string is not one of the accepted names.
    #[error("{name} must be one of {allowed}; got {value:?}")]
    InvalidOption {
        /// The option's public name.
        name: &'static str,
        /// The offending value.
        value: String,
        /// The accepted values.
        allowed: &'static str,
    },
    /// A user-defined spring law is malformed or unfit (the message says where and why).
    #[error("{0}")]
    InvalidLaw(String),
    /// The inputs do not fit together (a model the map does not cover, arrays of unequal length).
    #[error("{0}")]
    InvalidInput(&'static str),
    /// A result left floating-point range although the inputs were valid (extreme parameters).
    #[error(
        "{what} is not representable in floating point at v = {}, delta = {}; the parameters are too extreme",
        short(*v),
        short(*delta)
    )]
    Overflow {
        /// The quantity.
        what: &'static str,
        /// The speed.
        v: f64,
        /// The touchdown angle.
        delta: f64,
    },
    /// An allocation whose size the inputs set could not be made.
    #[error("not enough memory for {bytes} bytes of results; ask for fewer points")]
    OutOfMemory {
        /// The size asked for.
        bytes: usize,
    },
    /// The operating system refused the threads of a pool.
    #[error("could not start a pool of {0} threads")]
    ThreadPool(usize),
    /// The computation was interrupted (Ctrl-C).
    #[error("interrupted")]
    Interrupted,
}

/// `x` with six significant digits, as C's `%.6g` (and Python's) writes it: `1.5`, `1e+300`,
/// `4.94066e-324`, for messages (Rust's own `Display` writes every digit of 5e-324).
pub fn short(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    if x == 0.0 {
        return if x.is_sign_negative() { "-0" } else { "0" }.into();
    }
    let sci = format!("{x:.5e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    };
    if (-4..6).contains(&exponent) {
        trim(format!("{x:.*}", (5 - exponent) as usize))
    } else {
        let sign = if exponent < 0 { '-' } else { '+' };
        format!(
            "{}e{sign}{:02}",
            trim(mantissa.to_owned()),
            exponent.unsigned_abs()
        )
    }
}

/// `Ok(x)` when `x` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: x,
            range: "finite and > 0",
        })
    }
}

/// `Ok(x)` when `x` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: x,
            range: "finite and >= 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_is_like_percent_g() {
        let cases = [
            (5e-324, "4.94066e-324"),
            (1e300, "1e+300"),
            (1.5, "1.5"),
            (-0.000123456789, "-0.000123457"),
            (123456.7, "123457"),
            (1234567.0, "1.23457e+06"),
            (0.0, "0"),
            (f64::INFINITY, "inf"),
            (100.0, "100"),
            (9.9999996, "10"),
        ];
        for (x, want) in cases {
            assert_eq!(short(x), want, "{x}");
        }
    }
}
