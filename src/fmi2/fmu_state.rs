//! FMU states (FMI 2.0 §2.1.8): the handle an importer holds, and the serialized byte format.
//!
//! The bytes are self-contained, so a state saved in one process restores in another (Reference-FMUs #635 and
//! FMPy #811 are about FMUs that `memcpy` pointers instead):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `CWSTATE\0` |
//! | 8 | format version, little-endian |
//! | 8 + n | length n and the model's GUID |
//! | 8 + m | length m and the body ([`Saved`] in its [`Persist`] encoding) |
//! | 8 | FNV-1a 64 checksum of everything before it |

use super::instance::Saved;
use crate::snapshot::{Persist, Reader, Writer};
use crate::variables::GUID;

const MAGIC: &[u8; 8] = b"CWSTATE\0";

/// The version of the byte format; bump it when [`Saved`]'s encoding changes.
pub const FORMAT_VERSION: u64 = 1;

/// Marks a live handle, so that a pointer that is not one of ours (or one already freed and reused) is likely
/// caught instead of trusted.
const HANDLE_TAG: u64 = 0x4357_5354_4154_4531;

/// What `fmi2FMUstate` points to.
#[derive(Debug)]
pub struct Handle {
    tag: u64,
    /// The saved instance.
    pub saved: Saved,
}

impl Handle {
    /// A handle for `saved`.
    pub fn new(saved: Saved) -> Handle {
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

/// The serialized form of a state.
pub fn encode(saved: &Saved) -> Vec<u8> {
    let mut body = Writer::new();
    saved.save(&mut body);
    let body = body.into_bytes();
    let mut w = Writer::new();
    w.put_bytes(MAGIC);
    w.put_u64(FORMAT_VERSION);
    w.put_u64(GUID.len() as u64);
    w.put_bytes(GUID.as_bytes());
    w.put_u64(body.len() as u64);
    w.put_bytes(&body);
    let mut bytes = w.into_bytes();
    let sum = fnv1a(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    bytes
}

/// Reads bytes written by [`encode`], refusing anything else with a message that says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<Saved, String> {
    let size = bytes.len();
    let mut r = Reader::new(bytes);
    let truncated = |e| format!("the serialized FMU state is truncated ({size} bytes): {e}");
    if r.bytes(8, "the magic number").map_err(truncated)? != MAGIC {
        return Err("the bytes are not a CasterWheel FMU state (wrong magic number)".to_owned());
    }
    let version = r.u64("the format version").map_err(truncated)?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "the FMU state has format version {version}; this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let guid_len = r.u64("the GUID length").map_err(truncated)?;
    let guid = r
        .bytes(usize::try_from(guid_len).unwrap_or(usize::MAX), "the GUID")
        .map_err(truncated)?;
    if guid != GUID.as_bytes() {
        return Err(format!(
            "the FMU state belongs to the model with GUID {:?}; this FMU is {GUID}",
            String::from_utf8_lossy(guid)
        ));
    }
    let body_len = r.u64("the body length").map_err(truncated)?;
    let body = r
        .bytes(usize::try_from(body_len).unwrap_or(usize::MAX), "the body")
        .map_err(truncated)?;
    let covered = r.position();
    let stored = r.u64("the checksum").map_err(truncated)?;
    r.finish()
        .map_err(|e| format!("the serialized FMU state is too long: {e}"))?;
    if fnv1a(&bytes[..covered]) != stored {
        return Err("the serialized FMU state is corrupted (checksum mismatch)".to_owned());
    }
    let mut body_reader = Reader::new(body);
    let saved = Saved::load(&mut body_reader)
        .map_err(|e| format!("the FMU state's body is malformed: {e}"))?;
    body_reader
        .finish()
        .map_err(|e| format!("the FMU state's body is malformed: {e}"))?;
    Ok(saved)
}
