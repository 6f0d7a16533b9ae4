//! A reader of what the macOS libraries must hold, since nothing here can load one: the Mach-O header and load
//! commands of a thin dylib or of each slice of a universal one, its export trie, and its code signature with
//! every page's SHA-256 checked against the CodeDirectory (the check macOS makes before it runs ad-hoc signed
//! arm64 code).
//!
//! Formats: `<mach-o/loader.h>`, `<mach-o/fat.h>` and the code-signing blobs of `<kern/cs_blobs.h>` (Apple's
//! open-source headers): a thin file is little-endian, the fat header and the signature's blobs big-endian.

use sha2::{Digest, Sha256};

const MH_MAGIC_64: u32 = 0xfeed_facf;
const FAT_MAGIC: u32 = 0xcafe_babe;
const MH_DYLIB: u32 = 6;

const LC_SYMTAB: u32 = 0x2;
const LC_LOAD_DYLIB: u32 = 0xc;
const LC_ID_DYLIB: u32 = 0xd;
const LC_SEGMENT_64: u32 = 0x19;
const LC_CODE_SIGNATURE: u32 = 0x1d;
const LC_DYLD_INFO: u32 = 0x22;
const LC_VERSION_MIN_MACOSX: u32 = 0x24;
const LC_BUILD_VERSION: u32 = 0x32;
const LC_REQ_DYLD: u32 = 0x8000_0000;
const LC_LOAD_WEAK_DYLIB: u32 = 0x18 | LC_REQ_DYLD;
const LC_REEXPORT_DYLIB: u32 = 0x1f | LC_REQ_DYLD;
const LC_DYLD_EXPORTS_TRIE: u32 = 0x33 | LC_REQ_DYLD;

const CSMAGIC_EMBEDDED_SIGNATURE: u32 = 0xfade_0cc0;
const CSMAGIC_CODEDIRECTORY: u32 = 0xfade_0c02;
const CS_ADHOC: u32 = 0x2;
const CS_HASHTYPE_SHA256: u8 = 2;

/// The CPU types of the two slices.
pub const CPU_ARM64: u32 = 0x0100_000c;
pub const CPU_X86_64: u32 = 0x0100_0007;

/// What one thin Mach-O dylib holds, as far as the checks go.
#[derive(Clone, Debug, PartialEq)]
pub struct Dylib {
    pub cpu: u32,
    /// LC_ID_DYLIB: the install name.
    pub install_name: String,
    /// LC_LOAD_DYLIB and its weak and re-export kin.
    pub dependencies: Vec<String>,
    /// LC_BUILD_VERSION's (or LC_VERSION_MIN_MACOSX's) minimum OS, as "major.minor.patch".
    pub minimum_os: String,
    /// The names in the export trie, without the leading underscore of C symbols.
    pub exports: Vec<String>,
    /// Symbols of the debugger (stabs) in the symbol table, and sections of a __DWARF segment: none once stripped.
    pub debug_symbols: usize,
    pub debug_sections: usize,
    /// The code signature, if any: its identifier, whether ad hoc, and its pages checked.
    pub signature: Option<Signature>,
}

/// An embedded code signature.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    pub identifier: String,
    pub adhoc: bool,
    /// The pages whose SHA-256 the CodeDirectory holds, and how many of them match the file.
    pub pages: usize,
    pub matching: usize,
}

fn u32_le(b: &[u8], at: usize) -> Result<u32, String> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes(s.try_into().expect("4 bytes")))
        .ok_or_else(|| format!("truncated at byte {at}"))
}

fn u32_be(b: &[u8], at: usize) -> Result<u32, String> {
    b.get(at..at + 4)
        .map(|s| u32::from_be_bytes(s.try_into().expect("4 bytes")))
        .ok_or_else(|| format!("truncated at byte {at}"))
}

fn c_string(b: &[u8], at: usize) -> Result<String, String> {
    let rest = b
        .get(at..)
        .ok_or_else(|| format!("a string past the end at {at}"))?;
    let end = rest
        .iter()
        .position(|&c| c == 0)
        .ok_or("an unterminated string")?;
    Ok(String::from_utf8_lossy(&rest[..end]).into_owned())
}

