//! `cargo fmu new NAME`: a crate that exports a model written with `#[derive(FmuModel)]`.

use std::path::{Path, PathBuf};

/// Where the new crate gets fmu-export from.
#[derive(Debug, PartialEq)]
enum FmuExport {
    /// The sources in a checkout of the repository (`fmu-export = { path = ... }`).
    Path(PathBuf),
    /// The registry's release of the version this cargo fmu belongs to (`fmu-export = "0.1.0"`):
    /// cargo-fmu and fmu-export share the workspace's version.
    Registry(&'static str),
}

/// The fmu-export sources beside the cargo-fmu sources this cargo fmu was built from, when it was
/// installed from a checkout (`cargo install --path cargo-fmu`); the registry's fmu-export of the
/// same version when it was installed from the registry, whose unpacked crates have no
/// `fmu-export` directory beside them.
fn default_fmu_export(cargo_fmu_sources: &Path) -> FmuExport {
    match cargo_fmu_sources.parent().map(|p| p.join("fmu-export")) {
        Some(checkout) if checkout.join("Cargo.toml").is_file() => FmuExport::Path(checkout),
        _ => FmuExport::Registry(env!("CARGO_PKG_VERSION")),
    }
}

/// `my-model` -> `MyModel`.
fn camel_case(name: &str) -> String {
    name.split(['-', '_'])
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

fn manifest(name: &str, identifier: &str, fmu_export: &FmuExport) -> String {
    let dependency = match fmu_export {
        FmuExport::Path(path) => format!("{{ path = {:?} }}", path.display().to_string()),
        FmuExport::Registry(version) => format!("{version:?}"),
    };
    format!(
        r#"[package]
name = "{name}"
version = "0.1.0"
edition = "2021"
description = "{identifier}.fmu, exported with fmu-export"

[lib]
# The FMU's binary (cdylib), and a Rust library for tests.
crate-type = ["cdylib", "rlib"]

# `cargo fmu build` packages every crate with this table.
[package.metadata.fmu]
model-identifier = "{identifier}"

[dependencies]
fmu-export = {dependency}
serde = {{ version = "1", features = ["derive"] }}

# `cargo fmu build` builds the FMU's binaries with this profile (`cargo build --release` keeps
# Cargo's defaults, for the crate's other programs).
[profile.fmu-release]
inherits = "release"
# A panic must unwind to the FMU's panic boundary (fmi2Fatal), never abort the host.
panic = "unwind"
strip = "symbols"
# The exporter's layers and the model inlined into one function per FMI call, in a library built
# as the cdylib alone: Cargo applies no LTO to a library that is also an rlib, as this one is.
lto = "fat"
codegen-units = 1

# A crate of its own, not a member of an enclosing workspace.
[workspace]
"#
    )
}

fn model(name: &str, identifier: &str) -> String {
    format!(
        r#"//! {identifier}.fmu: the crate {name}, written with #[derive(FmuModel)]. `cargo fmu build` writes
//! target/fmu/{identifier}.fmu; docs/export-your-own-model.md in fmu-export's repository is the
//! guide, with every attribute.

use fmu_export::derive::Continuous;
use fmu_export::{{export_fmu, FmuModel}};
use serde::{{Deserialize, Serialize}};

/// A first-order lag: der(y) = (u - y) / tau
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 5.0, step_size = 1e-2)]
pub struct {identifier} {{
    /// The output, which follows the input, y(0) = 0
    #[variable(causality = output, state, unit = "1", start = 0.0)]
    y: f64,
    /// The input
    #[variable(causality = input, unit = "1", start = 1.0)]
    u: f64,
    /// The time constant (> 0)
    #[variable(causality = parameter, unit = "s", min = 0.0, min_exclusive, start = 1.0)]
    tau: f64,
}}

impl Continuous for {identifier} {{
    fn derivatives(&self, der: &mut [f64]) {{
        der[0] = (self.u - self.y) / self.tau;
    }}
}}

export_fmu!({identifier});
"#
    )
}

