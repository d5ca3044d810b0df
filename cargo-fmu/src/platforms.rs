//! The platforms an FMU carries binaries for, how each is built from this one Linux machine, and
//! what a binary of each must look like.
//!
//! - x86_64 Linux: the machine's own cargo and linker;
//! - x86_64 Windows: Debian's mingw-w64 cross linker;
//! - aarch64 Linux, x86_64 and arm64 macOS: zig as the cross linker, driven by cargo-zigbuild
//!   (both from PyPI, pinned in `scripts/toolchains.sh`; no SDK is needed). The FMI 2.0 folder
//!   darwin64 gets a universal binary of both macOS architectures, since tools on Apple silicon
//!   load darwin64 too: joined here (fat-macho) from the two architectures' builds. Not with
//!   cargo-zigbuild's own `universal2-apple-darwin` target: with several crates in one run,
//!   0.24.0 paired one crate's arm64 build with another's x86_64 one (tests/tests/platforms.rs
//!   caught it).

use object::{Architecture, BinaryFormat};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

/// How a platform's binary is linked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Linker {
    /// This machine's own (the packager loads this binary to read the model's description).
    Host,
    /// Debian's mingw-w64.
    Mingw,
    /// zig through cargo-zigbuild.
    Zig,
}

/// One platform of FMI 3.0 (architecture-os), which is also the name `--platforms` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// FMI 3.0's folder name.
    pub name: &'static str,
    /// The Rust target (for zig's Linux target, cargo-zigbuild's spelling with the glibc version).
    pub target: &'static str,
    /// File extension of the shared library.
    pub extension: &'static str,
    /// How it is linked.
    pub linker: Linker,
    /// The binary's format and architecture, as `cargo fmu check` expects them.
    pub format: BinaryFormat,
    /// Its architecture.
    pub architecture: Architecture,
}

/// The profile `cargo fmu build` builds the FMUs' binaries with where the workspace's manifest
/// declares it (this repository and every crate `cargo fmu new` writes do): whole-program LTO for
/// the FMUs, while `--release` keeps Cargo's defaults for the host's programs. Cargo drops the LTO
/// for a library that is also an rlib, as the FMU crates are (docs/speed.md, "The FMUs' libraries
/// are linked without LTO").
pub const FMU_PROFILE: &str = "fmu-release";

/// Where cargo writes the FMUs' binaries: its target directory, and the profile they are built
/// with, whose name is also its folder there.
#[derive(Debug, Clone, PartialEq)]
pub struct Binaries {
    /// cargo's target directory.
    pub target_dir: PathBuf,
    /// [`FMU_PROFILE`], or `release` in a workspace that does not declare it.
    pub profile: String,
}

impl Binaries {
    /// The binaries of the workspace whose root manifest is `manifest`, below `target_dir`.
    pub fn of_workspace(manifest: &Path, target_dir: PathBuf) -> Result<Binaries, String> {
        let text = std::fs::read_to_string(manifest)
            .map_err(|e| format!("{}: {e}", manifest.display()))?;
        let table: toml::Table =
            toml::from_str(&text).map_err(|e| format!("{}: {e}", manifest.display()))?;
        let declared = table
            .get("profile")
            .and_then(|p| p.get(FMU_PROFILE))
            .is_some();
        let profile = if declared { FMU_PROFILE } else { "release" };
        Ok(Binaries {
            target_dir,
            profile: profile.into(),
        })
    }
}

impl Platform {
    /// The built library of crate `lib_name`.
    pub fn built(&self, binaries: &Binaries, lib_name: &str) -> PathBuf {
        let mut dir = binaries.target_dir.clone();
        if self.linker != Linker::Host {
            dir.push(self.target_folder());
        }
        dir.join(&binaries.profile)
            .join(library_file(self.extension, lib_name))
    }

