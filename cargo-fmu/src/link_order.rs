//! The profile-ordered link of the x86_64 Linux binaries: the functions a host's first run calls
//! are laid out together at the start of the library's code.
//!
//! A process that loads an FMU and runs it once takes a page fault at the first instruction it
//! runs in each 64 KiB of the library's code (the kernel maps that much around each fault), and
//! a derived model's library has about a megabyte of code, most of it for the packager (the
//! description, the documentation) and for what a run seldom does (errors, FMU states, arrays).
//! A run's code, some 50 KiB, was spread over 14 such windows (docs/speed.md): its first run paid
//! some 70 us of faults where the whole run takes 55 to 2000 us.
//!
//! `cargo fmu build` links the host's binaries through itself ([`LINKER_ENV`] names the real
//! linker): an FMU's library (its version script exports `fmi2Instantiate`) is linked once with
//! its symbols, run by fmu-host in a child process with a breakpoint at every function
//! ([`trace`]), and linked again with the functions in the order the run first called them
//! (lld's `--symbol-ordering-file`). Every other link (build scripts, proc macros) passes
//! through unchanged. Where the profile cannot be taken or the linker refuses the order, the
//! plain link is kept and a note beside the library says why ([`note_path`]); the packager
//! prints it.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
pub mod trace;

/// Set by `cargo fmu build` for cargo's build of the host's binaries: the linker rustc would have
/// called. A cargo-fmu started with it set is that linker's wrapper.
pub const LINKER_ENV: &str = "CARGO_FMU_LINKER";

/// Set by `cargo fmu build` for the wrapper: a JSON object of each crate's library name and its
/// resources folder (metadata `resources`), which the profile's archives carry.
pub const RESOURCES_ENV: &str = "CARGO_FMU_RESOURCES";

/// `CARGO_FMU_LINK_ORDER=off` keeps the plain link (to compare; a library already linked is
/// linked again only when cargo builds it again).
pub const OFF_ENV: &str = "CARGO_FMU_LINK_ORDER";

/// Set for the child process that runs a library for its profile: the file to write the order
/// to. Its arguments are the FMI 2.0 archive, the FMI 3.0 archive and the library.
pub const TRACE_ENV: &str = "CARGO_FMU_TRACE";

/// The note written beside a library about its layout: `ordered N` (the number of functions of
/// the profile) or `not ordered: REASON`.
pub fn note_path(library: &Path) -> PathBuf {
    let mut name = library.as_os_str().to_owned();
    name.push(".layout");
    PathBuf::from(name)
}

/// What the packager says about a built library's layout, from the note of its link: None where
/// there is none, or none as new as the library (a platform linked without the wrapper, or a
/// library linked again without it since). `library` is where cargo puts it, the link's output
/// is in `deps/` below.
pub fn note(library: &Path) -> Option<String> {
    let linked = library.parent()?.join("deps").join(library.file_name()?);
    let note = note_path(&linked);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if modified(&note)? < modified(&linked)? {
        return None;
    }
    std::fs::read_to_string(note)
        .ok()
        .map(|t| t.trim().to_string())
}

/// Whether cargo fmu orders this machine's links (the tracer runs on x86_64 Linux only).
pub const SUPPORTED: bool = cfg!(all(target_os = "linux", target_arch = "x86_64"));

