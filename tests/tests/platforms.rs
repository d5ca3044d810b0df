//! The binaries this machine cannot run, read with goblin (not with the `object` crate that
//! `cargo fmu check` uses, so that the check is not its own measure): every FMU's aarch64 Linux
//! library and its macOS ones, against its x86_64 Linux library.
//!
//! - each binary is of its folder's format and architecture; FMI 2.0's darwin64 is a universal
//!   binary whose two slices are, byte for byte, FMI 3.0's x86_64-darwin and aarch64-darwin;
//! - each exports exactly the fmi2* and fmi3* functions of the Linux library;
//! - each loads only the system's libraries (macOS: libSystem; aarch64 Linux: the C library's);
//! - each Mach-O declares macOS 11.0 as its minimum, and the arm64 ones carry a code signature
//!   (Apple silicon runs no unsigned code).
//!
//! These binaries are built and checked here, never run: no Mach-O runs on Linux; the aarch64
//! Linux ones run under qemu-user in tests/python/test_aarch64.py.
//!
//! The x86_64 Linux library's layout is read here too: the code of a host's first run comes
//! first (cargo fmu's ordered link, cargo-fmu/src/link_order.rs).

use fmu_host_tests::{fmu_dir, ALL_FMUS};
use goblin::mach::{load_command::CommandVariant, Mach, MachO};
use std::collections::BTreeSet;
use std::io::Read;

/// A member of an archive, if it is there.
fn member(archive: &str, name: &str) -> Option<Vec<u8>> {
    let file = std::fs::File::open(fmu_dir().join(archive))
        .unwrap_or_else(|e| panic!("{archive}: {e} (build the FMUs first)"));
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    let mut entry = zip.by_name(name).ok()?;
    let mut bytes = vec![];
    entry.read_to_end(&mut bytes).expect("readable");
    Some(bytes)
}

/// Whether the FMUs must carry every platform (CI), else a build without zig is let pass.
fn required() -> bool {
    std::env::var("FMU_REQUIRE_PLATFORMS").as_deref() == Ok("1")
}

/// The FMI functions an ELF library defines in its dynamic symbol table.
fn elf_exports(elf: &goblin::elf::Elf<'_>) -> BTreeSet<String> {
    elf.dynsyms
        .iter()
        .filter(|s| s.st_shndx != 0 && s.st_bind() == goblin::elf::sym::STB_GLOBAL)
        .filter_map(|s| elf.dynstrtab.get_at(s.st_name))
        .filter(|n| n.starts_with("fmi2") || n.starts_with("fmi3"))
        .map(str::to_string)
        .collect()
}

/// The FMI functions a Mach-O exports (its export trie), without the leading underscore.
fn macho_exports(macho: &MachO<'_>) -> BTreeSet<String> {
    macho
        .exports()
        .expect("the export trie reads")
        .into_iter()
        .filter_map(|e| e.name.strip_prefix('_').map(str::to_string))
        .filter(|n| n.starts_with("fmi2") || n.starts_with("fmi3"))
        .collect()
}

/// Checks one thin Mach-O slice of `cpu` against the Linux exports.
fn check_macho(what: &str, macho: &MachO<'_>, cpu: u32, linux: &BTreeSet<String>) {
    assert_eq!(macho.header.cputype, cpu, "{what}: CPU type");
    assert_eq!(
        macho.header.filetype,
        goblin::mach::header::MH_DYLIB,
        "{what}: a dynamic library"
    );
    assert_eq!(&macho_exports(macho), linux, "{what}: exports");
    // goblin lists the library itself first: "self", or its install name (LC_ID_DYLIB; the
    // linker's output path, as rustc leaves it for a cdylib).
    let loads: Vec<&str> = macho
        .libs
        .iter()
        .copied()
        .filter(|l| *l != "self" && Some(*l) != macho.name)
        .collect();
    assert_eq!(loads, ["/usr/lib/libSystem.B.dylib"], "{what}: libraries");
    let mut minimum = None;
    let mut signed = false;
    for c in &macho.load_commands {
        match c.command {
            CommandVariant::BuildVersion(b) => minimum = Some(b.minos),
            CommandVariant::VersionMinMacosx(v) => minimum = Some(v.version),
            CommandVariant::CodeSignature(_) => signed = true,
            _ => {}
        }
    }
    // 11.0.0, as X.Y.Z in nibbles xxxx.yy.zz.
    assert_eq!(minimum, Some(11 << 16), "{what}: minimum macOS 11.0");
    if cpu == goblin::mach::cputype::CPU_TYPE_ARM64 {
        assert!(signed, "{what}: an arm64 library carries a code signature");
    }
}