    /// The folder cargo writes this target's build into (the target without a glibc version).
    fn target_folder(&self) -> &'static str {
        self.target.split_once(".2.").map_or(self.target, |t| t.0)
    }
}

/// `lib<name>.so`, `<name>.dll`, `lib<name>.dylib`.
fn library_file(extension: &str, lib_name: &str) -> String {
    match extension {
        "dll" => format!("{lib_name}.dll"),
        _ => format!("lib{lib_name}.{extension}"),
    }
}

/// The minimum macOS of both macOS architectures: 11.0 (Big Sur, 2020), the first release for
/// Apple silicon, so one version for both slices of the universal binary.
pub const MACOS_MINIMUM: &str = "11.0";
/// The zig and cargo-zigbuild releases the builds are tested and reproducible with (PyPI's
/// `ziglang` and `cargo-zigbuild`).
pub const ZIG_PINS: &str = "ziglang==0.17.0 cargo-zigbuild==0.24.0";

/// The platform of the machine the packager runs on (x86_64 Linux), always built: its binary is
/// the one the packager and `cargo fmu check` load.
pub const HOST: &Platform = &PLATFORMS[0];

/// Every platform, in the order the archives list them.
pub const PLATFORMS: [Platform; 5] = [
    Platform {
        name: "x86_64-linux",
        target: "x86_64-unknown-linux-gnu",
        extension: "so",
        linker: Linker::Host,
        format: BinaryFormat::Elf,
        architecture: Architecture::X86_64,
    },
    // Linked against glibc 2.17, Rust's own minimum for the target, so that the library loads on
    // every aarch64 distribution Rust supports.
    Platform {
        name: "aarch64-linux",
        target: "aarch64-unknown-linux-gnu.2.17",
        extension: "so",
        linker: Linker::Zig,
        format: BinaryFormat::Elf,
        architecture: Architecture::Aarch64,
    },
    Platform {
        name: "x86_64-windows",
        target: "x86_64-pc-windows-gnu",
        extension: "dll",
        linker: Linker::Mingw,
        format: BinaryFormat::Pe,
        architecture: Architecture::X86_64,
    },
    Platform {
        name: "x86_64-darwin",
        target: "x86_64-apple-darwin",
        extension: "dylib",
        linker: Linker::Zig,
        format: BinaryFormat::MachO,
        architecture: Architecture::X86_64,
    },
    Platform {
        name: "aarch64-darwin",
        target: "aarch64-apple-darwin",
        extension: "dylib",
        linker: Linker::Zig,
        format: BinaryFormat::MachO,
        architecture: Architecture::Aarch64,
    },
];

/// The platform of this name.
pub fn platform(name: &str) -> Option<&'static Platform> {
    PLATFORMS.iter().find(|p| p.name == name)
}

/// The platforms of a `--platforms` list (comma-separated FMI 3.0 names, or `all`), in the
/// archives' order.
pub fn parse_list(list: &str) -> Result<Vec<&'static Platform>, String> {
    if list == "all" {
        return Ok(PLATFORMS.iter().collect());
    }
    let mut chosen = vec![];
    for name in list.split(',').map(str::trim) {
        let p = platform(name).ok_or_else(|| {
            format!(
                "--platforms: unknown platform '{name}': the platforms are {} (FMI 3.0's names), \
                 or all",
                names(PLATFORMS.iter())
            )
        })?;
        chosen.push(p);
    }
    if !chosen.iter().any(|p| p.linker == Linker::Host) {
        return Err(format!(
            "--platforms {list}: x86_64-linux is always built, since the packager reads the \
             model's description from it; add it to the list"
        ));
    }
    Ok(PLATFORMS.iter().filter(|p| chosen.contains(p)).collect())
}