/// The environment of cargo's builds: the wrapper as the x86_64 Linux linker, at a path of the
/// target folder that stays the same between cargo-fmu builds (cargo rebuilds everything that
/// links when the linker's path changes), and the real linker. Every build gets it, a cross build
/// too: its build scripts and proc macros are this machine's, and linked with another linker they
/// would be built again, and every crate that uses them. Nothing on another machine.
pub fn wrapper_env(target_dir: &Path) -> Result<Vec<(String, OsString)>, String> {
    const CARGO_LINKER: &str = "CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_LINKER";
    if !SUPPORTED {
        return Ok(vec![]);
    }
    let exe = std::env::current_exe().map_err(|e| format!("cannot find cargo-fmu itself: {e}"))?;
    let dir = target_dir.join("fmu-linker");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let wrapper = dir.join("cargo-fmu-linker");
    let bytes = std::fs::read(&exe).map_err(|e| format!("{}: {e}", exe.display()))?;
    if std::fs::read(&wrapper).ok().as_deref() != Some(&bytes[..]) {
        // Written aside and renamed: a build running the old wrapper keeps its file.
        let fresh = dir.join(format!("cargo-fmu-linker.{}", std::process::id()));
        std::fs::write(&fresh, &bytes).map_err(|e| format!("{}: {e}", fresh.display()))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&fresh, std::fs::Permissions::from_mode(0o755))
                .map_err(|e| format!("{}: {e}", fresh.display()))?;
        }
        std::fs::rename(&fresh, &wrapper).map_err(|e| format!("{}: {e}", wrapper.display()))?;
    }
    let here = std::env::current_dir().map_err(|e| e.to_string())?;
    let real = match std::env::var_os(CARGO_LINKER) {
        Some(linker) => linker,
        None => configured_linker(&here, cargo_home().as_deref())?.unwrap_or_else(|| "cc".into()),
    };
    Ok(vec![
        (CARGO_LINKER.to_string(), wrapper.into_os_string()),
        (LINKER_ENV.to_string(), real),
    ])
}

fn cargo_home() -> Option<PathBuf> {
    std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cargo")))
}

/// The x86_64 Linux linker a Cargo config file sets for a build in `dir`
/// (`[target.x86_64-unknown-linux-gnu] linker`): the nearest folder's `.cargo/config.toml` (or
/// `config`) first, then Cargo's home's, as Cargo looks. A relative path with a slash is
/// relative to the folder holding that `.cargo`, as Cargo reads it.
pub fn configured_linker(
    dir: &Path,
    cargo_home: Option<&Path>,
) -> Result<Option<OsString>, String> {
    let folders = dir.ancestors().map(|d| d.join(".cargo"));
    for cargo_dir in folders.chain(cargo_home.map(Path::to_path_buf)) {
        for name in ["config.toml", "config"] {
            let file = cargo_dir.join(name);
            let Ok(text) = std::fs::read_to_string(&file) else {
                continue;
            };
            let table: toml::Table =
                toml::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))?;
            let linker = table
                .get("target")
                .and_then(|t| t.get("x86_64-unknown-linux-gnu"))
                .and_then(|t| t.get("linker"))
                .and_then(|l| l.as_str());
            if let Some(linker) = linker {
                let base = cargo_dir.parent().unwrap_or(&cargo_dir);
                return Ok(Some(
                    if linker.contains('/') && Path::new(linker).is_relative() {
                        base.join(linker).into_os_string()
                    } else {
                        linker.into()
                    },
                ));
            }
            break;
        }
    }
    Ok(None)
}

/// The linker's arguments as rustc gave them, read for what the wrapper changes.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkArgs {
    args: Vec<OsString>,
}

impl LinkArgs {
    /// Wraps rustc's arguments to the linker.
    pub fn new(args: Vec<OsString>) -> LinkArgs {
        LinkArgs { args }
    }

    /// The output file (`-o FILE`).
    pub fn output(&self) -> Option<PathBuf> {
        let i = self.args.iter().position(|a| a == "-o")?;
        self.args.get(i + 1).map(PathBuf::from)
    }

    /// The version script's path (`-Wl,--version-script=FILE`: the symbols a cdylib exports).
    fn version_script(&self) -> Option<PathBuf> {
        self.args.iter().find_map(|a| {
            a.to_str()?
                .strip_prefix("-Wl,--version-script=")
                .map(PathBuf::from)
        })
    }

    /// Whether this links an FMU's library: a shared library whose version script exports
    /// `fmi2Instantiate`.
    pub fn links_fmu(&self) -> bool {
        self.args.iter().any(|a| a == "-shared")
            && self
                .version_script()
                .and_then(|s| std::fs::read_to_string(s).ok())
                .is_some_and(|s| {
                    s.split(|c: char| c.is_whitespace() || c == ';')
                        .any(|w| w == "fmi2Instantiate")
                })
    }

