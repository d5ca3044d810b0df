//! The packager: finds the FMU crates of a workspace (those with `[package.metadata.fmu]`), builds
//! them, asks each built binary for its modelDescription and documentation, and writes the `.fmu`
//! archive. Archives are byte-identical across builds of the same sources: entries in a fixed order,
//! fixed timestamps and permissions.

use crate::platforms::{fmi2_folders, Binaries, Platform, HOST};
use model_description as md;
use std::ffi::{c_char, CStr};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A packaging failure, in words.
pub type PackageResult<T> = Result<T, String>;

/// An FMU crate of the workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuCrate {
    /// Cargo package name.
    pub package: String,
    /// Name of its cdylib target (the built file is `lib<name>.so`).
    pub lib_name: String,
    /// The FMU's model identifier (metadata `model-identifier`).
    pub model_identifier: String,
    /// Folder copied to `resources/` (metadata `resources`, relative to the crate).
    pub resources: Option<PathBuf>,
    /// The crate's folder.
    pub dir: PathBuf,
    /// Its license (the package's `license`).
    pub license: Option<String>,
    /// The pictures of its documentation page (metadata `pictures`, pictures.rs).
    pub pictures: crate::pictures::Pictures,
    /// Its FMI Cross-Check scenario (metadata `cross-check`, read by cross_check.rs).
    pub cross_check: Option<serde_json::Value>,
}

/// The FMI 2.0 platform folder of this machine (x86_64 Linux), whose binary the packager loads.
pub const PLATFORM: &str = "linux64";

/// The Rust target of the Windows binaries.
pub const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";
/// The cross linker for it (Debian: gcc-mingw-w64-x86-64).
pub const WINDOWS_LINKER: &str = "x86_64-w64-mingw32-gcc";

/// Whether the Windows binaries can be built here: `Err` says exactly what is missing and how to
/// install it.
pub fn windows_toolchain() -> PackageResult<()> {
    let mut missing = vec![];
    if !crate::platforms::rust_target_installed(WINDOWS_TARGET)? {
        missing.push(format!(
            "the Rust target {WINDOWS_TARGET} is not installed (rustup target add {WINDOWS_TARGET})"
        ));
    }
    let linker = Command::new(WINDOWS_LINKER).arg("--version").output();
    if !linker.is_ok_and(|o| o.status.success()) {
        missing.push(format!(
            "the cross linker {WINDOWS_LINKER} is missing (Debian/Ubuntu: apt-get install gcc-mingw-w64-x86-64)"
        ));
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(missing.join("; "))
    }
}

