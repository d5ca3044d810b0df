//! The profile of a library's first run (x86_64 Linux): the order in which a run through
//! fmu-host first enters each of the library's functions.
//!
//! Every function of the library (its symbol table, kept in the profile link) gets a breakpoint
//! (`int3`) on its first byte; the SIGTRAP handler records the function, puts the byte back and
//! resumes there, so each function traps once and the run is otherwise the library's own. The
//! run is what a host does first: fmu-host's simulation of a few communication steps of the
//! default experiment in Co-Simulation and in Model Exchange, of the FMI 2.0 archive and then of
//! the FMI 3.0 one. This child process does nothing else and ends when the order is written.

use fmu_host::simulation::{simulate2, simulate3, Settings};
use fmu_host::Interface;
use object::{Object, ObjectSection, ObjectSymbol, SymbolKind};
use std::path::Path;
use std::sync::atomic::{AtomicPtr, AtomicU32, Ordering};

/// The breakpoints: absolute addresses (sorted), the byte each replaced, and when each was hit.
struct Breakpoints {
    addresses: Vec<usize>,
    /// The function (index into the symbol list) of each address.
    function: Vec<usize>,
    original: Vec<u8>,
    /// 0: not hit; else the order of its first hit, from 1.
    hit: Vec<AtomicU32>,
    hits: AtomicU32,
}

static BREAKPOINTS: AtomicPtr<Breakpoints> = AtomicPtr::new(std::ptr::null_mut());

const INT3: u8 = 0xcc;

/// The child process's work: `args` are the FMI 2.0 archive, the FMI 3.0 archive and the library
/// they carry (with its symbols); the order goes to `order`, one symbol a line.
pub fn run(order: &Path, args: &[String]) -> Result<(), String> {
    let [archive2, archive3, library] = args else {
        return Err("the profile takes two archives and a library".into());
    };
    // The library is read once for its functions and the stamp, both before the run.
    let bytes = std::fs::read(library).map_err(|e| format!("{library}: {e}"))?;
    let file = object::File::parse(&*bytes).map_err(|e| format!("{library}: {e}"))?;
    let functions = functions(&file, library)?;
    let stamp = stamp_symbol(&file, &bytes, library)?;
    let fmu2 = fmu_host::Fmu::load(archive2).map_err(|e| format!("{archive2}: {e}"))?;
    let fmu3 = fmu_host::fmi3::Fmu::load(archive3).map_err(|e| format!("{archive3}: {e}"))?;
    let loaded = [
        fmu2.binary_path(Interface::CoSimulation)
            .map_err(|e| e.to_string())?,
        fmu3.binary_path(Interface::CoSimulation)
            .map_err(|e| e.to_string())?,
    ];
    let mut addresses = vec![];
    for path in loaded {
        let base = base_of(path)?;
        addresses.extend(
            functions
                .iter()
                .enumerate()
                .map(|(k, f)| (base + f.address, k)),
        );
    }
    addresses.sort_unstable();
    arm(addresses, &loaded)?;
    let few_steps = |start: Option<f64>, step: Option<f64>| {
        let step = step.unwrap_or(1e-3);
        Settings {
            stop_time: Some(start.unwrap_or(0.0) + 10.0 * step),
            output_interval: Some(step),
            ..Settings::default()
        }
    };
    let e2 = fmu2
        .description()
        .default_experiment
        .clone()
        .unwrap_or_default();
    let e3 = fmu3
        .description()
        .default_experiment
        .clone()
        .unwrap_or_default();
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let settings = Settings {
            interface: Some(interface),
            ..few_steps(e2.start_time, e2.step_size)
        };
        simulate2(&fmu2, settings).map_err(|e| format!("FMI 2.0 {interface:?}: {e}"))?;
    }
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let settings = Settings {
            interface: Some(interface),
            ..few_steps(e3.start_time, e3.step_size)
        };
        simulate3(&fmu3, settings).map_err(|e| format!("FMI 3.0 {interface:?}: {e}"))?;
    }
    let hits = disarm();
    // The stamp first in its section: fmi2Instantiate reads it before anything else there, and
    // at the start of the read-only data it shares the kernel's 64 KiB window with the dynamic
    // relocations, which the loader has read by then; where it was linked, 40 KiB further on,
    // its read cost the first instantiate a page fault of its own (some 4 us).
    let mut text = format!("{stamp}\n");
    for k in hits {
        for name in &functions[k].names {
            text.push_str(name);
            text.push('\n');
        }
    }
    std::fs::write(order, text).map_err(|e| format!("{}: {e}", order.display()))
}

