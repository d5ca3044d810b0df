//! The archives of the small C FMUs the build script compiles (tests/c): a description from
//! tests/c and its binary, packed as an exporter would.

use std::io::Write;
use std::path::{Path, PathBuf};

/// `dir`/`id`.fmu: `description` (a file of tests/c) as modelDescription.xml and `binary` as the
/// x86_64 Linux binary of model identifier `id`.
pub fn pack(dir: &Path, description: &str, binary: &str, id: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let xml = std::fs::read(root.join("c").join(description)).expect("the description");
    let binary = std::fs::read(binary).expect("the compiled binary");
    let path = dir.join(format!("{id}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).expect("the archive"));
    for (name, bytes) in [
        ("modelDescription.xml".to_string(), &xml),
        (format!("binaries/x86_64-linux/{id}.so"), &binary),
    ] {
        let options = zip::write::SimpleFileOptions::default().unix_permissions(0o755);
        zip.start_file(name, options).expect("an entry");
        zip.write_all(bytes).expect("written");
    }
    zip.finish().expect("finished");
    path
}
