//! `cargo fmu check FILE.fmu`: an archive (FMI 2.0 or FMI 3.0) against the exporter's own rules.

use crate::package::{self_description, PLATFORM};
use crate::platforms::{check_binary, folder_platforms, read_binary, HOST};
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
    // FMI 3.0 archives (cargo fmu build writes them to fmi3/) are told by their fmiVersion.
    let fmi3 = xml.contains("fmiVersion=\"3.0\"");
    // The model identifier (Co-Simulation's, else Model Exchange's), name, GUID or token, number of
    // variables, and broken rules, whichever the standard.
    let id = |cs: Option<&String>, me: Option<&String>| cs.or(me).cloned();
    let parsed = if fmi3 {
        md::fmi3::from_xml3(&xml).map(|d| {
            let cs = d.co_simulation.as_ref().map(|c| &c.model_identifier);
            let me = d.model_exchange.as_ref().map(|m| &m.model_identifier);
            let summary = (
                d.model_name.clone(),
                d.instantiation_token.clone(),
                d.model_variables.variables.len(),
            );
            (id(cs, me), summary, md::fmi3::check3(&d))
        })
    } else {
        md::from_xml(&xml).map(|d| {
            let cs = d.co_simulation.as_ref().map(|c| &c.model_identifier);
            let me = d.model_exchange.as_ref().map(|m| &m.model_identifier);
            let summary = (
                d.model_name.clone(),
                d.guid.clone(),
                d.model_variables.variables.len(),
            );
            let broken = md::validate(&d).err().map(|v| vec![v.to_string()]);
            (id(cs, me), summary, broken.unwrap_or_default())
        })
    };
    let (identifier, (model_name, token, variables), broken) = match parsed {
        Ok(p) => p,
        Err(e) => {
            problems.push(format!("modelDescription.xml does not parse: {e}"));
            return Err(problems);
        }
    };
    let standard = if fmi3 { "FMI 3.0" } else { "FMI 2.0" };
    for b in broken {
        problems.push(format!(
            "modelDescription.xml breaks the {standard} rules: {b}"
        ));
    }
    if read("documentation/index.html").is_none() {
        problems.push("no documentation/index.html".into());
    }
    let identifier = identifier.unwrap_or_default();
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
        platforms.push((platform.to_string(), n.to_string()));
    }
    // The binary of this machine's platform must describe itself as the archive does.
    let platform = if fmi3 { HOST.name } else { PLATFORM };
    let binary = format!("binaries/{platform}/{identifier}.so");
    // Every platform folder's binary against what the folder promises, the Linux binary's
    // exports the measure of the others'.
    let expected = read(&binary).and_then(|b| read_binary(&b).ok());
    for (folder, entry) in &platforms {
        // A folder of no platform here is the other checks' to judge.
        let Some(holds) = folder_platforms(folder, fmi3).first().copied() else {
            continue;
        };
        let extension = holds.extension;
        if !entry.ends_with(&format!(".{extension}")) {
            problems.push(format!(
                "binaries/{entry}: a binary in {folder} is a .{extension}"
            ));
        }
        if let Some(bytes) = read(&format!("binaries/{entry}")) {
            problems.extend(check_binary(folder, &bytes, expected.as_ref()));
            problems.extend(stamp_problems(folder, &bytes, &token, fmi3));
        }
    }
    let platforms: Vec<String> = platforms.into_iter().map(|p| p.0).collect();
    let what = if fmi3 { "instantiation token" } else { "GUID" };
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
                Ok(own) => {
                    let own_token = if fmi3 {
                        own.description3.instantiation_token
                    } else {
                        own.description.guid
                    };
                    if own_token != token {
                        problems.push(format!(
                            "{binary} describes itself with {what} {own_token}, the archive says {token}"
                        ));
                    }
                }
                Err(e) => problems.push(format!("{binary}: {e}")),
            }
        }
    }
    if problems.is_empty() {
        Ok(format!(
            "{standard} {model_name} ({what} {token}), {variables} variables, platforms: {}",
            platforms.join(", ")
        ))
    } else {
        Err(problems)
    }
}

/// How the identity stamp of a binary (each slice of a universal one) differs from the archive's
/// GUID or token (`token`), every page its code signature does not match, and a PE checksum that
/// is not that of its bytes.
fn stamp_problems(folder: &str, bytes: &[u8], token: &str, fmi3: bool) -> Vec<String> {
    let what = if fmi3 { "instantiation token" } else { "GUID" };
    let stamps = match crate::stamp::read(bytes) {
        Ok(s) => s,
        Err(e) => return vec![format!("binaries/{folder}: {e}")],
    };
    let mut problems = vec![];
    for (i, s) in stamps.iter().enumerate() {
        let slice = if stamps.len() > 1 {
            format!(" (slice {i})")
        } else {
            String::new()
        };
        match s {
            None => problems.push(format!(
                "binaries/{folder}{slice}: its identity stamp is not written (not packaged by \
                 cargo fmu?)"
            )),
            Some(pair) => {
                let stamped = if fmi3 { &pair.1 } else { &pair.0 };
                if stamped != token {
                    problems.push(format!(
                        "binaries/{folder}{slice}: its identity stamp says {what} {stamped}, the \
                         archive {token}"
                    ));
                }
            }
        }
    }
    for (i, slice) in crate::stamp::slice_bytes(bytes)
        .unwrap_or_default()
        .into_iter()
        .enumerate()
    {
        let consistency = [
            crate::stamp::signature_problems(slice),
            crate::stamp::pe_checksum_problems(slice),
        ];
        for p in consistency.into_iter().flatten() {
            problems.push(format!("binaries/{folder} (slice {i}): {p}"));
        }
    }
    problems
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