/// One function of the library: its address (from the library's load address) and every name
/// the symbol table gives that address.
struct Function {
    address: usize,
    names: Vec<String>,
}

/// The functions in the code section of the library `file` (read from `library`), one entry per
/// address.
fn functions(file: &object::File<'_>, library: &str) -> Result<Vec<Function>, String> {
    let text = file
        .section_by_name(".text")
        .ok_or_else(|| format!("{library} has no .text section"))?;
    let code = text.address()..text.address() + text.size();
    let mut by_address = std::collections::BTreeMap::<u64, Vec<String>>::new();
    for s in file.symbols() {
        if s.kind() == SymbolKind::Text && s.size() > 0 && code.contains(&s.address()) {
            if let Ok(name) = s.name() {
                by_address
                    .entry(s.address())
                    .or_default()
                    .push(name.to_string());
            }
        }
    }
    if by_address.is_empty() {
        return Err(format!("{library} has no function symbols"));
    }
    Ok(by_address
        .into_iter()
        .map(|(address, mut names)| {
            names.sort();
            Function {
                address: address as usize,
                names,
            }
        })
        .collect())
}

/// The name of the symbol of fmu-export's identity stamp ([`crate::stamp`] finds it by its
/// marker) in the library `file`, parsed from `bytes` (read from `library`).
fn stamp_symbol(file: &object::File<'_>, bytes: &[u8], library: &str) -> Result<String, String> {
    let offset = crate::stamp::find(bytes)? as u64;
    let address = file
        .sections()
        .find_map(|s| {
            let (start, size) = s.file_range()?;
            (start..start + size)
                .contains(&offset)
                .then(|| s.address() + offset - start)
        })
        .ok_or_else(|| format!("{library}: the stamp lies in no section"))?;
    file.symbols()
        .find(|s| s.kind() == SymbolKind::Data && s.address() == address)
        .and_then(|s| s.name().ok().map(str::to_string))
        .ok_or_else(|| format!("{library}: no symbol names the stamp"))
}

/// One mapping of a file into this process, as /proc/self/maps lists it.
struct Mapping {
    start: usize,
    end: usize,
    executable: bool,
    /// Its offset in the file.
    offset: usize,
}

/// The mappings of the file at `path` in this process.
fn mappings(path: &Path) -> Result<Vec<Mapping>, String> {
    let path = path
        .canonicalize()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let maps = std::fs::read_to_string("/proc/self/maps").map_err(|e| e.to_string())?;
    let hex = |t: &str| usize::from_str_radix(t, 16).ok();
    Ok(maps
        .lines()
        .filter(|l| l.ends_with(&*path.to_string_lossy()))
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            let (start, end) = f.next()?.split_once('-')?;
            let perms = f.next()?;
            Some(Mapping {
                start: hex(start)?,
                end: hex(end)?,
                executable: perms.contains('x'),
                offset: hex(f.next()?)?,
            })
        })
        .collect())
}

/// Where the library at `path` is loaded: the start of its mapping at file offset 0.
fn base_of(path: &Path) -> Result<usize, String> {
    mappings(path)?
        .iter()
        .find(|m| m.offset == 0)
        .map(|m| m.start)
        .ok_or_else(|| format!("{} is not mapped", path.display()))
}