fn uleb(b: &[u8], at: &mut usize) -> Result<u64, String> {
    let mut value = 0u64;
    let mut shift = 0;
    loop {
        let byte = *b.get(*at).ok_or("a truncated ULEB128")?;
        *at += 1;
        value |= u64::from(byte & 0x7f) << shift;
        if byte & 0x80 == 0 {
            return Ok(value);
        }
        shift += 7;
        if shift > 63 {
            return Err("a ULEB128 too long".to_owned());
        }
    }
}

/// "X.Y.Z" of a version packed as xxxx.yy.zz.
fn version(v: u32) -> String {
    format!("{}.{}.{}", v >> 16, (v >> 8) & 0xff, v & 0xff)
}

/// The names in the export trie at `trie` (every terminal node's path).
fn exports(trie: &[u8]) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut stack = vec![(0usize, String::new())];
    let mut visited = 0;
    while let Some((node, prefix)) = stack.pop() {
        visited += 1;
        if visited > 1_000_000 {
            return Err("the export trie does not end".to_owned());
        }
        let mut at = node;
        let terminal = uleb(trie, &mut at)? as usize;
        if terminal > 0 {
            out.push(prefix.strip_prefix('_').unwrap_or(&prefix).to_owned());
        }
        at += terminal;
        let children = *trie.get(at).ok_or("a truncated trie node")?;
        at += 1;
        for _ in 0..children {
            let edge = c_string(trie, at)?;
            at += edge.len() + 1;
            let child = uleb(trie, &mut at)? as usize;
            stack.push((child, format!("{prefix}{edge}")));
        }
    }
    out.sort();
    Ok(out)
}

/// The signature at `blob` (the bytes LC_CODE_SIGNATURE points at), its pages checked against `file`.
fn signature(file: &[u8], blob: &[u8]) -> Result<Signature, String> {
    if u32_be(blob, 0)? != CSMAGIC_EMBEDDED_SIGNATURE {
        return Err("LC_CODE_SIGNATURE holds no embedded signature".to_owned());
    }
    let count = u32_be(blob, 8)? as usize;
    let directory = (0..count)
        .map(|i| u32_be(blob, 12 + 8 * i + 4).map(|o| o as usize))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .find(|&o| u32_be(blob, o).ok() == Some(CSMAGIC_CODEDIRECTORY))
        .ok_or("the signature has no CodeDirectory")?;
    let cd = &blob[directory..];
    let flags = u32_be(cd, 12)?;
    let hash_offset = u32_be(cd, 16)? as usize;
    let ident_offset = u32_be(cd, 20)? as usize;
    let code_slots = u32_be(cd, 28)? as usize;
    let code_limit = u32_be(cd, 32)? as usize;
    let (hash_size, hash_type, page_log2) = (
        *cd.get(36).ok_or("truncated")? as usize,
        *cd.get(37).ok_or("truncated")?,
        *cd.get(39).ok_or("truncated")?,
    );
    if hash_type != CS_HASHTYPE_SHA256 || hash_size != 32 {
        return Err(format!(
            "hash type {hash_type} of {hash_size} bytes, not SHA-256"
        ));
    }
    let page = 1usize << page_log2;
    let mut matching = 0;
    for i in 0..code_slots {
        let from = i * page;
        let to = ((i + 1) * page).min(code_limit);
        let data = file
            .get(from..to)
            .ok_or("a signed page past the end of the file")?;
        let want = cd
            .get(hash_offset + i * 32..hash_offset + (i + 1) * 32)
            .ok_or("a truncated hash slot")?;
        if Sha256::digest(data).as_slice() == want {
            matching += 1;
        }
    }
    Ok(Signature {
        identifier: c_string(cd, ident_offset)?,
        adhoc: flags & CS_ADHOC != 0,
        pages: code_slots,
        matching,
    })
}

