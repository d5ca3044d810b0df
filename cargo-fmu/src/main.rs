//! `cargo fmu`: the packager of fmu-export, as a cargo subcommand (`cargo install --path cargo-fmu`).
//!
//! - `cargo fmu new NAME` writes a crate NAME that exports a model written with
//!   `#[derive(FmuModel)]`, ready to build;
//! - `cargo fmu build` builds the FMU crate you stand in, or every FMU crate of the workspace, and
//!   writes `<target dir>/fmu/<modelIdentifier>.fmu` and `fmi3/<modelIdentifier>.fmu` with the
//!   binaries of every platform whose toolchain is there (platforms.rs);
//! - `cargo fmu check FILE.fmu` checks an archive with the exporter's own rules;
//! - `cargo fmu simulate FILE.fmu` runs any FMU and writes its outputs as CSV (simulate.rs).
//!
//! Inside this repository `cargo run --release -p cargo-fmu -- build` does the same as
//! `cargo fmu build`.

mod check;
mod cross_check;
mod link_order;
mod new;
mod package;
mod pictures;
mod platforms;
mod plot;
mod simulate;
mod ssp;
mod stamp;

use package::{build, discover, package, run_build, summary, windows_toolchain, WINDOWS_TARGET};
use platforms::{Linker, Platform};
use std::path::PathBuf;

/// The profile run of link_order.rs's child process.
fn trace(order: &std::path::Path, args: &[String]) -> u8 {
    #[cfg(all(target_os = "linux", target_arch = "x86_64"))]
    let result = link_order::trace::run(order, args);
    #[cfg(not(all(target_os = "linux", target_arch = "x86_64")))]
    let result: Result<(), String> = Err(format!(
        "no profile on this platform ({} {args:?})",
        order.display()
    ));
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("cargo fmu: profile: {e}");
            1
        }
    }
}

/// Each command's usage, as `cargo fmu COMMAND --help` prints it.
const NEW_USAGE: &str = "  cargo fmu new NAME [--fmu-export PATH]
      Writes the crate NAME/: a model written with #[derive(FmuModel)] (Cargo.toml, src/lib.rs),
      depending on fmu-export at PATH (default: the checkout's sources this cargo fmu was built
      from, or, for a cargo fmu installed from the registry, fmu-export of its own version).";
