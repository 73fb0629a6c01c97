//! `fmuResourceLocation` is a URI (FMI 2.0 §2.1.5): `file:///abs/path`,
//! `file:/abs/path`, `file:////abs/path` and `file://localhost/abs/path`
//! all occur in the wild, with or without a trailing slash, percent-encoded.

use std::path::PathBuf;

/// Converts a `file:` URI into a local path. Other schemes are refused.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("fmuResourceLocation '{uri}' is not a file: URI"))?;
    let rest = match rest.strip_prefix("//") {
        // file://host/path: only an empty host or localhost is local.
        Some(after) if !after.starts_with('/') => {
            let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
            if host != "localhost" {
                return Err(format!(
                    "fmuResourceLocation '{uri}' names host '{host}'; only local files are supported"
                ));
            }
            path
        }
        Some(after) => after,
        None => rest,
    };
    // Collapse the leading slashes of file:////path to one.
    let trimmed = rest.trim_start_matches('/');
    if trimmed.len() == rest.len() {
        return Err(format!("fmuResourceLocation '{uri}' has no absolute path"));
    }
    let decoded = percent_decode(&format!("/{trimmed}"))
        .ok_or_else(|| format!("fmuResourceLocation '{uri}' has a bad percent-encoding"))?;
    if cfg!(windows) {
        // Backslashes: LoadLibrary (plugins) wants them in Windows paths.
        return Ok(PathBuf::from(
            without_drive_slash(&decoded).replace('/', "\\"),
        ));
    }
    Ok(PathBuf::from(decoded))
}

/// `/C:/dir` → `C:/dir`: on Windows a file URI's path starts with the drive
/// letter after a slash (`file:///C:/dir`, RFC 8089 appendix E.2).
fn without_drive_slash(path: &str) -> &str {
    let b = path.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        &path[1..]
    } else {
        path
    }
}

fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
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
    fn all_common_spellings_give_the_same_path() {
        for uri in [
            "file:///tmp/my%20fmu/resources",
            "file:/tmp/my%20fmu/resources",
            "file:////tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
            "file:///tmp/my%20fmu/resources/",
        ] {
            let p = file_uri_to_path(uri).unwrap();
            assert_eq!(
                p.components().collect::<Vec<_>>(),
                PathBuf::from("/tmp/my fmu/resources")
                    .components()
                    .collect::<Vec<_>>(),
                "{uri}"
            );
        }
    }

    #[test]
    fn windows_drive_letters_lose_the_leading_slash() {
        assert_eq!(without_drive_slash("/Z:/tmp/fmu"), "Z:/tmp/fmu");
        assert_eq!(without_drive_slash("/c:"), "c:");
        assert_eq!(without_drive_slash("/tmp/fmu"), "/tmp/fmu");
        assert_eq!(without_drive_slash("/1:/x"), "/1:/x");
    }

    #[test]
    fn foreign_schemes_hosts_and_bad_escapes_are_refused() {
        assert!(file_uri_to_path("http://example.org/x").is_err());
        assert!(file_uri_to_path("file://otherhost/x").is_err());
        assert!(file_uri_to_path("file:///tmp/%zz").is_err());
        assert!(file_uri_to_path("file:relative/path").is_err());
    }
}