    /// The same link writing `output` with the symbols kept (no strip flag).
    pub fn with_symbols_to(&self, output: &Path) -> LinkArgs {
        let mut args = vec![];
        let mut it = self.args.iter();
        while let Some(a) = it.next() {
            if a == "-o" {
                it.next();
                args.extend(["-o".into(), output.as_os_str().to_owned()]);
            } else if !is_strip_flag(a) {
                args.push(a.clone());
            }
        }
        LinkArgs { args }
    }

    /// The same link with the functions laid out in the order of `order` (one symbol a line).
    pub fn ordered_by(&self, order: &Path) -> LinkArgs {
        let mut args = self.args.clone();
        let mut flag = OsString::from("-Wl,--symbol-ordering-file=");
        flag.push(order);
        // The profile names every function the run called: those the linker's garbage collection
        // dropped or that it folded into another are no mistake.
        args.extend([flag, "-Wl,--no-warn-symbol-ordering".into()]);
        LinkArgs { args }
    }

    fn run(&self, linker: &OsString) -> Result<std::process::ExitStatus, String> {
        Command::new(linker)
            .args(&self.args)
            .status()
            .map_err(|e| format!("cannot run the linker {}: {e}", linker.to_string_lossy()))
    }
}

/// rustc's ways of asking the linker to strip (`strip = "symbols"` or `"debuginfo"`).
fn is_strip_flag(a: &OsString) -> bool {
    [
        "-s",
        "-Wl,-s",
        "-Wl,--strip-all",
        "-Wl,--strip-debug",
        "-Wl,-S",
    ]
    .iter()
    .any(|f| a == f)
}

/// The wrapper: links as rustc asked, an FMU's library in the order of its profile. Returns the
/// exit code for rustc.
pub fn link(linker: OsString, args: Vec<OsString>) -> i32 {
    let args = LinkArgs::new(args);
    let plain = |args: &LinkArgs| match args.run(&linker) {
        Ok(s) => s.code().unwrap_or(1),
        Err(e) => {
            eprintln!("cargo fmu: {e}");
            1
        }
    };
    let Some(output) = args.output().filter(|_| SUPPORTED && args.links_fmu()) else {
        return plain(&args);
    };
    if std::env::var_os(OFF_ENV).is_some_and(|v| v == "off") {
        let code = plain(&args);
        if code == 0 {
            write_note(&output, &format!("not ordered: {OFF_ENV}=off"));
        }
        return code;
    }
    match ordered_link(&linker, &args, &output) {
        Ok(functions) => {
            write_note(&output, &format!("ordered {functions}"));
            0
        }
        Err(LinkError::Linker(code)) => code,
        Err(LinkError::Profile(reason)) => {
            let code = plain(&args);
            if code == 0 {
                write_note(&output, &format!("not ordered: {reason}"));
            }
            code
        }
    }
}

fn write_note(library: &Path, text: &str) {
    // The packager reads it; a note that cannot be written leaves the library as linked.
    let _ = std::fs::write(note_path(library), format!("{text}\n"));
}

enum LinkError {
    /// The link rustc asked for failed: its exit code (the linker said why).
    Linker(i32),
    /// The profile or the ordered link failed: the plain link is made instead.
    Profile(String),
}

