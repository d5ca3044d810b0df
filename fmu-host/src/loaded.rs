//! What both standards' FMUs hold once loaded: the unpacked folder, the binary of each interface
//! with its function table, and the host's variable checks.

use crate::archive::{self, Unpacked};
use crate::variables::Variables;
use crate::{Error, Interface};
use std::path::{Path, PathBuf};

/// A loaded binary and its function table.
pub(crate) struct Binary<A> {
    pub(crate) path: PathBuf,
    pub(crate) api: A,
    // Dropped after every instance (they borrow the FMU), so the functions stay mapped.
    _library: libloading::Library,
}

/// An unpacked FMU with the binaries of its interfaces loaded.
pub(crate) struct Loaded<A> {
    model: String,
    co_simulation: Option<usize>,
    model_exchange: Option<usize>,
    scheduled_execution: Option<usize>,
    binaries: Vec<Binary<A>>,
    pub(crate) variables: Variables,
    pub(crate) unpacked: Unpacked,
}

/// Looks a binary's functions up, requiring the named groups.
pub(crate) type TableLoader<A> =
    unsafe fn(&libloading::Library, &Path, &[&str]) -> Result<A, Error>;

impl<A> Loaded<A> {
    /// Loads the binaries of the interfaces whose model identifiers are given, in the order
    /// Co-Simulation, Model Exchange, Scheduled Execution (one library for those that name the
    /// same, required to have every function of each). `table` must be the standard's own table
    /// loader.
    pub(crate) fn new(
        unpacked: Unpacked,
        identifiers: [Option<&str>; 3],
        fmi3: bool,
        table: TableLoader<A>,
        variables: Variables,
        description: &Path,
    ) -> Result<Loaded<A>, Error> {
        const GROUPS: [&str; 3] = ["cs", "me", "se"];
        let mut binaries = vec![];
        let mut slots = [None; 3];
        for k in 0..3 {
            let Some(id) = identifiers[k] else { continue };
            if let Some(j) = (0..k).find(|&j| identifiers[j] == Some(id)) {
                slots[k] = slots[j];
                continue;
            }
            let mut required = vec!["common"];
            required.extend(
                (k..3)
                    .filter(|&j| identifiers[j] == Some(id))
                    .map(|j| GROUPS[j]),
            );
            let path = archive::binary_path(unpacked.path(), id, fmi3)?;
            let library = archive::load_library(&path)?;
            // SAFETY: `table` is the loader of the standard the model description declares, and
            // a binary of that standard exports its functions with the standard's signatures.
            let api = unsafe { table(&library, &path, &required) }?;
            binaries.push(Binary {
                path,
                api,
                _library: library,
            });
            slots[k] = Some(binaries.len() - 1);
        }
        if slots.iter().all(Option::is_none) {
            return Err(Error::Description {
                path: description.to_path_buf(),
                reason: if fmi3 {
                    "declares no CoSimulation, ModelExchange or ScheduledExecution (nothing to \
                     instantiate)"
                } else {
                    "declares neither CoSimulation nor ModelExchange (nothing to instantiate)"
                }
                .into(),
            });
        }
        let [co_simulation, model_exchange, scheduled_execution] = slots;
        Ok(Loaded {
            model: variables.model().to_string(),
            co_simulation,
            model_exchange,
            scheduled_execution,
            binaries,
            variables,
            unpacked,
        })
    }

    /// The binary of an interface.
    pub(crate) fn binary(&self, interface: Interface) -> Result<&Binary<A>, Error> {
        let index = match interface {
            Interface::CoSimulation => self.co_simulation,
            Interface::ModelExchange => self.model_exchange,
            Interface::ScheduledExecution => self.scheduled_execution,
        };
        index
            .map(|i| &self.binaries[i])
            .ok_or_else(|| Error::NoInterface {
                model: self.model.clone(),
                interface: interface.name(),
            })
    }
}

/// Ends the process with `code` once standard output and standard error are flushed, without
/// running the exit-time finalizers of the libraries still mapped: what a host program calls last,
/// after every instance and [`Fmu`](crate::Fmu) is dropped (so every instance was freed and every
/// unpacked folder removed).
///
/// Why: an FMU's library that the dynamic loader keeps mapped after it is closed (C++ unique
/// symbols or an embedded interpreter mark it so) runs its finalizers when the process exits,
/// and some are broken. pythonfmu3's binaries read, in their ELF destructor, memory their own C++
/// static destructors freed a moment before (found with valgrind); glibc then aborts the process
/// now and then, after a run that succeeded. None of this project's FMUs needs its finalizers run
/// at exit, and a host's results are all written by then, so skipping them costs nothing.
pub fn exit_skipping_finalizers(code: u8) -> ! {
    use std::io::Write;
    // Nothing is left to report a failed flush to: the streams are what failed.
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    extern "C" {
        fn _exit(status: std::ffi::c_int) -> !;
    }
    // SAFETY: `_exit` is the C library's (POSIX; the Windows C runtime has it under the same name)
    // and takes any int; it ends the process at once, so nothing of Rust's runs after it and no
    // destructor of this program is skipped that frees anything but the process's own memory.
    unsafe { _exit(std::ffi::c_int::from(code)) }
}