/// Makes the libraries' code writable, puts a breakpoint at each function and installs the
/// handler.
fn arm(sorted: Vec<(usize, usize)>, libraries: &[&Path]) -> Result<(), String> {
    let n = sorted.len();
    let mut original = Vec::with_capacity(n);
    for region in executable_regions(libraries)? {
        // SAFETY: the region is a mapping of this process (from /proc/self/maps) holding the
        // traced libraries' code; adding write access changes no byte, and nothing but this
        // process's one thread runs in it.
        let rc = unsafe {
            libc::mprotect(
                region.0 as *mut libc::c_void,
                region.1 - region.0,
                libc::PROT_READ | libc::PROT_WRITE | libc::PROT_EXEC,
            )
        };
        if rc != 0 {
            return Err(format!(
                "mprotect of the code for the profile: {}",
                std::io::Error::last_os_error()
            ));
        }
    }
    for &(address, _) in &sorted {
        // SAFETY: each address is a function's first byte in a mapping just made writable.
        unsafe {
            original.push(std::ptr::read_volatile(address as *const u8));
        }
    }
    let table = Box::new(Breakpoints {
        addresses: sorted.iter().map(|a| a.0).collect(),
        function: sorted.iter().map(|a| a.1).collect(),
        original,
        hit: (0..n).map(|_| AtomicU32::new(0)).collect(),
        hits: AtomicU32::new(0),
    });
    BREAKPOINTS.store(Box::into_raw(table), Ordering::Release);
    // SAFETY: a zeroed sigaction is valid; the handler has the SA_SIGINFO signature and only
    // touches the leaked table and the interrupted context.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_trap as *const () as usize;
        action.sa_flags = libc::SA_SIGINFO;
        libc::sigemptyset(&mut action.sa_mask);
        if libc::sigaction(libc::SIGTRAP, &action, std::ptr::null_mut()) != 0 {
            return Err("cannot install the profile's SIGTRAP handler".into());
        }
    }
    for &(address, _) in &sorted {
        // SAFETY: as above; the byte is put back by the handler before the function runs.
        unsafe { std::ptr::write_volatile(address as *mut u8, INT3) };
    }
    Ok(())
}

/// The executable mappings of the `libraries` in this process.
fn executable_regions(libraries: &[&Path]) -> Result<Vec<(usize, usize)>, String> {
    let mut regions = vec![];
    for library in libraries {
        regions.extend(
            mappings(library)?
                .into_iter()
                .filter(|m| m.executable)
                .map(|m| (m.start, m.end)),
        );
    }
    Ok(regions)
}

/// The functions hit, in the order of their first hit; the breakpoints not hit are put back.
fn disarm() -> Vec<usize> {
    let table = BREAKPOINTS.load(Ordering::Acquire);
    // SAFETY: `arm` leaked the table; it lives to the end of the process.
    let table = unsafe { &*table };
    let mut hits: Vec<(u32, usize)> = vec![];
    for (i, h) in table.hit.iter().enumerate() {
        match h.load(Ordering::Acquire) {
            0 => {
                // SAFETY: the breakpoint is still in place in the writable code.
                unsafe {
                    std::ptr::write_volatile(table.addresses[i] as *mut u8, table.original[i]);
                }
            }
            order => hits.push((order, table.function[i])),
        }
    }
    hits.sort_unstable();
    let mut seen = std::collections::HashSet::new();
    hits.into_iter()
        .map(|h| h.1)
        .filter(|&k| seen.insert(k))
        .collect()
}

extern "C" fn on_trap(_: libc::c_int, _: *mut libc::siginfo_t, context: *mut libc::c_void) {
    let table = BREAKPOINTS.load(Ordering::Acquire);
    if table.is_null() || context.is_null() {
        // SAFETY: abort is async-signal-safe.
        unsafe { libc::abort() };
    }
    // SAFETY: the kernel passes the interrupted thread's ucontext_t to an SA_SIGINFO handler;
    // the table was leaked by `arm` and is never freed.
    unsafe {
        let context = &mut *(context as *mut libc::ucontext_t);
        let table = &*table;
        let rip = &mut context.uc_mcontext.gregs[libc::REG_RIP as usize];
        let at = (*rip as usize).wrapping_sub(1);
        match table.addresses.binary_search(&at) {
            Ok(i) => {
                std::ptr::write_volatile(at as *mut u8, table.original[i]);
                let order = table.hits.fetch_add(1, Ordering::AcqRel) + 1;
                table.hit[i].store(order, Ordering::Release);
                *rip = at as libc::greg_t;
            }
            // Not a breakpoint of ours: a trap the run itself raised.
            Err(_) => libc::abort(),
        }
    }
}