const BUILD_USAGE: &str = "  cargo fmu build [--out DIR] [--platforms LIST] [--require-platforms]
      Builds the FMU crate of the current folder, or every crate of the workspace with
      [package.metadata.fmu], and writes DIR/<modelIdentifier>.fmu (FMI 2.0),
      DIR/fmi3/<modelIdentifier>.fmu (FMI 3.0, the same binaries), DIR/call-matrix.md and
      DIR/call-matrix-fmi3.md (DIR defaults to <target dir>/fmu). Each FMU carries binaries for
      the platforms of LIST (default all; FMI 3.0's names, comma-separated): x86_64-linux,
      aarch64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin. FMI 2.0 archives put them in
      linux64, win64 and darwin64 (a universal binary of both macOS architectures); FMI 2.0 names
      no aarch64 Linux folder. x86_64-linux is built by cargo; x86_64-windows needs the Rust
      target x86_64-pc-windows-gnu and Debian's mingw-w64 (x86_64-w64-mingw32-gcc); the others
      need their Rust targets and zig with cargo-zigbuild (pip install ziglang==0.17.0
      cargo-zigbuild==0.24.0; cargo-zigbuild on PATH or named by CARGO_FMU_ZIGBUILD). A platform
      whose tools are missing is skipped with a message saying what to install, unless
      --require-platforms makes that an error (--require-windows: for x86_64-windows alone).
      `package` is another name for `build`.";
const CHECK_USAGE: &str = "  cargo fmu check FILE.fmu...
      Checks each archive, FMI 2.0 or FMI 3.0: its layout, its modelDescription against every
      rule of its standard the exporter knows, the binaries it declares, and that the Linux binary
      (linux64, FMI 3.0: x86_64-linux) describes itself with the archive's GUID or instantiation
      token.";
const COMMANDS: [(&str, &str); 5] = [
    ("new", NEW_USAGE),
    ("build", BUILD_USAGE),
    ("package", BUILD_USAGE),
    ("check", CHECK_USAGE),
    ("simulate", simulate::USAGE),
];

/// The usage of one command, or of all (`cargo fmu --help`).
fn usage(command: Option<&str>) -> String {
    let texts: Vec<&str> = match command {
        Some(c) => COMMANDS
            .iter()
            .filter(|(n, _)| *n == c)
            .map(|x| x.1)
            .collect(),
        None => vec![NEW_USAGE, BUILD_USAGE, CHECK_USAGE, simulate::USAGE],
    };
    format!(
        "usage:\n{}\n\n`cargo fmu help COMMAND` or `cargo fmu COMMAND --help` shows one command's.",
        texts.join("\n")
    )
}

fn build_command(mut it: std::slice::Iter<'_, String>) -> Result<(), String> {
    let mut out: Option<PathBuf> = None;
    let mut list: Option<String> = None;
    let (mut require_all, mut require_windows) = (false, false);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = Some(it.next().ok_or("--out needs a folder")?.into()),
            "--platforms" => {
                list = Some(
                    it.next()
                        .ok_or("--platforms needs a list, such as x86_64-linux,aarch64-darwin")?
                        .clone(),
                )
            }
            "--require-platforms" => require_all = true,
            "--require-windows" => require_windows = true,
            other => {
                return Err(format!(
                    "unknown option '{other}'\n{}",
                    usage(Some("build"))
                ))
            }
        }
    }
    let chosen = platforms::parse_list(list.as_deref().unwrap_or("all"))?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let (crates, binaries, systems) = discover(&cargo)?;
    if crates.is_empty() {
        return Err(
            "no crate here has [package.metadata.fmu] (model-identifier = \"...\"): \
                    `cargo fmu new NAME` writes one"
                .into(),
        );
    }
    let built = build_platforms(
        &cargo,
        &binaries,
        &crates,
        &chosen,
        require_all,
        require_windows,
    )?;
    let out = out.unwrap_or_else(|| binaries.target_dir.join("fmu"));
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    use fmu_export::state_machine::{call_matrix_markdown, Standard};
    for (file, standard) in [
        ("call-matrix.md", Standard::Fmi2),
        ("call-matrix-fmi3.md", Standard::Fmi3),
    ] {
        let matrix = out.join(file);
        std::fs::write(&matrix, call_matrix_markdown(standard))
            .map_err(|e| format!("{}: {e}", matrix.display()))?;
    }
    let mut packaged = vec![];
    for c in &crates {
        let p = package(c, &binaries, &out, &built).map_err(|e| format!("{}: {e}", c.package))?;
        println!("{}", summary(&p));
        // What the ordered link of this machine's binary did (link_order.rs).
        let host = platforms::HOST.built(&binaries, &c.lib_name);
        match link_order::note(&host) {
            Some(n) if n.starts_with("ordered ") => println!(
                "  {}: code laid out in the order of its first run ({} functions first)",
                platforms::HOST.name,
                n.trim_start_matches("ordered ")
            ),
            Some(n) => eprintln!("cargo fmu: warning: {}: {n}", c.package),
            None => {}
        }
        packaged.push(p);
    }
    let built = packaged
        .iter()
        .filter_map(|p| {
            let id = &p.description.co_simulation.as_ref()?.model_identifier;
            let fmu = ssp::Built {
                path: &p.path,
                description: &p.description,
            };
            Some((id.clone(), fmu))
        })
        .collect();
    for system in &systems {
        let path = ssp::package_system(system, &built, &out)?;
        println!("{}: SSP 1.0 system of the FMUs above", path.display());
    }
    let pairs: Vec<_> = crates.iter().zip(&packaged).collect();
    let folders = cross_check::write(&out, &pairs)?;
    println!(
        "{}: FMI Cross-Check results, {} folders (fmus/<FMI version>/<cs|me>/linux64/...)",
        out.join("cross-check").display(),
        folders.len()
    );
    Ok(())
}

