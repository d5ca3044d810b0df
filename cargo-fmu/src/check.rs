//! `cargo fmu check FILE.fmu`: an archive against the exporter's own rules.

use crate::package::{self_description, PLATFORM};
use model_description as md;
use std::io::Read;
use std::path::Path;

/// Every problem of the archive at `path`, or what it holds.
fn check(path: &Path) -> Result<String, Vec<String>> {
    let mut problems = vec![];
    let file = std::fs::File::open(path).map_err(|e| vec![format!("cannot open it: {e}")])?;
    let mut zip =
        zip::ZipArchive::new(file).map_err(|e| vec![format!("not a zip archive: {e}")])?;
    let names: Vec<String> = zip.file_names().map(str::to_string).collect();
    for n in &names {
        if n.contains('\\') || n.starts_with('/') || n.starts_with('.') || n.contains("../") {
            problems.push(format!(
                "entry '{n}': names use '/', and start with no '/' or '.'"
            ));
        }
    }
    let mut read = |name: &str| -> Option<Vec<u8>> {
        let mut e = zip.by_name(name).ok()?;
        let mut bytes = vec![];
        e.read_to_end(&mut bytes).ok()?;
        Some(bytes)
    };
    let Some(xml) = read("modelDescription.xml") else {
        problems.push("no modelDescription.xml at the root".into());
        return Err(problems);
    };
    let xml =
        String::from_utf8(xml).map_err(|_| vec!["modelDescription.xml is not UTF-8".into()])?;
    let d = match md::from_xml(&xml) {
        Ok(d) => d,
        Err(e) => {
            problems.push(format!("modelDescription.xml does not parse: {e}"));
            return Err(problems);
        }
    };
    if let Err(v) = md::validate(&d) {
        problems.push(format!(
            "modelDescription.xml breaks the FMI 2.0 rules: {v}"
        ));
    }
    if read("documentation/index.html").is_none() {
        problems.push("no documentation/index.html".into());
    }
    let identifier = d
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .or_else(|| {
            d.model_exchange
                .as_ref()
                .map(|m| m.model_identifier.clone())
        })
        .unwrap_or_default();
    let mut platforms = vec![];
    for n in names.iter().filter_map(|n| n.strip_prefix("binaries/")) {
        let Some((platform, file)) = n.split_once('/') else {
            continue;
        };
        if file.is_empty() {
            continue;
        }
        let stem = file.rsplit_once('.').map_or(file, |(s, _)| s);
        if stem != identifier {
            problems.push(format!(
                "binaries/{n}: the binary must be named after the model identifier '{identifier}'"
            ));
        }
        platforms.push(platform.to_string());
    }
    // The binary of this machine's platform must describe itself as the archive does.
    let binary = format!("binaries/{PLATFORM}/{identifier}.so");
    match read(&binary) {
        None => problems.push(format!("no {binary}")),
        Some(bytes) => {
            let tmp = std::env::temp_dir().join(format!(
                "cargo-fmu-check-{}-{identifier}.so",
                std::process::id()
            ));
            let described = std::fs::write(&tmp, bytes)
                .map_err(|e| format!("{}: {e}", tmp.display()))
                .and_then(|()| self_description(&tmp));
            let _ = std::fs::remove_file(&tmp);
            match described {
                Ok(own) if own.description.guid == d.guid => {}
                Ok(own) => problems.push(format!(
                    "{binary} describes itself with GUID {}, the archive says {}",
                    own.description.guid, d.guid
                )),
                Err(e) => problems.push(format!("{binary}: {e}")),
            }
        }
    }
    if problems.is_empty() {
        Ok(format!(
            "{} (GUID {}), {} variables, platforms: {}",
            d.model_name,
            d.guid,
            d.model_variables.variables.len(),
            platforms.join(", ")
        ))
    } else {
        Err(problems)
    }
}

pub fn run(files: &[String]) -> Result<(), String> {
    if files.is_empty() {
        return Err("cargo fmu check needs the .fmu files to check".into());
    }
    let mut failed = 0;
    for f in files {
        match check(Path::new(f)) {
            Ok(what) => println!("ok: {f}: {what}"),
            Err(problems) => {
                failed += 1;
                println!("FAILED: {f}");
                for p in problems {
                    println!("  {p}");
                }
            }
        }
    }
    if failed == 0 {
        Ok(())
    } else {
        Err(format!(
            "{failed} of {} archives failed the check",
            files.len()
        ))
    }
}