/// The names, comma-separated.
pub fn names<'a>(platforms: impl IntoIterator<Item = &'a Platform>) -> String {
    platforms
        .into_iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// An FMI 2.0 platform folder and where its binary comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fmi2Folder {
    /// linux64, win64 or darwin64.
    pub name: &'static str,
    /// The built files below the target directory: one, or (darwin64) both macOS architectures',
    /// to be joined into a universal binary.
    pub built: Vec<PathBuf>,
    /// File extension.
    pub extension: &'static str,
}

impl Fmi2Folder {
    /// The folder's binary: the built file, or the universal binary of the two.
    pub fn binary(&self) -> Result<Vec<u8>, String> {
        let read =
            |path: &Path| std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()));
        match self.built.as_slice() {
            [one] => read(one),
            several => {
                let mut fat = fat_macho::FatWriter::new();
                for path in several {
                    fat.add(read(path)?)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                }
                let mut out = vec![];
                fat.write_to(&mut out)
                    .map_err(|e| format!("the universal binary of {}: {e}", self.name))?;
                Ok(out)
            }
        }
    }
}

/// FMI 2.0's platform folders, in the archives' order, each with the FMI 3.0 platforms whose
/// binaries it holds: darwin64 both macOS architectures, as one universal binary. FMI 2.0 names no
/// folder for aarch64 Linux.
const FMI2_FOLDERS: [(&str, &[&str]); 3] = [
    ("linux64", &["x86_64-linux"]),
    ("win64", &["x86_64-windows"]),
    ("darwin64", &["x86_64-darwin", "aarch64-darwin"]),
];

/// The platforms whose binaries platform folder `folder` holds: an FMI 3.0 folder its own, an FMI
/// 2.0 one those of [`FMI2_FOLDERS`]; none for a folder the standard (`fmi3` or not) does not
/// name among the platforms here.
pub fn folder_platforms(folder: &str, fmi3: bool) -> Vec<&'static Platform> {
    if fmi3 {
        return platform(folder).into_iter().collect();
    }
    FMI2_FOLDERS
        .iter()
        .filter(|(name, _)| *name == folder)
        .flat_map(|(_, names)| names.iter().filter_map(|n| platform(n)))
        .collect()
}

/// FMI 2.0's folders for the chosen platforms: linux64, win64, and darwin64, which holds the
/// universal binary when both macOS architectures are built (the one built otherwise). FMI 2.0
/// names no folder for aarch64 Linux: those binaries are in the FMI 3.0 archive only.
pub fn fmi2_folders(chosen: &[&Platform], binaries: &Binaries, lib_name: &str) -> Vec<Fmi2Folder> {
    let mut folders = vec![];
    for (name, _) in FMI2_FOLDERS {
        let holds = folder_platforms(name, false);
        let built: Vec<PathBuf> = chosen
            .iter()
            .filter(|p| holds.contains(p))
            .map(|p| p.built(binaries, lib_name))
            .collect();
        if !built.is_empty() {
            folders.push(Fmi2Folder {
                name,
                built,
                extension: holds[0].extension,
            });
        }
    }
    folders
}

/// The cross-linking tools the zig platforms need, found.
#[derive(Debug, Clone)]
pub struct ZigToolchain {
    /// cargo-zigbuild.
    pub program: PathBuf,
    /// PATH for it, its own folder first, so that a zig or a `python3 -m ziglang` installed
    /// beside it (pip's layout) is the one it finds.
    pub path: OsString,
    /// `zig version`.
    pub zig_version: String,
}

/// Whether the Rust target is installed.
pub fn rust_target_installed(target: &str) -> Result<bool, String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let sysroot = Command::new(&rustc)
        .args(["--print", "sysroot"])
        .output()
        .map_err(|e| format!("cannot run `{rustc} --print sysroot`: {e}"))?;
    let sysroot = String::from_utf8_lossy(&sysroot.stdout).trim().to_string();
    Ok(Path::new(&sysroot)
        .join("lib/rustlib")
        .join(target)
        .is_dir())
}

