//! FMI 2.0 and FMI 3.0 modelDescription.xml ([`fmi3`] for the latter): the types ([`types`]), an XML writer and (with the feature `read`, on by default) reader ([`xml`]), the
//! standard's rules checked in code ([`rules`]), units in the Modelica/FMI syntax, parsed ([`units`]), and a GUID derived from the content ([`guid`]).
//! No physics and no FFI.
//!
//! ```
//! use model_description::{rules, units, xml};
//!
//! // An FMI 2.0 description whose output is missing from ModelStructure/Outputs.
//! let text = r#"<?xml version="1.0" encoding="UTF-8"?>
//! <fmiModelDescription fmiVersion="2.0" modelName="Lag" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}">
//!   <CoSimulation modelIdentifier="Lag"/>
//!   <ModelVariables>
//!     <ScalarVariable name="y" valueReference="0" causality="output"><Real/></ScalarVariable>
//!   </ModelVariables>
//!   <ModelStructure/>
//! </fmiModelDescription>"#;
//! let md = xml::from_xml(text).unwrap();
//! assert_eq!(md.model_variables.variables[0].name, "y");
//! // Each broken rule is named, with the variable: y is an output, and (calculated, by default)
//! // an initial unknown too.
//! let broken = rules::validate(&md).unwrap_err();
//! let rules: Vec<_> = broken.0.iter().map(|v| v.rule).collect();
//! assert_eq!(rules, [rules::Rule::Outputs, rules::Rule::InitialUnknowns], "{broken}");
//! assert!(broken.to_string().contains("variable 'y': index 1 is missing"), "{broken}");
//!
//! // Units in the Modelica/FMI syntax, to SI: 1 kW.h = 3.6e6 J = 3.6e6 kg.m2/s2.
//! let kwh = units::parse_unit("kW.h").unwrap();
//! assert_eq!(kwh.numerator / kwh.denominator, 3.6e6);
//! ```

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