#[test]
fn every_binary_this_machine_cannot_run_is_of_its_platform_and_exports_what_linux_does() {
    use goblin::mach::cputype::{CPU_TYPE_ARM64, CPU_TYPE_X86_64};
    for name in ALL_FMUS {
        let fmi3 = format!("fmi3/{name}.fmu");
        let fmi2 = format!("{name}.fmu");
        let linux = member(&fmi3, &format!("binaries/x86_64-linux/{name}.so")).expect("Linux");
        let linux = elf_exports(&goblin::elf::Elf::parse(&linux).expect("an ELF"));
        assert!(linux.len() > 100, "{name}: {} FMI functions", linux.len());
        let Some(aarch64) = member(&fmi3, &format!("binaries/aarch64-linux/{name}.so")) else {
            assert!(
                !required(),
                "{name}: no aarch64-linux binary (FMU_REQUIRE_PLATFORMS=1)"
            );
            eprintln!("{name}: built without zig, no aarch64 Linux or macOS binaries to read");
            continue;
        };
        let elf = goblin::elf::Elf::parse(&aarch64).expect("an ELF");
        assert_eq!(
            elf.header.e_machine,
            goblin::elf::header::EM_AARCH64,
            "{name}"
        );
        assert_eq!(elf_exports(&elf), linux, "{name}: aarch64-linux exports");
        let system = [
            "libc.so.6",
            "libm.so.6",
            "libdl.so.2",
            "libpthread.so.0",
            "libgcc_s.so.1",
            "ld-linux-aarch64.so.1",
        ];
        assert!(
            elf.libraries.iter().all(|l| system.contains(l)),
            "{name}: aarch64-linux loads {:?}",
            elf.libraries
        );
        let mut thin = vec![];
        for (folder, cpu) in [
            ("x86_64-darwin", CPU_TYPE_X86_64),
            ("aarch64-darwin", CPU_TYPE_ARM64),
        ] {
            let bytes = member(&fmi3, &format!("binaries/{folder}/{name}.dylib"))
                .unwrap_or_else(|| panic!("{name}: no {folder}"));
            let Mach::Binary(macho) = Mach::parse(&bytes).expect("a Mach-O") else {
                panic!("{name}: {folder} holds a universal binary, where one architecture belongs");
            };
            check_macho(&format!("{name} {folder}"), &macho, cpu, &linux);
            thin.push((cpu, bytes.clone()));
        }
        let universal = member(&fmi2, &format!("binaries/darwin64/{name}.dylib"))
            .unwrap_or_else(|| panic!("{name}.fmu: no darwin64"));
        let Mach::Fat(fat) = Mach::parse(&universal).expect("a Mach-O") else {
            panic!("{name}: darwin64 holds a thin binary, where the universal one belongs");
        };
        let arches = fat.arches().expect("the fat header reads");
        assert_eq!(arches.len(), 2, "{name}: darwin64's architectures");
        for (cpu, bytes) in &thin {
            let slice = arches
                .iter()
                .find(|a| a.cputype == *cpu)
                .unwrap_or_else(|| panic!("{name}: darwin64 lacks CPU type {cpu:#x}"));
            assert!(
                slice.slice(&universal) == bytes.as_slice(),
                "{name}: darwin64's slice of CPU type {cpu:#x} is FMI 3.0's binary"
            );
        }
    }
}

/// The functions of a host's first Co-Simulation run, as fmpy calls them.
const FIRST_RUN: [&str; 8] = [
    "fmi2Instantiate",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2DoStep",
    "fmi2GetReal",
    "fmi2Terminate",
    "fmi2FreeInstance",
];