/// Links with symbols to a scratch file, runs it for its profile, and links `output` in that
/// order. Returns the number of functions the profile names.
fn ordered_link(linker: &OsString, args: &LinkArgs, output: &Path) -> Result<usize, LinkError> {
    let scratch = output.with_extension("profile");
    std::fs::create_dir_all(&scratch)
        .map_err(|e| LinkError::Profile(format!("{}: {e}", scratch.display())))?;
    let result = (|| {
        let profiled = scratch.join("library.so");
        let status = args
            .with_symbols_to(&profiled)
            .run(linker)
            .map_err(LinkError::Profile)?;
        if !status.success() {
            return Err(LinkError::Linker(status.code().unwrap_or(1)));
        }
        let order = scratch.join("order.txt");
        let resources =
            resources_of(output, std::env::var_os(RESOURCES_ENV)).map_err(LinkError::Profile)?;
        let functions =
            profile(&profiled, &resources, &scratch, &order).map_err(LinkError::Profile)?;
        let status = args
            .ordered_by(&order)
            .run(linker)
            .map_err(LinkError::Profile)?;
        if !status.success() {
            return Err(LinkError::Profile(format!(
                "the linker refused the order ({status}; lld takes --symbol-ordering-file)"
            )));
        }
        Ok(functions)
    })();
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

/// The archive entries of the resources of the crate whose library `output` is (`lib<name>.so`),
/// from `listed` ([`RESOURCES_ENV`]'s value): none where it names none.
fn resources_of(
    output: &Path,
    listed: Option<OsString>,
) -> Result<Vec<(String, Vec<u8>, u32)>, String> {
    let Some(listed) = listed else {
        return Ok(vec![]);
    };
    let listed: serde_json::Value = serde_json::from_str(&listed.to_string_lossy())
        .map_err(|e| format!("{RESOURCES_ENV}: {e}"))?;
    let name = output
        .file_stem()
        .and_then(|s| s.to_str())
        .map(|s| s.strip_prefix("lib").unwrap_or(s));
    match name.and_then(|n| listed.get(n)).and_then(|d| d.as_str()) {
        Some(dir) => crate::package::folder_entries(Path::new(dir), "resources"),
        None => Ok(vec![]),
    }
}

/// Stamps the library, packs it into an FMI 2.0 and an FMI 3.0 archive with its `resources`, and
/// runs both in a child process that writes into `order` the stamp's symbol and the functions
/// it called, in the order it first called them.
fn profile(
    library: &Path,
    resources: &[(String, Vec<u8>, u32)],
    scratch: &Path,
    order: &Path,
) -> Result<usize, String> {
    let described = crate::package::self_description(library)?;
    let mut bytes = std::fs::read(library).map_err(|e| format!("{}: {e}", library.display()))?;
    crate::stamp::write(
        &mut bytes,
        &described.description.guid,
        &described.description3.instantiation_token,
    )?;
    let id = &described
        .description
        .co_simulation
        .as_ref()
        .ok_or("the description has no CoSimulation element")?
        .model_identifier;
    let xml2 = md::to_xml(&described.description).map_err(|e| e.to_string())?;
    let xml3 = md::fmi3::to_xml3(&described.description3).map_err(|e| e.to_string())?;
    let archive2 = scratch.join("fmi2.fmu");
    let archive3 = scratch.join("fmi3.fmu");
    for (archive, xml, folder) in [
        (&archive2, xml2, "linux64"),
        (&archive3, xml3, "x86_64-linux"),
    ] {
        let mut entries = vec![
            ("modelDescription.xml".into(), xml.into_bytes(), 0o644),
            (format!("binaries/{folder}/{id}.so"), bytes.clone(), 0o755),
        ];
        entries.extend(resources.iter().cloned());
        crate::package::write_archive(archive, &entries)?;
    }
    let exe = std::env::current_exe().map_err(|e| format!("cannot find cargo-fmu itself: {e}"))?;
    let out = Command::new(exe)
        .env_remove(LINKER_ENV)
        .env(TRACE_ENV, order)
        .args([&archive2, &archive3])
        .arg(library)
        .output()
        .map_err(|e| format!("cannot run the profile: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "the profile run failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let text = std::fs::read_to_string(order).map_err(|e| format!("{}: {e}", order.display()))?;
    // The first line names the stamp (see trace::run), the rest the functions.
    Ok(text.lines().count().saturating_sub(1))
}

use model_description as md;

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> LinkArgs {
        LinkArgs::new(a.iter().map(OsString::from).collect())
    }

    #[test]
    fn the_profile_link_keeps_symbols_and_writes_elsewhere() {
        let a = args(&[
            "-m64",
            "x.o",
            "-o",
            "/t/libm.so",
            "-shared",
            "-Wl,--strip-all",
            "-s",
        ]);
        assert_eq!(a.output(), Some(PathBuf::from("/t/libm.so")));
        let p = a.with_symbols_to(Path::new("/s/library.so"));
        assert_eq!(p, args(&["-m64", "x.o", "-o", "/s/library.so", "-shared"]));
    }

    #[test]
    fn the_ordered_link_adds_the_order_and_keeps_the_rest() {
        let a = args(&["x.o", "-o", "/t/libm.so", "-Wl,--strip-all"]);
        assert_eq!(
            a.ordered_by(Path::new("/s/order.txt")),
            args(&[
                "x.o",
                "-o",
                "/t/libm.so",
                "-Wl,--strip-all",
                "-Wl,--symbol-ordering-file=/s/order.txt",
                "-Wl,--no-warn-symbol-ordering"
            ])
        );
    }

    #[test]
    fn the_linker_a_cargo_config_sets_is_the_one_wrapped() {
        let dir = tempfile::tempdir().unwrap();
        let (project, home) = (dir.path().join("p"), dir.path().join("home"));
        let crate_dir = project.join("crates/model");
        std::fs::create_dir_all(&crate_dir).unwrap();
        std::fs::create_dir_all(project.join(".cargo")).unwrap();
        std::fs::create_dir_all(&home).unwrap();
        assert_eq!(configured_linker(&crate_dir, Some(&home)).unwrap(), None);
        let linux = "[target.x86_64-unknown-linux-gnu]\nlinker = \"tools/my-cc\"\n";
        std::fs::write(
            home.join("config.toml"),
            linux.replace("tools/my-cc", "clang"),
        )
        .unwrap();
        assert_eq!(
            configured_linker(&crate_dir, Some(&home)).unwrap(),
            Some("clang".into())
        );
        std::fs::write(project.join(".cargo/config.toml"), linux).unwrap();
        assert_eq!(
            configured_linker(&crate_dir, Some(&home)).unwrap(),
            Some(project.join("tools/my-cc").into_os_string())
        );
        // Another target's linker is not this one's.
        let windows = "[target.x86_64-pc-windows-gnu]\nlinker = \"x86_64-w64-mingw32-gcc\"\n";
        std::fs::write(project.join(".cargo/config.toml"), windows).unwrap();
        assert_eq!(
            configured_linker(&crate_dir, Some(&home)).unwrap(),
            Some("clang".into())
        );
    }

    #[test]
    fn the_profile_carries_the_crates_resources() {
        let dir = tempfile::tempdir().unwrap();
        let resources = dir.path().join("res");
        std::fs::create_dir_all(resources.join("maps")).unwrap();
        std::fs::write(resources.join("maps/damper.csv"), "v,f\n").unwrap();
        let listed = serde_json::json!({ "quarter_car": resources.to_str().unwrap() }).to_string();
        let entries = resources_of(
            Path::new("/t/deps/libquarter_car.so"),
            Some(listed.clone().into()),
        );
        let names: Vec<String> = entries.unwrap().into_iter().map(|e| e.0).collect();
        assert_eq!(names, ["resources/maps/damper.csv"]);
        let other = resources_of(Path::new("/t/deps/libother.so"), Some(listed.into()));
        assert!(other.unwrap().is_empty());
        assert!(resources_of(Path::new("/t/deps/libquarter_car.so"), None)
            .unwrap()
            .is_empty());
    }

    #[test]
    fn only_a_library_exporting_fmi2_instantiate_is_an_fmu() {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join("fmu-list");
        std::fs::write(
            &fmu,
            "{\n  global:\n    fmi2Instantiate;\n    fmi3DoStep;\n  local:\n    *;\n};\n",
        )
        .unwrap();
        let other = dir.path().join("other-list");
        std::fs::write(
            &other,
            "{\n  global:\n    fmi2InstantiateX;\n  local:\n    *;\n};\n",
        )
        .unwrap();
        let script = |p: &Path| format!("-Wl,--version-script={}", p.display());
        assert!(args(&["-shared", &script(&fmu), "-o", "a.so"]).links_fmu());
        assert!(!args(&["-shared", &script(&other), "-o", "a.so"]).links_fmu());
        assert!(
            !args(&[&script(&fmu), "-o", "a"]).links_fmu(),
            "not a shared library"
        );
        assert!(
            !args(&["-shared", "-o", "a.so"]).links_fmu(),
            "no version script"
        );
    }
}
