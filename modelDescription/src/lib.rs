//! FMI 2.0 and FMI 3.0 modelDescription.xml ([`fmi3`] for the latter): the types ([`types`]), an XML writer and (with the feature `read`, on by default) reader ([`xml`]), the
//! standard's rules checked in code ([`rules`]), units in the Modelica/FMI syntax, parsed ([`units`]), and a GUID derived from the content ([`guid`]).
//! No physics and no FFI.

pub mod annotations;
pub mod fmi3;
pub mod guid;
pub mod rules;
pub mod types;
pub mod units;
pub mod xml;

pub use guid::derive_guid;
pub use rules::{check, validate, Rule, Violation, Violations};
pub use types::*;
#[cfg(feature = "read")]
pub use xml::from_xml;
pub use xml::{to_xml, XmlError};

impl ModelDescription {
    /// The variable called `name`, with its 1-based index.
    pub fn variable(&self, name: &str) -> Option<(u32, &ScalarVariable)> {
        (1u32..)
            .zip(&self.model_variables.variables)
            .find(|(_, v)| v.name == name)
    }

    /// The value reference of the variable called `name`.
    pub fn value_reference(&self, name: &str) -> Option<u32> {
        self.variable(name).map(|(_, v)| v.value_reference)
    }
}

#[cfg(test)]
mod tests;
