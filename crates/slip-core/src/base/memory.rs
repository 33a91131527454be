//! Allocations whose size comes from the user: refused with an error, never an abort, when
//! the memory is not there.

use crate::base::error::Error;

/// A vector of `n` copies of `value`, or [`Error::OutOfMemory`] if it cannot be allocated.
pub fn filled<T: Clone>(n: usize, value: T) -> Result<Vec<T>, Error> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| Error::OutOfMemory {
        bytes: n.saturating_mul(std::mem::size_of::<T>()),
    })?;
    v.resize(n, value);
    Ok(v)
}

/// An empty vector with room for `n` elements, or [`Error::OutOfMemory`].
pub fn with_capacity<T>(n: usize) -> Result<Vec<T>, Error> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| Error::OutOfMemory {
        bytes: n.saturating_mul(std::mem::size_of::<T>()),
    })?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_size_is_an_error() {
        assert!(matches!(
            filled(usize::MAX / 2, 0.0f64),
            Err(Error::OutOfMemory { .. })
        ));
        assert!(with_capacity::<[f64; 9]>(1 << 60).is_err());
        assert_eq!(filled(3, 1u8).unwrap(), vec![1, 1, 1]);
    }
}