/// A thin 64-bit dylib.
pub fn read_thin(file: &[u8]) -> Result<Dylib, String> {
    if u32_le(file, 0)? != MH_MAGIC_64 {
        return Err("not a 64-bit Mach-O file".to_owned());
    }
    if u32_le(file, 12)? != MH_DYLIB {
        return Err(format!("file type {}, not a dylib", u32_le(file, 12)?));
    }
    let mut d = Dylib {
        cpu: u32_le(file, 4)?,
        install_name: String::new(),
        dependencies: Vec::new(),
        minimum_os: String::new(),
        exports: Vec::new(),
        debug_symbols: 0,
        debug_sections: 0,
        signature: None,
    };
    let commands = u32_le(file, 16)? as usize;
    let mut at = 32;
    for _ in 0..commands {
        let (cmd, size) = (u32_le(file, at)?, u32_le(file, at + 4)? as usize);
        if size < 8 {
            return Err(format!("a load command of {size} bytes"));
        }
        match cmd {
            LC_ID_DYLIB => d.install_name = c_string(file, at + u32_le(file, at + 8)? as usize)?,
            LC_LOAD_DYLIB | LC_LOAD_WEAK_DYLIB | LC_REEXPORT_DYLIB => d
                .dependencies
                .push(c_string(file, at + u32_le(file, at + 8)? as usize)?),
            LC_BUILD_VERSION => d.minimum_os = version(u32_le(file, at + 12)?),
            LC_VERSION_MIN_MACOSX => d.minimum_os = version(u32_le(file, at + 8)?),
            LC_DYLD_EXPORTS_TRIE => {
                let (off, len) = (
                    u32_le(file, at + 8)? as usize,
                    u32_le(file, at + 12)? as usize,
                );
                d.exports = exports(
                    file.get(off..off + len)
                        .ok_or("the export trie past the end")?,
                )?;
            }
            LC_SYMTAB => {
                let (symoff, nsyms) = (
                    u32_le(file, at + 8)? as usize,
                    u32_le(file, at + 12)? as usize,
                );
                d.debug_symbols = (0..nsyms)
                    .filter(|i| file.get(symoff + 16 * i + 4).is_some_and(|t| t & 0xe0 != 0))
                    .count();
            }
            LC_SEGMENT_64 => {
                let segment = c_string(&file[at + 8..at + 24], 0).unwrap_or_default();
                let sections = u32_le(file, at + 64)? as usize;
                if segment == "__DWARF" {
                    d.debug_sections += sections;
                }
            }
            LC_CODE_SIGNATURE => {
                let (off, len) = (
                    u32_le(file, at + 8)? as usize,
                    u32_le(file, at + 12)? as usize,
                );
                let blob = file
                    .get(off..off + len)
                    .ok_or("the signature past the end")?;
                d.signature = Some(signature(file, blob)?);
            }
            _ => {}
        }
        at += size;
    }
    // The older LC_DYLD_INFO(_ONLY) holds the trie where LC_DYLD_EXPORTS_TRIE is absent.
    if d.exports.is_empty() {
        let mut at = 32;
        for _ in 0..commands {
            let (cmd, size) = (u32_le(file, at)?, u32_le(file, at + 4)? as usize);
            if cmd == LC_DYLD_INFO || cmd == (LC_DYLD_INFO | LC_REQ_DYLD) {
                let (off, len) = (
                    u32_le(file, at + 40)? as usize,
                    u32_le(file, at + 44)? as usize,
                );
                d.exports = exports(
                    file.get(off..off + len)
                        .ok_or("the export trie past the end")?,
                )?;
            }
            at += size;
        }
    }
    Ok(d)
}

/// Every slice of a universal (fat) file, or the one of a thin file.
pub fn read(file: &[u8]) -> Result<Vec<Dylib>, String> {
    if u32_be(file, 0)? != FAT_MAGIC {
        return Ok(vec![read_thin(file)?]);
    }
    let n = u32_be(file, 4)? as usize;
    (0..n)
        .map(|i| {
            let entry = 8 + 20 * i;
            let (offset, size) = (
                u32_be(file, entry + 8)? as usize,
                u32_be(file, entry + 12)? as usize,
            );
            let slice = file
                .get(offset..offset + size)
                .ok_or("a slice past the end")?;
            let d = read_thin(slice)?;
            if d.cpu != u32_be(file, entry)? {
                return Err("a slice's CPU type differs from the fat header's".to_owned());
            }
            Ok(d)
        })
        .collect()
}

/// Symbols zig's linker and its compiler runtime export from every dylib besides the library's own: the
/// dylib's header and `__dso_handle` (the linker's), and the OS-version checks of compiler-rt that Rust's std
/// calls. ld64 would keep them private; zig's linker does not.
pub const LINKER_EXPORTS: [&str; 4] = [
    "__dso_handle",
    "__isOSVersionAtLeast",
    "__isPlatformVersionAtLeast",
    "_mh_dylib_header",
];

