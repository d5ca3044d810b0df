//! The unpacked archive: a temporary folder removed when the FMU is dropped, and where in it the
//! platform's binary lives.

use crate::Error;
use std::path::{Path, PathBuf};

/// An FMU unpacked into a temporary folder.
pub(crate) struct Unpacked {
    dir: tempfile::TempDir,
}

impl Unpacked {
    /// Unzips `path`; entries that would land outside the folder are refused by the zip crate.
    pub(crate) fn open(path: &Path) -> Result<Unpacked, Error> {
        let archive = |reason: String| Error::Archive {
            path: path.to_path_buf(),
            reason,
        };
        let file = std::fs::File::open(path).map_err(|e| archive(e.to_string()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| archive(e.to_string()))?;
        let dir = tempfile::Builder::new()
            .prefix("fmu-host-")
            .tempdir()
            .map_err(|e| archive(format!("no temporary folder to unpack into: {e}")))?;
        zip.extract(dir.path())
            .map_err(|e| archive(e.to_string()))?;
        Ok(Unpacked { dir })
    }

    pub(crate) fn path(&self) -> &Path {
        self.dir.path()
    }

    /// modelDescription.xml's text.
    pub(crate) fn description(&self) -> Result<(PathBuf, String), Error> {
        let path = self.path().join("modelDescription.xml");
        let text = std::fs::read_to_string(&path).map_err(|e| Error::Description {
            path: path.clone(),
            reason: format!("cannot be read: {e}"),
        })?;
        Ok((path, text))
    }

    /// The `file:` URI of the resources folder, with every byte outside RFC 3986's unreserved
    /// set, '/' and ':' percent-encoded (a temporary folder may hold spaces).
    pub(crate) fn resource_uri(&self) -> String {
        let folder = self.path().join("resources");
        let mut uri = String::from("file://");
        #[cfg(windows)]
        uri.push('/');
        for byte in folder.to_string_lossy().replace('\\', "/").bytes() {
            if byte.is_ascii_alphanumeric() || b"-._~/:".contains(&byte) {
                uri.push(char::from(byte));
            } else {
                uri.push_str(&format!("%{byte:02X}"));
            }
        }
        uri
    }
}

/// The fmiVersion of the FMU at `path`, read from its modelDescription.xml without unpacking
/// the rest: "2.0" is for [`crate::Fmu`], "3.0" for [`crate::fmi3::Fmu`].
pub fn fmi_version_of(path: &Path) -> Result<String, Error> {
    use std::io::Read;
    let archive = |reason: String| Error::Archive {
        path: path.to_path_buf(),
        reason,
    };
    let file = std::fs::File::open(path).map_err(|e| archive(e.to_string()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| archive(e.to_string()))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| archive(format!("modelDescription.xml: {e}")))?
        .read_to_string(&mut xml)
        .map_err(|e| archive(format!("modelDescription.xml: {e}")))?;
    Ok(fmi_version(&xml))
}

/// The fmiVersion attribute of a model description, found without parsing the rest (to pick the
/// standard to parse it by); empty when there is none.
pub(crate) fn fmi_version(xml: &str) -> String {
    xml.split_once("fmiVersion")
        .and_then(|(_, rest)| rest.trim_start().strip_prefix('='))
        .and_then(|rest| {
            let rest = rest.trim_start();
            let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
            rest[1..].split(quote).next().map(str::to_string)
        })
        .unwrap_or_default()
}

/// The binaries folder and file suffix of this platform: FMI 2.0's names (`linux64`) or FMI 3.0's
/// (`x86_64-linux`).
pub(crate) fn platform(fmi3: bool) -> Result<(&'static str, &'static str), String> {
    let (arch, os) = (std::env::consts::ARCH, std::env::consts::OS);
    let folder = match (fmi3, arch, os) {
        (false, "x86_64", "linux") => "linux64",
        (false, "x86", "linux") => "linux32",
        (false, "x86_64", "windows") => "win64",
        (false, "x86", "windows") => "win32",
        (false, "x86_64", "macos") => "darwin64",
        (true, "x86_64", "linux") => "x86_64-linux",
        (true, "aarch64", "linux") => "aarch64-linux",
        (true, "x86_64", "windows") => "x86_64-windows",
        (true, "x86_64", "macos") => "x86_64-darwin",
        (true, "aarch64", "macos") => "aarch64-darwin",
        _ => {
            return Err(format!(
                "FMI {} names no binaries folder for {arch} {os}",
                if fmi3 { "3.0" } else { "2.0" }
            ))
        }
    };
    let suffix = match os {
        "windows" => "dll",
        "macos" => "dylib",
        _ => "so",
    };
    Ok((folder, suffix))
}

/// The path of the binary of `model_identifier` inside `root`.
pub(crate) fn binary_path(
    root: &Path,
    model_identifier: &str,
    fmi3: bool,
) -> Result<PathBuf, Error> {
    let (folder, suffix) = platform(fmi3).map_err(|reason| Error::Binary {
        path: root.join("binaries"),
        reason,
    })?;
    let path = root
        .join("binaries")
        .join(folder)
        .join(format!("{model_identifier}.{suffix}"));
    if path.is_file() {
        Ok(path)
    } else {
        let offered: Vec<String> = std::fs::read_dir(root.join("binaries"))
            .map(|entries| {
                entries
                    .filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        Err(Error::Binary {
            reason: format!(
                "no binary for this platform ({folder}); the FMU has binaries for {offered:?}"
            ),
            path,
        })
    }
}

/// Loads a binary.
pub(crate) fn load_library(path: &Path) -> Result<libloading::Library, Error> {
    // SAFETY: loading a library runs its initializers, which its author controls: a host that loads
    // an FMU trusts its binary as it trusts any library it links. The path is a file of the archive.
    unsafe { libloading::Library::new(path) }.map_err(|e| Error::Binary {
        path: path.to_path_buf(),
        reason: format!("would not load: {e}"),
    })
}
