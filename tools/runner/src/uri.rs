//! `file:` URIs for `fmuResourceLocation` (RFC 3986 percent-encoding).

use std::path::Path;

/// Percent-encodes a path for use in a `file:` URI: unreserved characters
/// (`A-Z a-z 0-9 - . _ ~`) and `/` stay, every other byte becomes `%XX`.
pub fn percent_encode_path(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    for &b in path.as_bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/') {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The `file:///...` URI of an absolute directory, with a trailing slash.
///
/// Relative paths are made absolute against the current directory first.
pub fn directory_uri(dir: &Path) -> String {
    let abs = if dir.is_absolute() {
        dir.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|c| c.join(dir))
            .unwrap_or_else(|_| dir.to_path_buf())
    };
    let text = abs.to_string_lossy().replace('\\', "/");
    let mut encoded = percent_encode_path(&text);
    if !encoded.starts_with('/') {
        encoded.insert(0, '/');
    }
    if !encoded.ends_with('/') {
        encoded.push('/');
    }
    format!("file://{encoded}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_path_keeps_slashes_and_gets_trailing_slash() {
        assert_eq!(
            directory_uri(Path::new("/tmp/a/resources")),
            "file:///tmp/a/resources/"
        );
        assert_eq!(directory_uri(Path::new("/tmp/a/")), "file:///tmp/a/");
    }

    #[test]
    fn special_characters_are_percent_encoded() {
        assert_eq!(
            directory_uri(Path::new("/tmp/my dir/100%/ä#?")),
            "file:///tmp/my%20dir/100%25/%C3%A4%23%3F/"
        );
        assert_eq!(percent_encode_path("a-b_c.d~e"), "a-b_c.d~e");
    }

    #[test]
    fn relative_path_becomes_absolute() {
        let uri = directory_uri(Path::new("rel"));
        assert!(uri.starts_with("file:///"), "{uri}");
        assert!(uri.ends_with("/rel/"), "{uri}");
    }
}