/// What one macOS library of an archive must be: `cpu`'s slice, of install name `<id>.dylib`, loading only
/// libSystem, stripped, for `minimum_os`, and exporting what the Linux library exports (`linux_exports`) and
/// nothing more than [`LINKER_EXPORTS`]. An arm64 slice must be ad-hoc signed with every page's hash right: macOS
/// on Apple silicon runs no unsigned native code. zig's linker signs arm64 and cannot sign x86_64 (it has no
/// `-adhoc_codesign`); x86_64 code needs no signature on Intel Macs nor under Rosetta, so an x86_64 slice may
/// have none, and one it has must be right.
pub fn check(
    what: &str,
    d: &Dylib,
    cpu: u32,
    id: &str,
    minimum_os: &str,
    linux_exports: &[String],
) -> Result<(), String> {
    let fail = |why: String| Err(format!("{what}: {why}"));
    if d.cpu != cpu {
        return fail(format!("CPU type {:#x}, not {cpu:#x}", d.cpu));
    }
    if d.install_name != format!("{id}.dylib") {
        return fail(format!("install name {:?}", d.install_name));
    }
    if d.dependencies != ["/usr/lib/libSystem.B.dylib"] {
        return fail(format!("loads {:?}", d.dependencies));
    }
    if d.minimum_os != format!("{minimum_os}.0") {
        return fail(format!("minimum macOS {}, not {minimum_os}", d.minimum_os));
    }
    if d.debug_symbols > 0 || d.debug_sections > 0 {
        return fail(format!(
            "not stripped: {} debugger symbols, {} __DWARF sections",
            d.debug_symbols, d.debug_sections
        ));
    }
    match &d.signature {
        Some(s) if s.adhoc && s.pages > 0 && s.matching == s.pages => {}
        None if cpu == CPU_X86_64 => {}
        other => return fail(format!("signature {other:?}")),
    }
    let own: Vec<&String> = d
        .exports
        .iter()
        .filter(|e| !LINKER_EXPORTS.contains(&e.as_str()))
        .collect();
    let linux: Vec<&String> = linux_exports.iter().collect();
    if own != linux {
        let extra: Vec<&&String> = own.iter().filter(|e| !linux.contains(e)).take(5).collect();
        let missing: Vec<&&String> = linux.iter().filter(|e| !own.contains(e)).take(5).collect();
        return fail(format!(
            "exports {} names against Linux's {} (extra {extra:?}, missing {missing:?})",
            own.len(),
            linux.len()
        ));
    }
    Ok(())
}

/// A copy of a signed slice with one byte of its code changed: what [`check`] must refuse, so that a check that
/// hashes nothing would be seen.
pub fn tampered(slice: &[u8]) -> Vec<u8> {
    let mut bytes = slice.to_vec();
    // Past the header and load commands, inside the first signed pages.
    let at = 0x2000.min(bytes.len() - 1);
    bytes[at] ^= 0x5a;
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_export_trie_gives_its_terminal_paths_and_a_version_its_three_parts() {
        // The root: not terminal, two edges, "_fmi2" to a node with the edges "GetVersion" and "Reset" below it.
        let mut trie = vec![0u8, 1];
        trie.extend(b"_fmi2\0");
        // The child right after this edge's offset byte.
        trie.push(9);
        assert_eq!(trie.len(), 9);
        trie.extend([0u8, 2]);
        trie.extend(b"GetVersion\0");
        let get_version = trie.len() + 1 + b"Reset\0".len() + 1;
        trie.push(get_version as u8);
        trie.extend(b"Reset\0");
        trie.push((get_version + 4) as u8);
        // Two terminal leaves: size 2 (flags, address), no children.
        trie.extend([2u8, 0, 0x10, 0]);
        trie.extend([2u8, 0, 0x20, 0]);
        assert_eq!(exports(&trie).unwrap(), ["fmi2GetVersion", "fmi2Reset"]);
        assert_eq!(version(0x000b_0000), "11.0.0");
        assert_eq!(version(0x000a_0c00), "10.12.0");
        let mut at = 0;
        assert_eq!(uleb(&[0xe5, 0x8e, 0x26], &mut at).unwrap(), 624_485);
        assert!(read(b"\x7fELF\x02\x01\x01\0\0\0\0\0\0\0\0\0").is_err());
    }
}