/// The Rust targets of `platforms` that are not installed, each with the command that installs it.
fn missing_targets(platforms: &[&Platform]) -> Result<Vec<String>, String> {
    let mut missing = vec![];
    for p in platforms {
        let target = p.target_folder();
        if !rust_target_installed(target)? {
            missing.push(format!(
                "the Rust target {target} is not installed (rustup target add {target})"
            ));
        }
    }
    Ok(missing)
}

/// The first `program` on PATH.
fn on_path(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| p.is_file())
}

/// The zig toolchain for `platforms` (the zig-linked ones among the chosen), or exactly what is
/// missing and how to install it. cargo-zigbuild is `$CARGO_FMU_ZIGBUILD` when that is set (this
/// repository's .cargo/config.toml points it at scripts/toolchains.sh's), else the one on PATH.
pub fn zig_toolchain(platforms: &[&Platform]) -> Result<ZigToolchain, String> {
    let install = format!(
        "pip install {ZIG_PINS} (into a venv whose bin/ is on PATH, or set CARGO_FMU_ZIGBUILD \
         to its bin/cargo-zigbuild; in this repository: bash scripts/toolchains.sh)"
    );
    let mut missing = missing_targets(platforms)?;
    let program = match std::env::var_os("CARGO_FMU_ZIGBUILD") {
        Some(p) if Path::new(&p).is_file() => Some(PathBuf::from(p)),
        Some(p) => {
            missing.push(format!(
                "CARGO_FMU_ZIGBUILD names {}, which does not exist: {install}",
                Path::new(&p).display()
            ));
            None
        }
        None => {
            let found = on_path("cargo-zigbuild");
            if found.is_none() {
                missing.push(format!("cargo-zigbuild is not on PATH: {install}"));
            }
            found
        }
    };
    let Some(program) = program else {
        return Err(missing.join("; "));
    };
    let mut dirs = vec![program.parent().map(Path::to_path_buf).unwrap_or_default()];
    dirs.extend(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    ));
    let path = std::env::join_paths(dirs).map_err(|e| e.to_string())?;
    let version = |cmd: &mut Command| {
        cmd.env("PATH", &path)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let zig_version = version(Command::new("zig").arg("version"))
        .or_else(|| version(Command::new("python3").args(["-m", "ziglang", "version"])));
    match zig_version {
        Some(zig_version) if missing.is_empty() => Ok(ZigToolchain {
            program,
            path,
            zig_version,
        }),
        Some(_) => Err(missing.join("; ")),
        None => {
            missing.push(format!(
                "{} is there but zig is not (neither `zig` nor `python3 -m ziglang` runs): \
                 {install}",
                program.display()
            ));
            Err(missing.join("; "))
        }
    }
}

/// The command that builds the zig platforms among `platforms` (the FMUs' profile, libraries
/// only): one cargo-zigbuild run for all of them.
///
/// zig links macOS binaries against its own stubs of the system libraries; rustc still asks
/// `xcrun` for an SDK and, finding none on Linux, warns twice per crate. An empty folder as
/// SDKROOT (when none is set) answers it and changes no byte of the binaries.
pub fn zig_build_command(
    zig: &ZigToolchain,
    cargo: &str,
    platforms: &[&Platform],
    binaries: &Binaries,
) -> Result<Command, String> {
    let mut cmd = Command::new(&zig.program);
    cmd.args(["zigbuild", "--profile", &binaries.profile, "--lib"])
        .env("PATH", &zig.path)
        .env("CARGO", cargo)
        .env("MACOSX_DEPLOYMENT_TARGET", MACOS_MINIMUM);
    if std::env::var_os("SDKROOT").is_none() {
        let stand_in = binaries.target_dir.join("fmu-no-macos-sdk");
        std::fs::create_dir_all(&stand_in).map_err(|e| format!("{}: {e}", stand_in.display()))?;
        cmd.env("SDKROOT", stand_in);
    }
    for p in platforms.iter().filter(|p| p.linker == Linker::Zig) {
        cmd.args(["--target", p.target]);
    }
    // The build scripts and proc macros: linked as in the host's build (package::build).
    cmd.envs(crate::link_order::wrapper_env(&binaries.target_dir)?);
    Ok(cmd)
}