pub fn run(args: &[String]) -> Result<(), String> {
    let mut name = None;
    let mut fmu_export = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--fmu-export" => {
                fmu_export = Some(PathBuf::from(
                    it.next()
                        .ok_or("--fmu-export needs the path of fmu-export's sources")?,
                ))
            }
            other if other.starts_with('-') => {
                return Err(format!(
                    "unknown option '{other}' (`cargo fmu new --help` lists the options)"
                ))
            }
            other if name.is_none() => name = Some(other.to_string()),
            other => return Err(format!("one NAME only: '{other}' is another")),
        }
    }
    let name = name.ok_or("cargo fmu new needs the crate's NAME")?;
    let valid = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
    if !valid {
        return Err(format!(
            "'{name}' is not a crate name for an FMU: lower-case letters, digits, '-' and '_', \
             starting with a letter"
        ));
    }
    let dir = PathBuf::from(&name);
    if dir.exists() {
        return Err(format!("{} exists already", dir.display()));
    }
    let fmu_export = match fmu_export
        .map(FmuExport::Path)
        .unwrap_or_else(|| default_fmu_export(Path::new(env!("CARGO_MANIFEST_DIR"))))
    {
        FmuExport::Path(path) => FmuExport::Path(
            path.canonicalize()
                .ok()
                .filter(|p| p.join("Cargo.toml").is_file())
                .ok_or_else(|| {
                    format!(
                        "no fmu-export sources at {}: pass --fmu-export PATH",
                        path.display()
                    )
                })?,
        ),
        registry => registry,
    };
    let identifier = camel_case(&name);
    std::fs::create_dir_all(dir.join("src")).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (file, text) in [
        ("Cargo.toml", manifest(&name, &identifier, &fmu_export)),
        ("src/lib.rs", model(&name, &identifier)),
        (".gitignore", "/target\n".to_string()),
    ] {
        let path = dir.join(file);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    println!(
        "wrote {dir}/ ({identifier}.fmu, fmu-export from {src}); next: cd {dir} && cargo fmu build",
        dir = dir.display(),
        src = match &fmu_export {
            FmuExport::Path(path) => path.display().to_string(),
            FmuExport::Registry(version) => format!("the registry, version {version}"),
        }
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_model_identifiers() {
        assert_eq!(camel_case("my-model"), "MyModel");
        assert_eq!(camel_case("tyre_2"), "Tyre2");
        assert_eq!(camel_case("valve"), "Valve");
    }

    #[test]
    fn a_cargo_fmu_from_a_checkout_depends_on_its_fmu_export_and_one_from_the_registry_on_the_release(
    ) {
        let checkout = Path::new(env!("CARGO_MANIFEST_DIR"));
        let beside = checkout.parent().unwrap().join("fmu-export");
        assert_eq!(
            default_fmu_export(checkout),
            FmuExport::Path(beside.clone())
        );
        let path = manifest("m", "M", &FmuExport::Path(beside.clone()));
        assert!(
            path.contains(&format!(
                "fmu-export = {{ path = {:?} }}",
                beside.display().to_string()
            )),
            "{path}"
        );

        // As `cargo install cargo-fmu` unpacks it: cargo-fmu-0.1.0/ beside fmu-export-0.1.0/.
        let registry = std::env::temp_dir().join(format!("cargo-fmu-new-{}", std::process::id()));
        let unpacked = registry.join(format!("cargo-fmu-{}", env!("CARGO_PKG_VERSION")));
        std::fs::create_dir_all(registry.join(format!("fmu-export-{}", env!("CARGO_PKG_VERSION"))))
            .unwrap();
        std::fs::create_dir_all(&unpacked).unwrap();
        let chosen = default_fmu_export(&unpacked);
        std::fs::remove_dir_all(&registry).unwrap();
        assert_eq!(chosen, FmuExport::Registry(env!("CARGO_PKG_VERSION")));
        let released = manifest("m", "M", &chosen);
        assert!(
            released.contains(&format!("fmu-export = \"{}\"\n", env!("CARGO_PKG_VERSION"))),
            "{released}"
        );
        // The version it names is fmu-export's own.
        let fmu_export_manifest = std::fs::read_to_string(beside.join("Cargo.toml")).unwrap();
        assert!(
            fmu_export_manifest.contains("version.workspace = true"),
            "{fmu_export_manifest}"
        );
    }
}
