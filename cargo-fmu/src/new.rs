//! `cargo fmu new NAME`: a crate that exports a model written with `#[derive(FmuModel)]`.

use std::path::{Path, PathBuf};

/// The fmu-export sources this cargo fmu was built from (until the crates are published).
fn default_fmu_export() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("fmu-export"), |p| p.join("fmu-export"))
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

fn manifest(name: &str, identifier: &str, fmu_export: &Path) -> String {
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
fmu-export = {{ path = {path:?} }}
serde = {{ version = "1", features = ["derive"] }}

# `cargo fmu build` builds the FMU's binaries with this profile (`cargo build --release` keeps
# Cargo's defaults, for the crate's other programs).
[profile.fmu-release]
inherits = "release"
# A panic must unwind to the FMU's panic boundary (fmi2Fatal), never abort the host.
panic = "unwind"
strip = "symbols"
# The exporter's layers and the model inlined into one function per FMI call: faster steps.
lto = "fat"
codegen-units = 1

# A crate of its own, not a member of an enclosing workspace.
[workspace]
"#,
        path = fmu_export.display().to_string()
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
    let fmu_export = fmu_export.unwrap_or_else(default_fmu_export);
    let fmu_export = fmu_export
        .canonicalize()
        .ok()
        .filter(|p| p.join("Cargo.toml").is_file())
        .ok_or_else(|| {
            format!(
                "no fmu-export sources at {}: pass --fmu-export PATH",
                fmu_export.display()
            )
        })?;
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
        src = fmu_export.display()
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
}
