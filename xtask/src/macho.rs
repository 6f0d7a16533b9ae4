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
const CS_LINKER_SIGNED: u32 = 0x2_0000;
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

/// The names in the export trie at `trie` (every terminal node's path), without the leading underscore.
fn exports(trie: &[u8]) -> Result<Vec<String>, String> {
    Ok(trie_entries(trie)?
        .into_iter()
        .map(|(name, _)| name.strip_prefix('_').unwrap_or(&name).to_owned())
        .collect())
}

/// Every terminal node of the export trie: its full symbol name and its terminal information (flags and
/// address, as the bytes they are), sorted by name.
fn trie_entries(trie: &[u8]) -> Result<Vec<(String, Vec<u8>)>, String> {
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
            let info = trie.get(at..at + terminal).ok_or("a truncated terminal")?;
            out.push((prefix.clone(), info.to_vec()));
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

/// A node of an export trie being written: its terminal information, and its edges (distinct first bytes).
struct Node {
    terminal: Option<Vec<u8>>,
    edges: Vec<(Vec<u8>, Node)>,
}

/// A name (or what is left of it below a node) and its terminal information.
type Entry = (Vec<u8>, Vec<u8>);

/// The radix trie of `entries` (suffix, terminal information): at each node the suffixes grouped by their first
/// byte, each group's edge its longest common prefix, so that no edge is a prefix of another (dyld follows the
/// first edge that is a prefix of what is left of the name).
fn radix(entries: Vec<Entry>) -> Node {
    let mut node = Node {
        terminal: None,
        edges: Vec::new(),
    };
    let mut groups: Vec<(u8, Vec<Entry>)> = Vec::new();
    for (suffix, info) in entries {
        match suffix.first() {
            None => node.terminal = Some(info),
            Some(&c) => match groups.iter_mut().find(|(g, _)| *g == c) {
                Some((_, members)) => members.push((suffix, info)),
                None => groups.push((c, vec![(suffix, info)])),
            },
        }
    }
    for (_, members) in groups {
        let first = &members[0].0;
        let common = (1..=first.len())
            .take_while(|&n| {
                members
                    .iter()
                    .all(|(s, _)| s.len() >= n && s[..n] == first[..n])
            })
            .last()
            .unwrap_or(1);
        let edge = first[..common].to_vec();
        let rest = members
            .into_iter()
            .map(|(s, i)| (s[common..].to_vec(), i))
            .collect();
        node.edges.push((edge, radix(rest)));
    }
    node
}

fn push_uleb(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

/// The trie's bytes: the nodes in depth-first order, each child's offset a ULEB128 whose length depends on the
/// offsets, so laid out again until the offsets stay put (as Apple's linker does).
fn serialize(root: &Node) -> Vec<u8> {
    fn flatten<'a>(n: &'a Node, out: &mut Vec<&'a Node>) {
        out.push(n);
        for (_, child) in &n.edges {
            flatten(child, out);
        }
    }
    let mut nodes = Vec::new();
    flatten(root, &mut nodes);
    let index = |n: &Node| {
        nodes
            .iter()
            .position(|m| std::ptr::eq(*m, n))
            .expect("a node of the trie")
    };
    let mut offsets = vec![0u64; nodes.len()];
    loop {
        let mut bytes = Vec::new();
        let mut next = vec![0u64; nodes.len()];
        for (i, n) in nodes.iter().enumerate() {
            next[i] = bytes.len() as u64;
            match &n.terminal {
                Some(info) => {
                    push_uleb(&mut bytes, info.len() as u64);
                    bytes.extend(info);
                }
                None => bytes.push(0),
            }
            bytes.push(n.edges.len() as u8);
            for (edge, child) in &n.edges {
                bytes.extend(edge);
                bytes.push(0);
                push_uleb(&mut bytes, offsets[index(child)]);
            }
        }
        if next == offsets {
            return bytes;
        }
        offsets = next;
    }
}

/// The load commands of a thin file: (command, its offset in the file, its size).
fn load_commands(file: &[u8]) -> Result<Vec<(u32, usize, usize)>, String> {
    if u32_le(file, 0)? != MH_MAGIC_64 {
        return Err("not a 64-bit Mach-O file".to_owned());
    }
    let mut out = Vec::new();
    let mut at = 32;
    for _ in 0..u32_le(file, 16)? {
        let (cmd, size) = (u32_le(file, at)?, u32_le(file, at + 4)? as usize);
        out.push((cmd, at, size));
        at += size.max(8);
    }
    Ok(out)
}

/// Where the export trie is (offset, length), checked to lie inside the file: LC_DYLD_EXPORTS_TRIE's, or the
/// older LC_DYLD_INFO(_ONLY)'s (a file has one of them).
fn export_trie(file: &[u8]) -> Result<(usize, usize), String> {
    let (off, len) = load_commands(file)?
        .into_iter()
        .find_map(|(cmd, at, _)| match cmd {
            LC_DYLD_EXPORTS_TRIE => Some((u32_le(file, at + 8), u32_le(file, at + 12))),
            c if c == LC_DYLD_INFO || c == (LC_DYLD_INFO | LC_REQ_DYLD) => {
                Some((u32_le(file, at + 40), u32_le(file, at + 44)))
            }
            _ => None,
        })
        .ok_or("no export trie")?;
    let (off, len) = (off? as usize, len? as usize);
    if file.len() < off + len {
        return Err("the export trie past the end".to_owned());
    }
    Ok((off, len))
}

fn put_u32(file: &mut [u8], at: usize, v: u32) {
    file[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

fn put_u64(file: &mut [u8], at: usize, v: u64) {
    file[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

fn u64_le(b: &[u8], at: usize) -> Result<u64, String> {
    b.get(at..at + 8)
        .map(|s| u64::from_le_bytes(s.try_into().expect("8 bytes")))
        .ok_or_else(|| format!("truncated at byte {at}"))
}

/// The thin dylib `file` with the names `drop` (C names, as [`Dylib::exports`] gives them) taken out of its
/// export trie, which is written again in place (it only shrinks; the rest of its space zeroed).
pub fn drop_exports(file: &[u8], drop: &[&str]) -> Result<Vec<u8>, String> {
    let mut out = file.to_vec();
    let (off, len) = export_trie(file)?;
    let region = &file[off..off + len];
    let kept: Vec<Entry> = trie_entries(region)?
        .into_iter()
        .filter(|(name, _)| !drop.iter().any(|d| name.strip_prefix('_') == Some(d)))
        .map(|(name, info)| (name.into_bytes(), info))
        .collect();
    let bytes = serialize(&radix(kept));
    if bytes.len() > len {
        return Err(format!(
            "the new export trie ({} bytes) outgrows the old ({len})",
            bytes.len()
        ));
    }
    out[off..off + len].fill(0);
    out[off..off + bytes.len()].copy_from_slice(&bytes);
    Ok(out)
}

/// The thin dylib `file` signed ad hoc, as Apple's and zig's linkers sign (a CodeDirectory alone, flagged ad hoc
/// and linker-signed, pages of 2^`page_log2` bytes): an existing signature is replaced, or a LC_CODE_SIGNATURE is
/// added in the header's padding and the signature appended at the end of __LINKEDIT.
pub fn sign_adhoc(file: &[u8], identifier: &str, page_log2: u8) -> Result<Vec<u8>, String> {
    let commands = load_commands(file)?;
    let segment = |name: &str| {
        commands.iter().copied().find(|&(cmd, at, _)| {
            cmd == LC_SEGMENT_64
                && c_string(&file[at + 8..at + 24], 0).ok().as_deref() == Some(name)
        })
    };
    let (_, linkedit, _) = segment("__LINKEDIT").ok_or("no __LINKEDIT segment")?;
    let (_, text, _) = segment("__TEXT").ok_or("no __TEXT segment")?;
    let mut out = file.to_vec();
    let signature_command = match commands
        .iter()
        .find(|(cmd, _, _)| *cmd == LC_CODE_SIGNATURE)
    {
        Some(&(_, at, _)) => {
            let dataoff = u32_le(file, at + 8)? as usize;
            out.truncate(dataoff);
            at
        }
        None => {
            let end = 32 + u32_le(file, 20)? as usize;
            let first_section = commands
                .iter()
                .filter(|(cmd, _, _)| *cmd == LC_SEGMENT_64)
                .flat_map(|&(_, at, _)| {
                    let n = u32_le(file, at + 64).unwrap_or(0) as usize;
                    (0..n).map(move |s| u32_le(file, at + 72 + 80 * s + 48).unwrap_or(0) as usize)
                })
                .filter(|&o| o > 0)
                .min()
                .unwrap_or(usize::MAX);
            if end + 16 > first_section {
                return Err("no room in the header for LC_CODE_SIGNATURE".to_owned());
            }
            put_u32(&mut out, end, LC_CODE_SIGNATURE);
            put_u32(&mut out, end + 4, 16);
            put_u32(&mut out, 16, u32_le(file, 16)? + 1);
            put_u32(&mut out, 20, u32_le(file, 20)? + 16);
            out.resize(out.len().next_multiple_of(16), 0);
            end
        }
    };
    let dataoff = out.len();
    let page = 1usize << page_log2;
    let slots = dataoff.div_ceil(page);
    let ident = identifier.as_bytes();
    let (ident_offset, hash_offset) = (88, 88 + ident.len() + 1);
    let cd_len = hash_offset + 32 * slots;
    let blob_len = 20 + cd_len;
    let datasize = blob_len.next_multiple_of(16);
    put_u32(&mut out, signature_command + 8, dataoff as u32);
    put_u32(&mut out, signature_command + 12, datasize as u32);
    let linkedit_fileoff = u64_le(&out, linkedit + 40)?;
    let filesize = (dataoff + datasize) as u64 - linkedit_fileoff;
    put_u64(&mut out, linkedit + 48, filesize);
    put_u64(&mut out, linkedit + 32, filesize.next_multiple_of(0x4000));
    let text_filesize = u64_le(&out, text + 48)?;
    // The code pages hashed are the file before the signature, with the header as it is now.
    let hashes: Vec<u8> = (0..slots)
        .flat_map(|i| Sha256::digest(&out[i * page..((i + 1) * page).min(dataoff)]).to_vec())
        .collect();
    let be = |v: u32| v.to_be_bytes();
    let mut blob = Vec::with_capacity(datasize);
    blob.extend(be(CSMAGIC_EMBEDDED_SIGNATURE));
    blob.extend(be(blob_len as u32));
    blob.extend(be(1));
    blob.extend(be(0)); // CSSLOT_CODEDIRECTORY
    blob.extend(be(20));
    blob.extend(be(CSMAGIC_CODEDIRECTORY));
    blob.extend(be(cd_len as u32));
    blob.extend(be(0x20400));
    blob.extend(be(CS_ADHOC | CS_LINKER_SIGNED));
    blob.extend(be(hash_offset as u32));
    blob.extend(be(ident_offset as u32));
    blob.extend(be(0)); // no special slots
    blob.extend(be(slots as u32));
    blob.extend(be(dataoff as u32));
    blob.extend([32, CS_HASHTYPE_SHA256, 0, page_log2]);
    blob.extend(be(0)); // spare2
    blob.extend(be(0)); // scatterOffset
    blob.extend(be(0)); // teamOffset
    blob.extend(be(0)); // spare3
    blob.extend(0u64.to_be_bytes()); // codeLimit64
    blob.extend(0u64.to_be_bytes()); // execSegBase
    blob.extend(text_filesize.to_be_bytes()); // execSegLimit
    blob.extend(0u64.to_be_bytes()); // execSegFlags
    debug_assert_eq!(blob.len(), 20 + ident_offset);
    blob.extend(ident);
    blob.push(0);
    blob.extend(hashes);
    blob.resize(datasize, 0);
    out.extend(blob);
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
    for (cmd, at, size) in load_commands(file)? {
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
    }
    let (off, len) = export_trie(file)?;
    d.exports = exports(&file[off..off + len])?;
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
/// calls. Apple's linker keeps them private; [`finish`] takes them out of the export trie.
pub const LINKER_EXPORTS: [&str; 4] = [
    "__dso_handle",
    "__isOSVersionAtLeast",
    "__isPlatformVersionAtLeast",
    "_mh_dylib_header",
];

/// A library as zig linked it made what the archives ship: [`LINKER_EXPORTS`] out of its export trie, then
/// signed ad hoc again ([`sign_adhoc`]: zig signs arm64 but cannot sign x86_64, having no `-adhoc_codesign`), with
/// the pages Apple's linker uses (16 KiB on arm64, 4 KiB on x86_64) and the library's model identifier as the
/// signature's identifier.
pub fn finish(file: &[u8], identifier: &str) -> Result<Vec<u8>, String> {
    let page_log2 = match u32_le(file, 4)? {
        CPU_ARM64 => 14,
        _ => 12,
    };
    sign_adhoc(&drop_exports(file, &LINKER_EXPORTS)?, identifier, page_log2)
}

/// What one macOS library of an archive must be: `cpu`'s slice, of install name `<id>.dylib`, loading only
/// libSystem, stripped, for `minimum_os`, exporting exactly what the Linux library exports (`linux_exports`), and
/// ad-hoc signed with every page's hash right (macOS on Apple silicon runs no unsigned native code).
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
        Some(s) if s.adhoc && s.pages > 0 && s.matching == s.pages && s.identifier == id => {}
        other => return fail(format!("signature {other:?}")),
    }
    let own: Vec<&String> = d.exports.iter().collect();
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

    #[test]
    fn a_written_trie_reads_back_with_names_that_prefix_one_another() {
        // Names that are prefixes of others, as the FMI functions are (fmi2GetReal, fmi2GetRealOutputDerivatives):
        // no edge may be a prefix of another at the same node.
        let names = [
            "_fmi2GetReal",
            "_fmi2GetRealOutputDerivatives",
            "_fmi2Reset",
            "_fmi3GetFloat64",
            "_x",
        ];
        let entries: Vec<Entry> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_bytes().to_vec(), vec![0, 0x80 + i as u8, 0x01]))
            .collect();
        let root = radix(entries.clone());
        for (i, (a, _)) in root.edges.iter().enumerate() {
            for (b, _) in &root.edges[i + 1..] {
                assert_ne!(a[0], b[0], "two edges start alike");
            }
        }
        let back = trie_entries(&serialize(&root)).unwrap();
        let want: Vec<(String, Vec<u8>)> = entries
            .into_iter()
            .map(|(n, i)| (String::from_utf8(n).unwrap(), i))
            .collect();
        assert_eq!(back, want);
    }
}