/// What a binary is, as read by the `object` crate: its format and the architectures it holds
/// (two for a universal Mach-O), its exported functions, the libraries it needs and, for Mach-O,
/// the minimum macOS of each architecture.
#[derive(Debug, Clone, PartialEq)]
pub struct BinaryFacts {
    /// ELF, PE or Mach-O.
    pub format: BinaryFormat,
    /// One entry per architecture slice: (architecture, exported fmi2*/fmi3* functions, needed
    /// libraries, minimum macOS as "major.minor", whether it carries a code signature).
    pub slices: Vec<Slice>,
}

/// One architecture of a binary.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    /// Its architecture.
    pub architecture: Architecture,
    /// Exported functions whose names start with fmi2 or fmi3 (without Mach-O's leading `_`).
    pub exports: std::collections::BTreeSet<String>,
    /// Libraries it loads (ELF DT_NEEDED, PE imports, Mach-O LC_LOAD_DYLIB).
    pub libraries: Vec<String>,
    /// Mach-O: LC_BUILD_VERSION's (or LC_VERSION_MIN_MACOSX's) minimum OS.
    pub minimum_os: Option<String>,
    /// Mach-O: whether it has LC_CODE_SIGNATURE (Apple silicon runs no unsigned code).
    pub signed: bool,
}

/// Reads a binary's facts.
pub fn read_binary(bytes: &[u8]) -> Result<BinaryFacts, String> {
    use object::read::macho::{FatArch, MachOFatFile32};
    if let Ok(fat) = MachOFatFile32::parse(bytes) {
        let mut slices = vec![];
        for arch in fat.arches() {
            let data = arch
                .data(bytes)
                .map_err(|e| format!("universal binary: a slice cannot be read: {e}"))?;
            slices.push(read_slice(data)?.1);
        }
        return Ok(BinaryFacts {
            format: BinaryFormat::MachO,
            slices,
        });
    }
    let (format, slice) = read_slice(bytes)?;
    Ok(BinaryFacts {
        format,
        slices: vec![slice],
    })
}

/// One architecture's facts.
fn read_slice(bytes: &[u8]) -> Result<(BinaryFormat, Slice), String> {
    use object::Object;
    let file = object::File::parse(bytes).map_err(|e| format!("not a shared library: {e}"))?;
    let format = file.format();
    let exports = file
        .exports()
        .map_err(|e| format!("its exports cannot be read: {e}"))?
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("its exports cannot be read: {e}"))?
        .into_iter()
        .filter_map(|e| {
            let name = String::from_utf8_lossy(e.name().name()?).into_owned();
            let name = name.strip_prefix('_').unwrap_or(&name).to_string();
            (name.starts_with("fmi2") || name.starts_with("fmi3")).then_some(name)
        })
        .collect();
    let mut libraries = vec![];
    let mut minimum_os = None;
    let mut signed = false;
    match &file {
        object::File::Elf64(elf) => {
            libraries = elf_needed(elf)?;
        }
        object::File::Pe64(_) => {
            libraries = file
                .imports()
                .map_err(|e| format!("its imports cannot be read: {e}"))?
                .map(|i| i.map(|i| String::from_utf8_lossy(i.library()).into_owned()))
                .collect::<Result<_, _>>()
                .map_err(|e| format!("its imports cannot be read: {e}"))?;
            libraries.sort();
            libraries.dedup();
        }
        object::File::MachO64(macho) => {
            let facts = macho_commands(macho)?;
            libraries = facts.0;
            minimum_os = facts.1;
            signed = facts.2;
        }
        _ => {}
    }
    Ok((
        format,
        Slice {
            architecture: file.architecture(),
            exports,
            libraries,
            minimum_os,
            signed,
        },
    ))
}