/// The FMU crates listed by `cargo metadata`, where their binaries are built, and the systems the
/// workspace lists (`[workspace.metadata.fmu] systems`).
pub fn discover(cargo: &str) -> PackageResult<(Vec<FmuCrate>, Binaries, Vec<PathBuf>)> {
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .output()
        .map_err(|e| format!("cannot run `{cargo} metadata`: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`cargo metadata` failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("cannot read `cargo metadata` output: {e}"))?;
    let target = meta["target_directory"]
        .as_str()
        .ok_or("cargo metadata has no target_directory")?;
    let mut crates = vec![];
    for p in meta["packages"].as_array().into_iter().flatten() {
        let Some(fmu) = p["metadata"].get("fmu") else {
            continue;
        };
        let package = p["name"].as_str().unwrap_or_default().to_string();
        let model_identifier = fmu["model-identifier"]
            .as_str()
            .ok_or_else(|| format!("package {package}: metadata.fmu.model-identifier is missing"))?
            .to_string();
        let lib_name = p["targets"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|t| {
                t["kind"]
                    .as_array()
                    .is_some_and(|k| k.iter().any(|k| k == "cdylib"))
            })
            .and_then(|t| t["name"].as_str())
            .ok_or_else(|| format!("package {package} has no cdylib target"))?
            .replace('-', "_");
        let dir = Path::new(p["manifest_path"].as_str().unwrap_or_default())
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let resources = fmu["resources"].as_str().map(|r| dir.join(r));
        let pictures = crate::pictures::Pictures::from_metadata(&package, fmu)?;
        crates.push(FmuCrate {
            package,
            lib_name,
            model_identifier,
            resources,
            dir,
            license: p["license"].as_str().map(String::from),
            cross_check: fmu.get("cross-check").cloned(),
            pictures,
        });
    }
    crates.sort_by(|a, b| a.model_identifier.cmp(&b.model_identifier));
    // Standing in one FMU crate of a larger workspace: that crate only.
    let here = std::env::current_dir().map_err(|e| e.to_string())?;
    let root = meta["workspace_root"].as_str().map(PathBuf::from);
    let mut one_crate = false;
    if let Some(i) = crates.iter().position(|c| c.dir == here) {
        if root.as_deref() != Some(here.as_path()) {
            crates = vec![crates.swap_remove(i)];
            one_crate = true;
        }
    }
    // The systems are the workspace's: standing in one FMU crate, there are none to write.
    let systems = if one_crate {
        vec![]
    } else {
        crate::ssp::listed(&meta)?
    };
    let manifest = root
        .ok_or("cargo metadata has no workspace_root")?
        .join("Cargo.toml");
    let binaries = Binaries::of_workspace(&manifest, PathBuf::from(target))?;
    Ok((crates, binaries, systems))
}

/// Builds the crates' libraries with the FMUs' profile, for this machine or (`target`) another.
pub fn build(
    cargo: &str,
    crates: &[FmuCrate],
    binaries: &Binaries,
    target: Option<&str>,
) -> PackageResult<()> {
    let mut cmd = Command::new(cargo);
    cmd.args(["build", "--profile", &binaries.profile, "--lib"]);
    if let Some(t) = target {
        cmd.args(["--target", t]);
    }
    // This machine's binaries are linked in the order of their first run (link_order.rs); a
    // cross build links its build scripts and proc macros through the same wrapper, so that cargo
    // finds them built with the linker of the last build and builds nothing again.
    cmd.envs(crate::link_order::wrapper_env(&binaries.target_dir)?);
    if target.is_none() {
        // The profile runs each model with its resources, as a host does.
        let resources: serde_json::Map<String, serde_json::Value> = crates
            .iter()
            .filter_map(|c| Some((c.lib_name.clone(), c.resources.as_ref()?.to_str()?.into())))
            .collect();
        cmd.env(
            crate::link_order::RESOURCES_ENV,
            serde_json::Value::Object(resources).to_string(),
        );
    }
    if target == Some(WINDOWS_TARGET) {
        // For crates anywhere: Debian's cross linker, and no timestamp in the PE header, so that
        // two builds agree. Only here: cargo joins these flags to any a config file gives, and
        // flags that differ between two crates' builds compile every dependency twice.
        cmd.env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", WINDOWS_LINKER)
            .env(
                "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS",
                "-C link-arg=-Wl,--no-insert-timestamp",
            );
    }
    run_build(cmd, crates)
}

/// Runs a build command for the crates' packages.
pub fn run_build(mut cmd: Command, crates: &[FmuCrate]) -> PackageResult<()> {
    for c in crates {
        cmd.args(["-p", &c.package]);
    }
    let program = cmd.get_program().to_string_lossy().into_owned();
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run `{program}`: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`{program}` failed ({status})"))
    }
}

/// Reads a `fmu_export_*` text from a built binary.
fn read_text(lib: &libloading::Library, symbol: &[u8]) -> PackageResult<String> {
    let name = String::from_utf8_lossy(symbol);
    // SAFETY: the symbol is exported by `export_fmu!` with exactly this signature: no arguments,
    // returning a pointer to a NUL-terminated string that lives as long as the library.
    let text = unsafe {
        let f: libloading::Symbol<unsafe extern "C" fn() -> *const c_char> =
            lib.get(symbol).map_err(|e| {
                format!("the binary lacks {name}: {e} (was it built with export_fmu!?)")
            })?;
        let p = f();
        if p.is_null() {
            return Err(format!("{name} returned NULL"));
        }
        CStr::from_ptr(p).to_string_lossy().into_owned()
    };
    match text.strip_prefix("error: ") {
        Some(e) => Err(e.to_string()),
        None => Ok(text),
    }
}

/// What the binary says about itself.
pub struct SelfDescription {
    /// The parsed description.
    pub description: md::ModelDescription,
    /// documentation/index.html.
    pub html: String,
    /// The FMI 3.0 description.
    pub description3: md::fmi3::ModelDescription3,
}

/// Loads the built binary and reads its description, checking it against every FMI 2.0 rule.
pub fn self_description(binary: &Path) -> PackageResult<SelfDescription> {
    // SAFETY: loading runs the library's initializers; a Rust cdylib built by `export_fmu!` has none
    // beyond the standard library's.
    let lib = unsafe { libloading::Library::new(binary) }
        .map_err(|e| format!("cannot load {}: {e}", binary.display()))?;
    let xml = read_text(&lib, b"fmu_export_model_description")
        .map_err(|e| format!("{}: modelDescription refused: {e}", binary.display()))?;
    let html = read_text(&lib, b"fmu_export_documentation")?;
    let description = md::from_xml(&xml).map_err(|e| e.to_string())?;
    md::validate(&description).map_err(|e| e.to_string())?;
    let xml3 = read_text(&lib, b"fmu_export_model_description3").map_err(|e| {
        format!(
            "{}: FMI 3.0 modelDescription refused: {e}",
            binary.display()
        )
    })?;
    let description3 = md::fmi3::from_xml3(&xml3).map_err(|e| format!("FMI 3.0: {e}"))?;
    let problems = md::fmi3::check3(&description3);
    if !problems.is_empty() {
        return Err(format!("FMI 3.0 modelDescription: {}", problems.join("; ")));
    }
    Ok(SelfDescription {
        description,
        html,
        description3,
    })
}

/// Files below `dir`, as (path inside `prefix`, contents), sorted by name.
pub fn folder_entries(dir: &Path, prefix: &str) -> PackageResult<Vec<(String, Vec<u8>, u32)>> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))?;
        for entry in entries {
            let path = entry.map_err(|e| e.to_string())?.path();
            let meta = std::fs::symlink_metadata(&path).map_err(|e| e.to_string())?;
            if meta.file_type().is_symlink() {
                return Err(format!(
                    "{}: links are not allowed in an FMU",
                    path.display()
                ));
            }
            if meta.is_dir() {
                stack.push(path);
            } else {
                let rel = path
                    .strip_prefix(dir)
                    .map_err(|e| e.to_string())?
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                out.push((format!("{prefix}/{rel}"), bytes, 0o644));
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

/// Writes a zip archive of `entries` (name, bytes, unix permissions) with fixed timestamps, in the
/// given order: the same entries give the same bytes.
pub fn write_archive(path: &Path, entries: &[(String, Vec<u8>, u32)]) -> PackageResult<()> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, bytes, mode) in entries {
        if name.starts_with('/') || name.starts_with('.') || name.contains('\\') {
            return Err(format!("archive entry name '{name}' is not allowed"));
        }
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(*mode);
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// One packaged FMU.
pub struct Packaged {
    /// Where it was written.
    pub path: PathBuf,
    /// Its description.
    pub description: md::ModelDescription,
    /// Archive size, bytes.
    pub size: u64,
    /// The FMI 2.0 platforms it carries binaries for.
    pub platforms: Vec<String>,
    /// The FMI 3.0 archive's.
    pub platforms3: Vec<String>,
    /// The FMI 3.0 archive of the same binaries.
    pub path3: PathBuf,
}

/// Packages one built crate into `out_dir/<modelIdentifier>.fmu` (FMI 2.0) and
/// `out_dir/fmi3/<modelIdentifier>.fmu`, with the binaries of the `built` platforms. The platforms
/// each carries are added to the model's description and to its documentation; the binaries'
/// GUID is kept, and written into each binary's identity stamp with the FMI 3.0 token.
pub fn package(
    c: &FmuCrate,
    binaries: &Binaries,
    out_dir: &Path,
    built: &[&Platform],
) -> PackageResult<Packaged> {
    let binary = HOST.built(binaries, &c.lib_name);
    let described = self_description(&binary)?;
    let cs = described
        .description
        .co_simulation
        .as_ref()
        .ok_or("the description has no CoSimulation element")?;
    if cs.model_identifier != c.model_identifier {
        return Err(format!(
            "package {} declares model-identifier {} but the binary says {}",
            c.package, c.model_identifier, cs.model_identifier
        ));
    }
    let read = |path: &Path| std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()));
    // Each binary gets the GUID and token of the descriptions the archives carry, so that its
    // instantiate compares texts instead of describing the model again (fmu_export::stamp).
    let (guid, token) = (
        &described.description.guid,
        &described.description3.instantiation_token,
    );
    let stamped = |folder: &str, mut bytes: Vec<u8>| {
        crate::stamp::write(&mut bytes, guid, token)
            .map(|()| bytes)
            .map_err(|e| format!("binaries/{folder}: {e}"))
    };
    // (platform folder, file extension, bytes) of each binary, each standard's folders.
    let mut binaries2 = vec![];
    for f in fmi2_folders(built, binaries, &c.lib_name) {
        binaries2.push((
            f.name.to_string(),
            f.extension,
            stamped(f.name, f.binary()?)?,
        ));
    }
    let mut binaries3 = vec![];
    for p in built {
        let path = p.built(binaries, &c.lib_name);
        binaries3.push((
            p.name.to_string(),
            p.extension,
            stamped(p.name, read(&path)?)?,
        ));
    }
    let platforms: Vec<String> = binaries2.iter().map(|b| b.0.clone()).collect();
    let platforms3: Vec<String> = binaries3.iter().map(|b| b.0.clone()).collect();
    let id = &c.model_identifier;
    let resources = match &c.resources {
        Some(dir) => folder_entries(dir, "resources")?,
        None => vec![],
    };
    // The same binaries, documentation and resources in both archives; the description and the
    // platform folders are each standard's.
    let entries = |xml: String,
                   html: String,
                   binaries: &[(String, &str, Vec<u8>)],
                   pictures: &[(String, Vec<u8>, u32)]| {
        let mut entries = vec![("modelDescription.xml".to_string(), xml.into_bytes(), 0o644)];
        entries.extend(binaries.iter().map(|(platform, ext, bytes)| {
            (
                format!("binaries/{platform}/{id}.{ext}"),
                bytes.clone(),
                0o755,
            )
        }));
        entries.push((
            "documentation/index.html".to_string(),
            html.into_bytes(),
            0o644,
        ));
        entries.extend(pictures.iter().cloned());
        entries.extend(resources.iter().cloned());
        entries
    };
    let mut description3 = described.description3.clone();
    let html3 = with_platforms_html(&described.html, &platforms3, id)?;
    name_binaries(&mut description3.description, &platforms3);
    let xml3 = md::fmi3::to_xml3(&description3).map_err(|e| format!("FMI 3.0: {e}"))?;
    let (description, xml, html) = with_platforms(described, &platforms)?;
    std::fs::create_dir_all(out_dir.join("fmi3"))
        .map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let path = out_dir.join(format!("{id}.fmu"));
    let path3 = out_dir.join("fmi3").join(format!("{id}.fmu"));
    let write = |pictures: &[crate::pictures::Picture]| -> PackageResult<()> {
        let section = crate::pictures::html(pictures);
        let marker = fmu_export::docs::PICTURES_MARKER;
        let files: Vec<(String, Vec<u8>, u32)> = pictures
            .iter()
            .flat_map(|p| {
                [
                    (
                        format!("documentation/{}.svg", p.name),
                        p.svg.clone().into_bytes(),
                        0o644,
                    ),
                    (
                        format!("documentation/{}.csv", p.name),
                        p.csv.clone().into_bytes(),
                        0o644,
                    ),
                ]
            })
            .collect();
        for (archive, xml, html, binaries) in [
            (&path, &xml, &html, &binaries2),
            (&path3, &xml3, &html3, &binaries3),
        ] {
            let html = html.replacen(marker, &section, 1);
            write_archive(archive, &entries(xml.clone(), html, binaries, &files))?;
        }
        Ok(())
    };
    write(&[])?;
    // The pictures are drawn by the FMU just packaged; the archives are written again with them.
    let folder = out_dir.join(format!("{id}.pictures"));
    if !c.pictures.any() && folder.is_dir() {
        // Those of an earlier build that asked for pictures: no longer the FMU's.
        std::fs::remove_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    }
    if c.pictures.any() {
        let fmu = fmu_host::Fmu::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let pictures = c
            .pictures
            .draw(&fmu)
            .map_err(|e| format!("package {}: metadata.fmu.pictures.{e}", c.package))?;
        drop(fmu);
        std::fs::create_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        for p in &pictures {
            for (ext, text) in [("svg", &p.svg), ("csv", &p.csv)] {
                let file = folder.join(format!("{}.{ext}", p.name));
                std::fs::write(&file, text).map_err(|e| format!("{}: {e}", file.display()))?;
            }
        }
        write(&pictures)?;
    }
    let table = fmu_export::docs::variable_table_markdown(&description);
    let md_path = out_dir.join(format!("{}.variables.md", c.model_identifier));
    std::fs::write(&md_path, table).map_err(|e| format!("{}: {e}", md_path.display()))?;
    let size = std::fs::metadata(&path).map_err(|e| e.to_string())?.len();
    Ok(Packaged {
        path,
        description,
        size,
        platforms,
        platforms3,
        path3,
    })
}

