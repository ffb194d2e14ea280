//! `[T; N]` fields of const-generic types through serde, which implements arrays only for
//! literal lengths up to 32. Written as a tuple (a JSON or TOML array); read back only at
//! exactly `N` entries, so a per-joint array that is too short or too long is an error naming
//! both lengths instead of a silent truncation.

use core::fmt;
use core::marker::PhantomData;

use serde::de::{Error, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Writes `[T; N]` as a tuple of `N` elements.
///
/// # Errors
/// Whatever the serializer returns.
pub fn serialize<S: Serializer, T: Serialize, const N: usize>(
    v: &[T; N],
    s: S,
) -> Result<S::Ok, S::Error> {
    let mut t = s.serialize_tuple(N)?;
    for x in v {
        t.serialize_element(x)?;
    }
    t.end()
}

/// Reads exactly `N` elements.
///
/// # Errors
/// An `invalid_length` error when the sequence is shorter or longer than `N`.
pub fn deserialize<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Copy + Default,
{
    exact(d, T::default())
}

/// Reads exactly `N` elements into an array first filled with `fill`.
fn exact<'de, D, T, const N: usize>(d: D, fill: T) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Copy,
{
    struct Exact<T, const N: usize>(T, PhantomData<T>);
    impl<'de, T: Deserialize<'de> + Copy, const N: usize> Visitor<'de> for Exact<T, N> {
        type Value = [T; N];
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "an array of {N} values")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<[T; N], A::Error> {
            exact_seq(seq, self.0, &self)
        }
    }
    d.deserialize_tuple(N, Exact::<T, N>(fill, PhantomData))
}

/// Reads exactly `N` elements of `seq` into an array first filled with `fill`; a sequence
/// shorter or longer is an `invalid_length` error naming its length and `expected`.
fn exact_seq<'de, A, T, const N: usize>(
    mut seq: A,
    fill: T,
    expected: &dyn serde::de::Expected,
) -> Result<[T; N], A::Error>
where
    A: SeqAccess<'de>,
    T: Deserialize<'de> + Copy,
{
    let mut out = [fill; N];
    let mut n = 0;
    while let Some(x) = seq.next_element::<T>()? {
        if n < N {
            out[n] = x;
        }
        n += 1;
    }
    if n == N {
        Ok(out)
    } else {
        Err(A::Error::invalid_length(n, expected))
    }
}

/// `SVector<T, N>` fields through [`serialize`] and [`deserialize`]: nalgebra's own impl
/// reports a too-long array by the length at which it stopped reading (`invalid length 6` for
/// seven values), this one by the length given.
pub mod vector {
    use nalgebra::SVector;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::scalar::Scalar;

    /// Writes the vector as a tuple of `N` elements.
    ///
    /// # Errors
    /// Whatever the serializer returns.
    pub fn serialize<S: Serializer, T: Scalar + Serialize, const N: usize>(
        v: &SVector<T, N>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        let a: [T; N] = (*v).into();
        super::serialize(&a, s)
    }

    /// Reads exactly `N` elements.
    ///
    /// # Errors
    /// An `invalid_length` error naming the length given.
    pub fn deserialize<'de, D, T, const N: usize>(d: D) -> Result<SVector<T, N>, D::Error>
    where
        D: Deserializer<'de>,
        T: Scalar + Deserialize<'de>,
    {
        super::exact::<D, T, N>(d, T::zero()).map(SVector::from)
    }

    /// `Option<SVector<T, N>>` fields (with `#[serde(default)]`): `None` where the key is
    /// absent, otherwise exactly `N` values.
    pub mod option {
        use nalgebra::SVector;
        use serde::{Deserialize, Deserializer, Serialize, Serializer};

        use crate::scalar::Scalar;

        /// Exactly `N` values.
        struct Exact<T: Scalar, const N: usize>(SVector<T, N>);

        impl<'de, T: Scalar + Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                super::deserialize(d).map(Exact)
            }
        }

        /// Writes the vector, if any, as a tuple.
        ///
        /// # Errors
        /// Whatever the serializer returns.
        pub fn serialize<S: Serializer, T: Scalar + Serialize, const N: usize>(
            v: &Option<SVector<T, N>>,
            s: S,
        ) -> Result<S::Ok, S::Error> {
            match v {
                Some(v) => super::serialize(v, s),
                None => s.serialize_none(),
            }
        }

        /// Reads `None` or exactly `N` values.
        ///
        /// # Errors
        /// An `invalid_length` error naming the length given.
        pub fn deserialize<'de, D, T, const N: usize>(
            d: D,
        ) -> Result<Option<SVector<T, N>>, D::Error>
        where
            D: Deserializer<'de>,
            T: Scalar + Deserialize<'de>,
        {
            Ok(Option::<Exact<T, N>>::deserialize(d)?.map(|e| e.0))
        }
    }
}

/// `SVector<T, N>` fields that are most often the same on every joint: read from one number
/// (every joint alike) or exactly `N`, written as one number where every entry is the same
/// (so a file written before the field was per joint reads back as it was written).
pub mod scalar_or_vector {
    use core::fmt;
    use core::marker::PhantomData;

    use nalgebra::SVector;
    use serde::de::{SeqAccess, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::scalar::Scalar;

    /// One number where every entry is the same, else a tuple of `N`.
    ///
    /// # Errors
    /// Whatever the serializer returns.
    pub fn serialize<S: Serializer, T: Scalar + Serialize, const N: usize>(
        v: &SVector<T, N>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match v.iter().next() {
            Some(first) if v.iter().all(|x| x == first) => first.serialize(s),
            _ => super::vector::serialize(v, s),
        }
    }

    /// One number, or exactly `N`.
    ///
    /// # Errors
    /// An `invalid_length` error naming the length given; an `invalid_type` error for
    /// anything else.
    pub fn deserialize<'de, D, T, const N: usize>(d: D) -> Result<SVector<T, N>, D::Error>
    where
        D: Deserializer<'de>,
        T: Scalar + Deserialize<'de>,
    {
        struct Either<T, const N: usize>(PhantomData<T>);
        impl<'de, T: Scalar + Deserialize<'de>, const N: usize> Visitor<'de> for Either<T, N> {
            type Value = SVector<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a number or an array of {N} numbers")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(SVector::repeat(T::of_f64(v)))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
                self.visit_f64(v as f64)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                super::exact_seq(seq, T::zero(), &self).map(SVector::from)
            }
        }
        d.deserialize_any(Either::<T, N>(PhantomData))
    }
}