/// An ELF library's DT_NEEDED entries.
fn elf_needed(
    elf: &object::read::elf::ElfFile64<'_, object::Endianness>,
) -> Result<Vec<String>, String> {
    use object::read::elf::{Dyn, SectionHeader};
    let endian = elf.endian();
    let data = elf.data();
    let sections = elf.elf_section_table();
    let mut needed = vec![];
    for section in sections.iter() {
        let Some((entries, link)) = section
            .dynamic(endian, data)
            .map_err(|e| format!("its dynamic section cannot be read: {e}"))?
        else {
            continue;
        };
        let strings = sections
            .strings(endian, data, link)
            .map_err(|e| format!("its dynamic strings cannot be read: {e}"))?;
        for entry in entries {
            if entry.tag(endian) == object::elf::DT_NEEDED {
                let name = entry
                    .string(endian, strings)
                    .map_err(|e| format!("a DT_NEEDED entry cannot be read: {e}"))?;
                needed.push(String::from_utf8_lossy(name).into_owned());
            }
        }
    }
    Ok(needed)
}

/// A Mach-O library's loaded dylibs, minimum macOS and whether it is signed.
fn macho_commands(
    macho: &object::read::macho::MachOFile64<'_, object::Endianness>,
) -> Result<(Vec<String>, Option<String>, bool), String> {
    use object::macho;
    let endian = macho.endian();
    let mut commands = macho
        .macho_load_commands()
        .map_err(|e| format!("its load commands cannot be read: {e}"))?;
    let (mut libraries, mut minimum, mut signed) = (vec![], None, false);
    let version = |v: macho::Version| format!("{}.{}", v.major(), v.minor());
    while let Some(command) = commands
        .next()
        .map_err(|e| format!("a load command cannot be read: {e}"))?
    {
        let variant = command
            .variant()
            .map_err(|e| format!("a load command cannot be read: {e}"))?;
        match variant {
            object::read::macho::LoadCommandVariant::Dylib(d)
                if command.cmd() != macho::LC_ID_DYLIB =>
            {
                let name = command
                    .string(endian, d.dylib.name)
                    .map_err(|e| format!("a dylib name cannot be read: {e}"))?;
                libraries.push(String::from_utf8_lossy(name).into_owned());
            }
            object::read::macho::LoadCommandVariant::BuildVersion(b, _) => {
                minimum = Some(version(b.minos.get(endian)));
            }
            object::read::macho::LoadCommandVariant::VersionMin(v)
                if command.cmd() == macho::LC_VERSION_MIN_MACOSX =>
            {
                minimum = Some(version(v.version.get(endian)));
            }
            object::read::macho::LoadCommandVariant::LinkeditData(_)
                if command.cmd() == macho::LC_CODE_SIGNATURE =>
            {
                signed = true;
            }
            _ => {}
        }
    }
    Ok((libraries, minimum, signed))
}

/// The libraries a binary of `platform` may load: the system's own, which every machine of that
/// platform has.
pub fn is_system_library(platform: &Platform, library: &str) -> bool {
    match platform.format {
        BinaryFormat::Elf => [
            "libc.so.6",
            "libm.so.6",
            "libdl.so.2",
            "libpthread.so.0",
            "librt.so.1",
            "libgcc_s.so.1",
            "ld-linux-x86-64.so.2",
            "ld-linux-aarch64.so.1",
        ]
        .contains(&library),
        BinaryFormat::Pe => {
            let l = library.to_ascii_lowercase();
            l.starts_with("api-ms-win-")
                || [
                    "kernel32.dll",
                    "ntdll.dll",
                    "msvcrt.dll",
                    "userenv.dll",
                    "ws2_32.dll",
                    "advapi32.dll",
                    "bcrypt.dll",
                    "bcryptprimitives.dll",
                ]
                .contains(&l.as_str())
        }
        BinaryFormat::MachO => library == "/usr/lib/libSystem.B.dylib",
        _ => false,
    }
}

