//! The resource location handed to fmi2Instantiate: a `file:` URI (RFC 8089) to a local folder.

use std::path::PathBuf;

/// The local path of a `file:` URI: `file:///a/b`, `file:/a/b` and `file://localhost/a/b`, with
/// percent-escapes decoded. Anything else is refused with the reason.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location '{uri}' is not a file: URI"))?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location '{uri}' names the host '{host}'; only local files can be read"
            ));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("resource location '{uri}' has no absolute path"));
    }
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("resource location '{uri}' has a bad %-escape at {i}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out)
        .map_err(|_| format!("resource location '{uri}' does not decode to UTF-8"))?;
    Ok(PathBuf::from(if cfg!(windows) {
        without_slash_before_drive(&text)
    } else {
        &text
    }))
}

/// The resources folder a model of type `M` gets from the host's `path`: None where the folder
/// does not exist (an FMU without resources gets a location all the same) and where `M` reads
/// none, which then costs no file-system call ([`crate::FmuModel::READS_RESOURCES`]).
pub fn folder<M: crate::FmuModel>(path: PathBuf) -> Option<PathBuf> {
    (M::READS_RESOURCES && path.is_dir()).then_some(path)
}

/// `/C:/dir` is how a `file:` URI writes the Windows path `C:/dir`.
fn without_slash_before_drive(path: &str) -> &str {
    let b = path.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        &path[1..]
    } else {
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepted_forms() {
        for (uri, path) in [
            ("file:///tmp/x/resources", "/tmp/x/resources"),
            ("file:/tmp/x/resources/", "/tmp/x/resources/"),
            ("file://localhost/tmp/a%20b", "/tmp/a b"),
            ("file:///t%C3%A9st", "/tést"),
        ] {
            assert_eq!(file_uri_to_path(uri).unwrap(), PathBuf::from(path), "{uri}");
        }
    }

    #[test]
    fn windows_drive_paths_lose_the_uri_slash() {
        assert_eq!(
            without_slash_before_drive("/C:/fmu/resources"),
            "C:/fmu/resources"
        );
        assert_eq!(without_slash_before_drive("/Z:"), "Z:");
        assert_eq!(without_slash_before_drive("/tmp/C:"), "/tmp/C:");
        assert_eq!(without_slash_before_drive("/1:/x"), "/1:/x");
    }

    #[test]
    fn refused_forms_say_why() {
        for (uri, why) in [
            ("http://x/y", "not a file: URI"),
            ("/tmp/x", "not a file: URI"),
            ("file://server/share", "names the host 'server'"),
            ("file:relative/path", "no absolute path"),
            ("file:///a%2", "bad %-escape"),
            ("file:///a%zz", "bad %-escape"),
            ("file:///a%ff", "UTF-8"),
        ] {
            let e = file_uri_to_path(uri).unwrap_err();
            assert!(e.contains(why), "{uri}: {e}");
        }
    }
}
