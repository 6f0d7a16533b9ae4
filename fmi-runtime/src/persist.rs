//! The body of an FMU state: a self-contained byte encoding of a model's fields (for `fmi2SerializeFMUstate`),
//! little-endian numbers in a fixed order, no pointers, every read bounds-checked. Each type that is part of an
//! FMU state says how it is written in [`Persist`], a struct field by field through [`persist_fields!`](crate::persist_fields);
//! [`envelope`](crate::envelope) adds the header and checksum around it.

use std::fmt;

use nalgebra::SVector;

/// Why bytes could not be read back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SnapshotError {
    /// The bytes end before `what` is complete.
    Truncated {
        /// What was being read.
        what: &'static str,
        /// Offset at which it started.
        at: usize,
    },
    /// A tag or flag with a value no writer produces.
    BadValue {
        /// What was being read.
        what: &'static str,
        /// The value found.
        value: u64,
    },
    /// Bytes left over after the last field.
    TrailingBytes(usize),
    /// Fields that parse but that no instance can hold together (a forged or damaged body whose checksum
    /// was made to match): what is wrong.
    Inconsistent(String),
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SnapshotError::Truncated { what, at } => {
                write!(f, "the bytes end inside {what} (offset {at})")
            }
            SnapshotError::BadValue { what, value } => {
                write!(f, "{what} has the impossible value {value}")
            }
            SnapshotError::TrailingBytes(n) => write!(f, "{n} bytes are left over after the state"),
            SnapshotError::Inconsistent(what) => {
                write!(f, "no instance can be in this state: {what}")
            }
        }
    }
}

impl std::error::Error for SnapshotError {}

/// Appends fields.
#[derive(Debug, Default)]
pub struct Writer {
    bytes: Vec<u8>,
}

impl Writer {
    /// An empty buffer.
    pub fn new() -> Writer {
        Writer::default()
    }

    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    /// Raw bytes.
    pub fn put_bytes(&mut self, b: &[u8]) {
        self.bytes.extend_from_slice(b);
    }

    /// A u64, little-endian.
    pub fn put_u64(&mut self, v: u64) {
        self.put_bytes(&v.to_le_bytes());
    }

    /// An f64 by its bits, so NaN payloads and signed zeros survive.
    pub fn put_f64(&mut self, v: f64) {
        self.put_u64(v.to_bits());
    }

    /// One byte.
    pub fn put_u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
}

/// Reads fields back in the order they were written.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, pos: 0 }
    }

    /// How many bytes have been read.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// `n` raw bytes.
    pub fn bytes(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], SnapshotError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or(SnapshotError::Truncated { what, at: self.pos })?;
        let out = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(out)
    }

    /// A little-endian u64.
    pub fn u64(&mut self, what: &'static str) -> Result<u64, SnapshotError> {
        let b = self.bytes(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    /// An f64 from its bits.
    pub fn f64(&mut self, what: &'static str) -> Result<f64, SnapshotError> {
        self.u64(what).map(f64::from_bits)
    }

    /// One byte.
    pub fn u8(&mut self, what: &'static str) -> Result<u8, SnapshotError> {
        Ok(self.bytes(1, what)?[0])
    }

    /// A flag written as 0 or 1.
    pub fn bool(&mut self, what: &'static str) -> Result<bool, SnapshotError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(SnapshotError::BadValue {
                what,
                value: v.into(),
            }),
        }
    }

    /// Fails unless every byte was read.
    pub fn finish(self) -> Result<(), SnapshotError> {
        match self.bytes.len() - self.pos {
            0 => Ok(()),
            n => Err(SnapshotError::TrailingBytes(n)),
        }
    }
}

/// A value that is part of an FMU state.
pub trait Persist: Sized {
    /// Appends the value.
    fn save(&self, w: &mut Writer);
    /// Reads a value written by [`Persist::save`].
    fn load(r: &mut Reader) -> Result<Self, SnapshotError>;
}

/// Implements [`Persist`] for a struct field by field, in the order listed: `save` and `load` come from the one
/// list, so their orders cannot drift apart, and a field left out fails to compile (the struct literal needs
/// every field).
#[macro_export]
macro_rules! persist_fields {
    ($ty:ident $(<const $n:ident: usize>)? { $($field:ident),* $(,)? }) => {
        impl$(<const $n: usize>)? $crate::persist::Persist for $ty$(<$n>)? {
            fn save(&self, w: &mut $crate::persist::Writer) {
                $( $crate::persist::Persist::save(&self.$field, w); )*
            }
            fn load(
                r: &mut $crate::persist::Reader,
            ) -> Result<Self, $crate::persist::SnapshotError> {
                Ok($ty {
                    $( $field: $crate::persist::Persist::load(r)?, )*
                })
            }
        }
    };
}

