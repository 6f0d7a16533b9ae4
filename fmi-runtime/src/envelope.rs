//! The self-checking envelope of serialized FMU states (FMI 2.0 §2.1.8). The bytes are self-contained, so a state
//! saved in one process restores in another (Reference-FMUs #635 and FMPy #811 are about FMUs that `memcpy`
//! pointers instead):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | the model's magic ([`Model::STATE_MAGIC`]) |
//! | 8 | format version: the runtime's in the high half, the model's ([`Model::STATE_VERSION`]) in the low half |
//! | 8 + n | length n and the model's GUID |
//! | 8 + m | length m and the body |
//! | 8 | FNV-1a 64 checksum of everything before it |
//!
//! Numbers are little-endian.

use crate::model::Model;

/// The version of the runtime's part of the body (interface, state, standard, Co-Simulation options, experiment):
/// 2 since the standard and the options are recorded and states are stored by their fixed codes.
const RUNTIME_VERSION: u64 = 2;

/// Marks a live handle, so that a pointer that is not one of ours (or one already freed and reused) is likely
/// caught instead of trusted.
const HANDLE_TAG: u64 = 0x4357_5354_4154_4531;

/// What an FMU-state pointer points to.
#[derive(Debug)]
pub struct Handle<T> {
    tag: u64,
    /// The saved instance.
    pub saved: T,
}

impl<T> Handle<T> {
    /// A handle for `saved`.
    pub fn new(saved: T) -> Handle<T> {
        Handle {
            tag: HANDLE_TAG,
            saved,
        }
    }

    /// Whether the handle carries this library's tag.
    pub fn is_valid(&self) -> bool {
        self.tag == HANDLE_TAG
    }

    /// Clears the tag before the memory is freed.
    pub fn invalidate(&mut self) {
        self.tag = 0;
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn version<M: Model>() -> u64 {
    (RUNTIME_VERSION << 32) | M::STATE_VERSION
}

/// `body` in the envelope of model `M`.
pub fn seal<M: Model>(body: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(48 + M::DESCRIPTION.guid.len() + body.len());
    bytes.extend_from_slice(&M::STATE_MAGIC);
    bytes.extend_from_slice(&version::<M>().to_le_bytes());
    bytes.extend_from_slice(&(M::DESCRIPTION.guid.len() as u64).to_le_bytes());
    bytes.extend_from_slice(M::DESCRIPTION.guid.as_bytes());
    bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
    bytes.extend_from_slice(body);
    let sum = fnv1a(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    bytes
}

/// Reads fields off the front of a byte string.
pub(crate) struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Cursor<'a> {
        Cursor { bytes, at: 0 }
    }

    /// The next `n` bytes, or a message that says which field the bytes end inside.
    pub(crate) fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], String> {
        let end = usize::try_from(n)
            .ok()
            .and_then(|n| self.at.checked_add(n))
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| format!("the bytes end inside {what} (offset {})", self.at))?;
        let field = &self.bytes[self.at..end];
        self.at = end;
        Ok(field)
    }

    pub(crate) fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().expect("eight bytes"),
        ))
    }

    pub(crate) fn f64(&mut self, what: &str) -> Result<f64, String> {
        self.u64(what).map(f64::from_bits)
    }

    pub(crate) fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }

    /// What is left.
    pub(crate) fn rest(&self) -> &'a [u8] {
        &self.bytes[self.at..]
    }
}

/// The body of bytes [`seal`] wrote for model `M`; anything else is refused with a message that says what is
/// wrong.
pub fn open<M: Model>(bytes: &[u8]) -> Result<&[u8], String> {
    let size = bytes.len();
    let truncated =
        |e: String| format!("the serialized FMU state is truncated ({size} bytes): {e}");
    let mut r = Cursor::new(bytes);
    if r.take(8, "the magic number").map_err(truncated)? != M::STATE_MAGIC {
        return Err(format!(
            "the bytes are not a {} FMU state (wrong magic number)",
            M::DESCRIPTION.model_identifier
        ));
    }
    let found = r.u64("the format version").map_err(truncated)?;
    if found != version::<M>() {
        return Err(format!(
            "the FMU state has format version {found}; this FMU reads version {}",
            version::<M>()
        ));
    }
    let guid_len = r.u64("the GUID length").map_err(truncated)?;
    let guid = r.take(guid_len, "the GUID").map_err(truncated)?;
    if guid != M::DESCRIPTION.guid.as_bytes() {
        return Err(format!(
            "the FMU state belongs to the model with GUID {:?}; this FMU is {}",
            String::from_utf8_lossy(guid),
            M::DESCRIPTION.guid
        ));
    }
    let body_len = r.u64("the body length").map_err(truncated)?;
    let body = r.take(body_len, "the body").map_err(truncated)?;
    let covered = size - r.rest().len();
    let stored = r.u64("the checksum").map_err(truncated)?;
    if !r.rest().is_empty() {
        return Err(format!(
            "the serialized FMU state is too long: {} bytes are left over after the state",
            r.rest().len()
        ));
    }
    if fnv1a(&bytes[..covered]) != stored {
        return Err("the serialized FMU state is corrupted (checksum mismatch)".to_owned());
    }
    Ok(body)
}