/// The binary's description and documentation, saying which platforms the archive carries.
fn with_platforms(
    described: SelfDescription,
    platforms: &[String],
) -> PackageResult<(md::ModelDescription, String, String)> {
    let mut d = described.description;
    name_binaries(&mut d.description, platforms);
    let xml = md::to_xml(&d).map_err(|e| format!("modelDescription.xml: {e}"))?;
    let id = d
        .co_simulation
        .as_ref()
        .map_or("", |cs| cs.model_identifier.as_str());
    let html = with_platforms_html(&described.html, platforms, id)?;
    Ok((d, xml, html))
}

/// Adds the platforms an archive carries to its model description's `description` attribute.
fn name_binaries(description: &mut Option<String>, platforms: &[String]) {
    let text = description.take().unwrap_or_default();
    *description = Some(format!("{text} (binaries: {})", platforms.join(", ")));
}

/// The binary's documentation page, saying which platforms the archive carries.
fn with_platforms_html(page: &str, platforms: &[String], id: &str) -> PackageResult<String> {
    let list = platforms.join(", ");
    let macs: Vec<&str> = platforms
        .iter()
        .map(String::as_str)
        .filter(|p| p.ends_with("darwin") || *p == "darwin64")
        .collect();
    let untested = if macs.is_empty() {
        String::new()
    } else {
        format!(
            " The macOS binaries ({}) are cross-linked on Linux and checked there (architecture, \
             exported functions, libraries, minimum macOS {}, the arm64 code signature) but were \
             not run on a Mac.",
            macs.join(", "),
            crate::platforms::MACOS_MINIMUM
        )
    };
    let note = format!(
        "<h2 id=\"platforms\">Platforms</h2>\n<p>This FMU carries binaries for {list} \
         (binaries/&lt;platform&gt;/{id}), built from the same sources with the same exported \
         functions.{untested}</p>\n"
    );
    let marker = fmu_export::docs::PLATFORMS_MARKER;
    let (Some(intro), Some(end)) = (page.find(marker), page.rfind("</body>")) else {
        return Err(format!(
            "the binary's documentation page has no {marker} or no </body>: built by another \
             fmu-export?"
        ));
    };
    Ok(format!(
        "{} Platforms: <a href=\"#platforms\">{list}</a>.{}{note}{}",
        &page[..intro],
        &page[intro + marker.len()..end],
        &page[end..]
    ))
}

