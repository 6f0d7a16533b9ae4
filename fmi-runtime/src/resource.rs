//! The `fmuResourceLocation` URI of `fmi2Instantiate` as a directory (FMI 2.0 §2.1.5: a percent-encoded `file`
//! URI; importers write it as `file:/`, `file:///`, `file://localhost/` or, OMSimulator, `file:////`).

use std::path::PathBuf;

/// The local directory a resource URI points to.
pub fn directory_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("fmuResourceLocation \"{uri}\" is not a file: URI"))?;
    let path = match rest.strip_prefix("//") {
        // file://host/path: only the local host is reachable.
        Some(authority_and_path) if !authority_and_path.starts_with('/') => {
            let (host, path) =
                authority_and_path.split_at(authority_and_path.find('/').unwrap_or(0));
            if host != "localhost" {
                return Err(format!(
                    "fmuResourceLocation \"{uri}\" names the remote host \"{host}\""
                ));
            }
            path
        }
        Some(path) => path,
        None => rest,
    };
    // file:////tmp/x has an empty authority and a path that starts with //.
    let path = path.trim_start_matches('/');
    let decoded = percent_decode(path)
        .ok_or_else(|| format!("fmuResourceLocation \"{uri}\" has a bad %-escape"))?;
    Ok(PathBuf::from(format!("/{decoded}")))
}

fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let hex = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_spelling_importers_use_gives_the_same_directory() {
        let want = PathBuf::from("/tmp/my fmu/resources");
        for uri in [
            "file:/tmp/my%20fmu/resources",
            "file:///tmp/my%20fmu/resources",
            "file:////tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
        ] {
            assert_eq!(directory_from_uri(uri).unwrap(), want, "{uri}");
        }
    }

    #[test]
    fn malformed_uris_are_refused_with_the_uri_in_the_message() {
        for uri in [
            "http://x/y",
            "/tmp/plain",
            "file:///tmp/%zz",
            "file:///tmp/%2",
            "file://server/share",
        ] {
            assert!(directory_from_uri(uri).unwrap_err().contains(uri), "{uri}");
        }
    }
}