impl Persist for f64 {
    fn save(&self, w: &mut Writer) {
        w.put_f64(*self);
    }
    fn load(r: &mut Reader) -> Result<f64, SnapshotError> {
        r.f64("a real number")
    }
}

impl Persist for u64 {
    fn save(&self, w: &mut Writer) {
        w.put_u64(*self);
    }
    fn load(r: &mut Reader) -> Result<u64, SnapshotError> {
        r.u64("a counter")
    }
}

impl Persist for bool {
    fn save(&self, w: &mut Writer) {
        w.put_u8(u8::from(*self));
    }
    fn load(r: &mut Reader) -> Result<bool, SnapshotError> {
        r.bool("a flag")
    }
}

impl<const N: usize> Persist for SVector<f64, N> {
    fn save(&self, w: &mut Writer) {
        self.iter().for_each(|x| w.put_f64(*x));
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        let mut v = SVector::<f64, N>::zeros();
        for x in v.iter_mut() {
            *x = r.f64("a vector")?;
        }
        Ok(v)
    }
}

/// As a u64 (a counter).
impl Persist for u32 {
    fn save(&self, w: &mut Writer) {
        w.put_u64(u64::from(*self));
    }
    fn load(r: &mut Reader) -> Result<u32, SnapshotError> {
        let value = r.u64("a count")?;
        u32::try_from(value).map_err(|_| SnapshotError::BadValue {
            what: "a count",
            value,
        })
    }
}

/// As a u64 (a count), refused where it does not fit the platform's usize.
impl Persist for usize {
    fn save(&self, w: &mut Writer) {
        w.put_u64(*self as u64);
    }
    fn load(r: &mut Reader) -> Result<usize, SnapshotError> {
        let value = r.u64("a count")?;
        usize::try_from(value).map_err(|_| SnapshotError::BadValue {
            what: "a count",
            value,
        })
    }
}

/// The longest list a state holds: more is a forged length, refused before anything is allocated for it.
const MAX_LIST: u64 = 1 << 16;

impl<T: Persist> Persist for Vec<T> {
    fn save(&self, w: &mut Writer) {
        w.put_u64(self.len() as u64);
        self.iter().for_each(|x| x.save(w));
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        let n = r.u64("a list's length")?;
        if n > MAX_LIST {
            return Err(SnapshotError::BadValue {
                what: "a list's length",
                value: n,
            });
        }
        (0..n).map(|_| T::load(r)).collect()
    }
}

impl<A: Persist, B: Persist> Persist for (A, B) {
    fn save(&self, w: &mut Writer) {
        self.0.save(w);
        self.1.save(w);
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        Ok((A::load(r)?, B::load(r)?))
    }
}

impl<T: Persist, const K: usize> Persist for [T; K] {
    fn save(&self, w: &mut Writer) {
        self.iter().for_each(|x| x.save(w));
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        let items = (0..K).map(|_| T::load(r)).collect::<Result<Vec<T>, _>>()?;
        items.try_into().map_err(|_| SnapshotError::BadValue {
            what: "an array's length",
            value: K as u64,
        })
    }
}

/// Writes an optional value as [`Option`]'s [`Persist::save`] does, from a reference: what holds a value in one
/// of several variants can save it without building an `Option` of a copy.
pub fn save_optional<T: Persist>(value: Option<&T>, w: &mut Writer) {
    match value {
        None => w.put_u8(0),
        Some(v) => {
            w.put_u8(1);
            v.save(w);
        }
    }
}

impl<T: Persist> Persist for Option<T> {
    fn save(&self, w: &mut Writer) {
        save_optional(self.as_ref(), w);
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        Ok(if r.bool("an optional value's flag")? {
            Some(T::load(r)?)
        } else {
            None
        })
    }
}

/// Appends `value`'s encoding to `out`: a model's `Model::save_state`.
pub fn save_into<T: Persist>(value: &T, out: &mut Vec<u8>) {
    let mut w = Writer::new();
    value.save(&mut w);
    out.extend_from_slice(&w.into_bytes());
}

/// Reads a `T` that is the whole of `bytes` (a model's `Model::load_state` before its own checks).
pub fn load_all<T: Persist>(bytes: &[u8]) -> Result<T, SnapshotError> {
    let mut r = Reader::new(bytes);
    let value = T::load(&mut r)?;
    r.finish()?;
    Ok(value)
}