/// Every way the binary in platform folder `folder` (FMI 2.0's or FMI 3.0's) is not what that
/// folder promises: its format and architecture (both macOS architectures in darwin64's universal
/// binary, or one of them), its exports (`expected`: those of the Linux binary), and the libraries
/// it loads. Unknown folders are reported by the caller.
pub fn check_binary(folder: &str, bytes: &[u8], expected: Option<&BinaryFacts>) -> Vec<String> {
    let facts = match read_binary(bytes) {
        Ok(f) => f,
        Err(e) => return vec![format!("binaries/{folder}: {e}")],
    };
    let mut problems = vec![];
    // The two standards' folder names differ: whichever names `folder`.
    let mut wanted = folder_platforms(folder, false);
    if wanted.is_empty() {
        wanted = folder_platforms(folder, true);
    }
    let Some(first) = wanted.first() else {
        return vec![format!("binaries/{folder}: no platform of this name")];
    };
    if facts.format != first.format {
        let kind = |f: BinaryFormat| match f {
            BinaryFormat::Elf => "an ELF",
            BinaryFormat::Pe => "a PE",
            BinaryFormat::MachO => "a Mach-O",
            _ => "another",
        };
        problems.push(format!(
            "binaries/{folder}: {} binary, where {folder} holds {} one",
            kind(facts.format),
            kind(first.format)
        ));
        return problems;
    }
    let archs: Vec<Architecture> = facts.slices.iter().map(|s| s.architecture).collect();
    let fits = match folder {
        "darwin64" => {
            !archs.is_empty()
                && archs
                    .iter()
                    .all(|a| wanted.iter().any(|w| w.architecture == *a))
        }
        _ => archs == [first.architecture],
    };
    if !fits {
        problems.push(format!(
            "binaries/{folder}: architectures {archs:?}, where {folder} holds {:?}",
            wanted.iter().map(|w| w.architecture).collect::<Vec<_>>()
        ));
    }
    for slice in &facts.slices {
        let platform = wanted
            .iter()
            .find(|w| w.architecture == slice.architecture)
            .unwrap_or(first);
        let foreign: Vec<&String> = slice
            .libraries
            .iter()
            .filter(|l| !is_system_library(platform, l))
            .collect();
        if !foreign.is_empty() {
            problems.push(format!(
                "binaries/{folder} ({:?}): loads libraries that are not the system's: {foreign:?}",
                slice.architecture
            ));
        }
        if let Some(expected) = expected.and_then(|e| e.slices.first()) {
            if slice.exports != expected.exports {
                let only = |a: &std::collections::BTreeSet<String>,
                            b: &std::collections::BTreeSet<String>| {
                    a.difference(b).cloned().collect::<Vec<_>>()
                };
                problems.push(format!(
                    "binaries/{folder} ({:?}): exports differ from the Linux binary's: missing {:?}, extra {:?}",
                    slice.architecture,
                    only(&expected.exports, &slice.exports),
                    only(&slice.exports, &expected.exports)
                ));
            }
        }
        if platform.format == BinaryFormat::MachO {
            if slice.minimum_os.as_deref() != Some(MACOS_MINIMUM) {
                problems.push(format!(
                    "binaries/{folder} ({:?}): minimum macOS {:?}, where the exporter builds for {MACOS_MINIMUM}",
                    slice.architecture, slice.minimum_os
                ));
            }
            if slice.architecture == Architecture::Aarch64 && !slice.signed {
                problems.push(format!(
                    "binaries/{folder} (arm64): no code signature, and Apple silicon loads no \
                     unsigned code"
                ));
            }
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_are_read_in_the_archives_order_and_mistakes_named() {
        let p = parse_list("aarch64-darwin,x86_64-linux").unwrap();
        assert_eq!(names(p), "x86_64-linux, aarch64-darwin");
        assert_eq!(parse_list("all").unwrap().len(), 5);
        let e = parse_list("x86_64-linux,arm64-darwin").unwrap_err();
        assert!(
            e.contains("'arm64-darwin'") && e.contains("aarch64-darwin"),
            "{e}"
        );
        let e = parse_list("aarch64-linux").unwrap_err();
        assert!(e.contains("x86_64-linux is always built"), "{e}");
    }

    #[test]
    fn darwin64_is_universal_only_when_both_macs_are_built() {
        let t = &Binaries {
            target_dir: "/t".into(),
            profile: FMU_PROFILE.into(),
        };
        let both = parse_list("all").unwrap();
        let f = fmi2_folders(&both, t, "m");
        let names: Vec<&str> = f.iter().map(|f| f.name).collect();
        assert_eq!(names, ["linux64", "win64", "darwin64"]);
        assert_eq!(
            f[2].built,
            [
                Path::new("/t/x86_64-apple-darwin/fmu-release/libm.dylib"),
                Path::new("/t/aarch64-apple-darwin/fmu-release/libm.dylib")
            ]
        );
        let one = parse_list("x86_64-linux,aarch64-darwin").unwrap();
        let f = fmi2_folders(&one, t, "m");
        assert_eq!(
            f[1].built,
            [Path::new("/t/aarch64-apple-darwin/fmu-release/libm.dylib")]
        );
        assert_eq!(
            PLATFORMS[1].built(t, "m"),
            Path::new("/t/aarch64-unknown-linux-gnu/fmu-release/libm.so")
        );
        assert_eq!(
            PLATFORMS[2].built(t, "m"),
            Path::new("/t/x86_64-pc-windows-gnu/fmu-release/m.dll")
        );
    }

    #[test]
    fn the_fmus_profile_is_the_workspaces_fmu_release_where_it_declares_one() {
        let dir = tempfile::tempdir().unwrap();
        let manifest = dir.path().join("Cargo.toml");
        let profile = |text: &str| {
            std::fs::write(&manifest, text).unwrap();
            Binaries::of_workspace(&manifest, "/t".into()).map(|b| b.profile)
        };
        let package = "[package]\nname = \"m\"\nversion = \"0.1.0\"\n";
        assert_eq!(
            profile(&format!(
                "{package}[profile.fmu-release]\ninherits = \"release\"\nlto = \"fat\"\n"
            )),
            Ok(FMU_PROFILE.to_string())
        );
        // A crate written before the template declared the profile keeps `release`.
        assert_eq!(
            profile(&format!("{package}[profile.release]\nlto = \"fat\"\n")),
            Ok("release".to_string())
        );
        assert_eq!(profile(package), Ok("release".to_string()));
        let e = profile("[package\n").unwrap_err();
        assert!(e.starts_with(&manifest.display().to_string()), "{e}");
        let missing = dir.path().join("none").join("Cargo.toml");
        let e = Binaries::of_workspace(&missing, "/t".into()).unwrap_err();
        assert!(e.contains("none"), "{e}");
    }

    #[test]
    fn the_pins_are_the_ones_the_toolchain_script_installs() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scripts/toolchains.sh");
        let script = std::fs::read_to_string(path).unwrap();
        assert!(
            script.contains(&format!("pins=\"{ZIG_PINS}\"")),
            "scripts/toolchains.sh installs other versions than ZIG_PINS ({ZIG_PINS})"
        );
    }

    #[test]
    fn what_is_no_binary_is_named() {
        let p = check_binary("aarch64-linux", b"not an ELF", None);
        assert!(
            p[0].starts_with("binaries/aarch64-linux: not a shared library"),
            "{p:?}"
        );
        let p = check_binary("sparc-solaris", b"x", None);
        assert_eq!(p.len(), 1, "{p:?}");
    }
}
