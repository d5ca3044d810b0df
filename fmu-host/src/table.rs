//! The function table of a loaded binary, written once for both standards: each function looked
//! up by name, a missing one either an error (when the binary's interfaces require it) or a stub.

use std::ffi::{c_char, c_int, c_void};

/// What a function the binary lacks returns: the Error status (3 in FMI 2.0 and FMI 3.0), NULL,
/// or nothing.
pub(crate) trait Missing {
    fn missing() -> Self;
}

impl Missing for c_int {
    fn missing() -> Self {
        3
    }
}

impl Missing for *mut c_void {
    fn missing() -> Self {
        std::ptr::null_mut()
    }
}

impl Missing for *const c_char {
    fn missing() -> Self {
        std::ptr::null()
    }
}

macro_rules! missing {
    () => {
        ()
    };
    ($ret:ty) => {
        <$ret as $crate::table::Missing>::missing()
    };
}
pub(crate) use missing;

/// `function_table! { Api, "FMI 2.0"; group { name: fn(args) -> ret; ... } ... }` declares the
/// table `Api`, its stubs and `Api::load`; `load` fails on a missing function of a group that the
/// caller names as required.
macro_rules! function_table {
    ($api:ident, $standard:literal; $($group:ident { $($name:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)* })*) => {
        #[doc = concat!("Every ", $standard, " function of a binary. A function that the binary's")]
        /// interfaces do not require and that it does not export is a stub returning the Error
        /// status (or NULL), so every entry can be called; [`Self::exports`] tells which are the
        /// binary's own.
        #[allow(non_snake_case, missing_docs)]
        #[derive(Clone, Copy)]
        pub struct $api {
            $($(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*)*
            exported: u128,
        }

        #[allow(non_snake_case)]
        mod stubs {
            use super::*;
            $($(pub(super) unsafe extern "C" fn $name($(_: $arg),*) $(-> $ret)? {
                $crate::table::missing!($($ret)?)
            })*)*
        }

        const NAMES: &[&str] = &[$($(stringify!($name),)*)*];

        impl $api {
            /// Looks every function up; one of a group that `required` names and that the binary
            /// lacks is an error naming it.
            ///
            /// # Safety
            #[doc = concat!("The library is an ", $standard, " binary: the functions it exports")]
            /// have the standard's signatures.
            pub(crate) unsafe fn load(
                lib: &libloading::Library,
                path: &std::path::Path,
                required: &[&str],
            ) -> Result<$api, $crate::Error> {
                let mut exported = 0u128;
                let mut index = 0;
                Ok($api {
                    $($($name: {
                        let name = concat!(stringify!($name), "\0").as_bytes();
                        // SAFETY: by this function's contract the symbol has this signature.
                        let found: Result<libloading::Symbol<unsafe extern "C" fn($($arg),*) $(-> $ret)?>, _> =
                            unsafe { lib.get(name) };
                        index += 1;
                        match found {
                            Ok(symbol) => {
                                exported |= 1 << (index - 1);
                                *symbol
                            }
                            Err(_) if required.contains(&stringify!($group)) => {
                                return Err($crate::Error::MissingFunction {
                                    path: path.to_path_buf(),
                                    function: stringify!($name),
                                })
                            }
                            Err(_) => stubs::$name,
                        }
                    },)*)*
                    exported,
                })
            }

            /// Whether the binary exports `function` itself (not a stub).
            pub fn exports(&self, function: &str) -> bool {
                NAMES
                    .iter()
                    .position(|n| *n == function)
                    .is_some_and(|i| self.exported & (1 << i) != 0)
            }
        }
    };
}
pub(crate) use function_table;