/// A one-screen summary of a packaged FMU.
pub fn summary(p: &Packaged) -> String {
    use md::Causality::*;
    let d = &p.description;
    let vars = &d.model_variables.variables;
    let count = |c: md::Causality| vars.iter().filter(|v| v.causality() == c).count();
    let names = |c: md::Causality| {
        vars.iter()
            .filter(|v| v.causality() == c)
            .map(|v| v.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let cs = d.co_simulation.clone().unwrap_or_default();
    let mut s = format!(
        "{} (FMI 3.0: {})\n  model {} (GUID {}), {} bytes, platforms: {} (FMI 3.0: {})\n",
        p.path.display(),
        p.path3.display(),
        d.model_name,
        d.guid,
        p.size,
        p.platforms.join(", "),
        p.platforms3.join(", ")
    );
    s += &format!("  {} variables:\n", vars.len());
    for (label, c) in [
        ("parameters", Parameter),
        ("calculated", CalculatedParameter),
        ("inputs", Input),
        ("outputs", Output),
    ] {
        s += &format!("    {label:<10} {:>2}: {}\n", count(c), names(c));
    }
    s += &format!(
        "  Co-Simulation: variable step {}, FMU state get/set {}, serialize {}, interpolate inputs {}, output derivatives {}, directional derivatives {}\n",
        cs.can_handle_variable_communication_step_size,
        cs.can_get_and_set_fmu_state,
        cs.can_serialize_fmu_state,
        cs.can_interpolate_inputs,
        cs.max_output_derivative_order,
        cs.provides_directional_derivative
    );
    if let Some(me) = &d.model_exchange {
        let states: Vec<&str> = vars
            .iter()
            .filter_map(|v| match &v.kind {
                md::VariableKind::Real(md::RealAttributes {
                    derivative: Some(i),
                    ..
                }) => vars.get(*i as usize - 1).map(|s| s.name.as_str()),
                _ => None,
            })
            .collect();
        s += &format!(
            "  Model Exchange: {} states ({}), {} event indicators, directional derivatives {}\n",
            states.len(),
            states.join(", "),
            d.number_of_event_indicators.unwrap_or(0),
            me.provides_directional_derivative
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn archives_are_reproducible_and_names_checked() {
        let dir = tempfile::tempdir().unwrap();
        let entries = vec![
            ("modelDescription.xml".to_string(), b"<x/>".to_vec(), 0o644),
            ("binaries/linux64/M.so".to_string(), vec![0u8; 1000], 0o755),
        ];
        let (a, b) = (dir.path().join("a.fmu"), dir.path().join("b.fmu"));
        write_archive(&a, &entries).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100));
        write_archive(&b, &entries).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        for bad in ["/abs", "./rel", "a\\b"] {
            let e = write_archive(&a, &[(bad.to_string(), vec![], 0o644)]).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn resource_folders_are_listed_in_order_with_forward_slashes() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("sub")).unwrap();
        std::fs::write(dir.path().join("b.csv"), "b").unwrap();
        std::fs::write(dir.path().join("a.csv"), "a").unwrap();
        std::fs::write(dir.path().join("sub/c.txt"), "c").unwrap();
        let names: Vec<String> = folder_entries(dir.path(), "resources")
            .unwrap()
            .into_iter()
            .map(|e| e.0)
            .collect();
        assert_eq!(
            names,
            ["resources/a.csv", "resources/b.csv", "resources/sub/c.txt"]
        );
    }
}