/// Functions no first run calls, of either interface.
const NOT_RUN: [&str; 8] = [
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2SetDebugLogging",
    "fmi2Reset",
    "fmi2CancelStep",
    "fmi2GetDirectionalDerivative",
];

/// fmi2Instantiate's first read of the library's data is the identity stamp: first in the
/// read-only data, it lies in the kernel's 64 KiB window of the dynamic relocations before it,
/// which the loader has read (and so mapped) already; linked where it fell, it cost the first
/// instantiate a page fault of its own.
#[test]
fn each_linux_librarys_identity_stamp_opens_its_read_only_data() {
    for name in ALL_FMUS {
        let bytes = linux_library(name);
        let elf = goblin::elf::Elf::parse(&bytes).expect("an ELF");
        let rodata = section(&elf, ".rodata");
        let marker = fmu_export::stamp::MARKER;
        let stamp = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .expect("the stamp's marker") as u64;
        assert_eq!(
            stamp,
            rodata.sh_offset,
            "{name}: the stamp lies {} bytes into .rodata, not at its start",
            stamp as i64 - rodata.sh_offset as i64
        );
        let relocations_end = elf
            .section_headers
            .iter()
            .filter(|h| {
                elf.shdr_strtab
                    .get_at(h.sh_name)
                    .is_some_and(|n| n.starts_with(".rela"))
            })
            .map(|h| h.sh_offset + h.sh_size)
            .max()
            .expect("dynamic relocations");
        assert_eq!(
            (relocations_end - 1) / WINDOW,
            stamp / WINDOW,
            "{name}: the stamp at {stamp:#x} is not in the 64 KiB window of the relocations' end \
             ({relocations_end:#x})"
        );
    }
}

/// What the kernel maps around a page fault in a file's mapping (fault_around_bytes).
const WINDOW: u64 = 64 * 1024;

/// The linux64 library of the packaged FMU `name`.
fn linux_library(name: &str) -> Vec<u8> {
    member(
        &format!("{name}.fmu"),
        &format!("binaries/linux64/{name}.so"),
    )
    .expect("a linux64 binary")
}

/// The section `name` of `elf`.
fn section<'a>(elf: &'a goblin::elf::Elf<'_>, name: &str) -> &'a goblin::elf::SectionHeader {
    elf.section_headers
        .iter()
        .find(|h| elf.shdr_strtab.get_at(h.sh_name) == Some(name))
        .unwrap_or_else(|| panic!("a {name} section"))
}

#[test]
fn each_linux_librarys_first_run_is_laid_out_together_at_the_start_of_its_code() {
    for name in ALL_FMUS {
        let bytes = linux_library(name);
        let elf = goblin::elf::Elf::parse(&bytes).expect("an ELF");
        let text = section(&elf, ".text");
        let address = |f: &str| {
            elf.dynsyms
                .iter()
                .find(|s| s.st_shndx != 0 && elf.dynstrtab.get_at(s.st_name) == Some(f))
                .unwrap_or_else(|| panic!("{name} exports {f}"))
                .st_value
        };
        let run: Vec<u64> = FIRST_RUN.iter().map(|f| address(f)).collect();
        let last = *run.iter().max().unwrap();
        let into = |a: u64| (a - text.sh_addr) / 1024;
        // A first run's code is some 50 KiB in a derived model, 190 KiB in the quarter car (its
        // instantiate reads the damper map, its step has the contacts): together, first. The
        // plain link had VanDerPol's fmi2Instantiate 260 KiB into its code.
        assert!(
            into(last) < 256 && into(*run.iter().min().unwrap()) < 16,
            "{name}: a first run's functions lie {} to {} KiB into the {} KiB of code",
            into(*run.iter().min().unwrap()),
            into(last),
            text.sh_size / 1024
        );
        for f in NOT_RUN {
            assert!(
                address(f) > last,
                "{name}: {f} ({} KiB into the code) lies among a first run's (up to {} KiB)",
                into(address(f)),
                into(last)
            );
        }
    }
}
