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
    binaries: Vec<Binary<A>>,
    pub(crate) variables: Variables,
    pub(crate) unpacked: Unpacked,
}

/// Looks a binary's functions up, requiring the named groups.
pub(crate) type TableLoader<A> =
    unsafe fn(&libloading::Library, &Path, &[&str]) -> Result<A, Error>;

impl<A> Loaded<A> {
    /// Loads the binaries of the interfaces whose model identifiers are given (one library when
    /// both name the same). `table` must be the standard's own table loader.
    pub(crate) fn new(
        unpacked: Unpacked,
        co_simulation: Option<&str>,
        model_exchange: Option<&str>,
        fmi3: bool,
        table: TableLoader<A>,
        variables: Variables,
        description: &Path,
    ) -> Result<Loaded<A>, Error> {
        let mut binaries = vec![];
        let mut load = |id: &str, required: &[&str]| -> Result<usize, Error> {
            let path = archive::binary_path(unpacked.path(), id, fmi3)?;
            let library = archive::load_library(&path)?;
            // SAFETY: `table` is the loader of the standard the model description declares, and
            // a binary of that standard exports its functions with the standard's signatures.
            let api = unsafe { table(&library, &path, required) }?;
            binaries.push(Binary {
                path,
                api,
                _library: library,
            });
            Ok(binaries.len() - 1)
        };
        let (cs, me) = match (co_simulation, model_exchange) {
            (Some(c), Some(m)) if c == m => {
                let both = load(c, &["common", "cs", "me"])?;
                (Some(both), Some(both))
            }
            (c, m) => (
                c.map(|id| load(id, &["common", "cs"])).transpose()?,
                m.map(|id| load(id, &["common", "me"])).transpose()?,
            ),
        };
        if cs.is_none() && me.is_none() {
            return Err(Error::Description {
                path: description.to_path_buf(),
                reason: "declares neither CoSimulation nor ModelExchange (nothing to instantiate)"
                    .into(),
            });
        }
        Ok(Loaded {
            model: variables.model().to_string(),
            co_simulation: cs,
            model_exchange: me,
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
        };
        index
            .map(|i| &self.binaries[i])
            .ok_or_else(|| Error::NoInterface {
                model: self.model.clone(),
                interface: interface.name(),
            })
    }
}