/// Builds the chosen platforms' binaries, those whose toolchains are installed, and gives the
/// platforms built. A platform skipped is said on stderr with what to install, or is an error when
/// required (`--require-platforms`: every chosen one; `--require-windows`: x86_64-windows).
fn build_platforms(
    cargo: &str,
    binaries: &platforms::Binaries,
    crates: &[package::FmuCrate],
    chosen: &[&'static Platform],
    require_all: bool,
    require_windows: bool,
) -> Result<Vec<&'static Platform>, String> {
    let of = |linker: Linker| -> Vec<&'static Platform> {
        chosen
            .iter()
            .copied()
            .filter(|p| p.linker == linker)
            .collect()
    };
    build(cargo, crates, binaries, None)?;
    let mut built = of(Linker::Host);
    let skipped = |what: &[&Platform], missing: String, required: bool| {
        let names = platforms::names(what.iter().copied());
        if required {
            Err(format!("cannot build the {names} binaries: {missing}"))
        } else {
            eprintln!(
                "cargo fmu: no {names} binaries, the FMUs carry the others only: {missing} \
                 (--require-platforms makes this an error)"
            );
            Ok(())
        }
    };
    let windows = of(Linker::Mingw);
    if !windows.is_empty() {
        match windows_toolchain() {
            Ok(()) => {
                build(cargo, crates, binaries, Some(WINDOWS_TARGET))?;
                built.extend(&windows);
            }
            Err(missing) => skipped(&windows, missing, require_all || require_windows)?,
        }
    } else if require_windows {
        return Err("--require-windows, but --platforms leaves x86_64-windows out".into());
    }
    let zig = of(Linker::Zig);
    if !zig.is_empty() {
        match platforms::zig_toolchain(&zig) {
            Ok(toolchain) => {
                eprintln!(
                    "cargo fmu: linking the {} binaries with zig {} ({})",
                    platforms::names(zig.iter().copied()),
                    toolchain.zig_version,
                    toolchain.program.display()
                );
                run_build(
                    platforms::zig_build_command(&toolchain, cargo, &zig, binaries)?,
                    crates,
                )?;
                built.extend(&zig);
            }
            Err(missing) => skipped(&zig, missing, require_all)?,
        }
    }
    // The archives' order, whatever order they were built in.
    Ok(chosen
        .iter()
        .copied()
        .filter(|p| built.contains(p))
        .collect())
}

fn run(args: &[String]) -> Result<(), String> {
    // As a cargo subcommand the first argument is the subcommand's own name.
    let args = match args.first().map(String::as_str) {
        Some("fmu") => &args[1..],
        _ => args,
    };
    let Some((command, rest)) = args.split_first() else {
        println!("{}", usage(None));
        return Ok(());
    };
    let known = COMMANDS.iter().any(|(n, _)| n == command);
    // `--help` anywhere among a command's arguments asks for its usage, and nothing is done.
    if known && rest.iter().any(|a| a == "--help" || a == "-h") {
        println!("{}", usage(Some(command)));
        return Ok(());
    }
    match command.as_str() {
        "build" | "package" => build_command(rest.iter()),
        "new" => new::run(rest),
        "check" => check::run(rest),
        "simulate" => simulate::run(rest),
        "--help" | "-h" | "help" => match rest.first().map(String::as_str) {
            Some(c) if COMMANDS.iter().any(|(n, _)| *n == c) => {
                println!("{}", usage(Some(c)));
                Ok(())
            }
            Some(c) => Err(format!("unknown command '{c}'\n{}", usage(None))),
            None => {
                println!("{}", usage(None));
                Ok(())
            }
        },
        other => Err(format!("unknown command '{other}'\n{}", usage(None))),
    }
}

fn main() {
    // Started by rustc as the linker of an FMU build (link_order.rs): rustc's arguments, as given.
    if let Some(linker) = std::env::var_os(link_order::LINKER_ENV) {
        let code = link_order::link(linker, std::env::args_os().skip(1).collect());
        std::process::exit(code);
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(order) = std::env::var_os(link_order::TRACE_ENV) {
        let code = trace(std::path::Path::new(&order), &args);
        fmu_host::exit_skipping_finalizers(code)
    }
    let code = match run(&args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("cargo fmu: {e}");
            1
        }
    };
    // Every FMU `run` loaded is dropped by now; a foreign FMU's finalizers may crash at exit.
    fmu_host::exit_skipping_finalizers(code)
}
