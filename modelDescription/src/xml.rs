//! Writing and reading modelDescription.xml.

use crate::types::ModelDescription;
use std::fmt;

/// The XML declaration every modelDescription.xml starts with.
pub const XML_DECLARATION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>"#;

/// Why XML could not be written or read.
#[derive(Debug, Clone, PartialEq)]
pub struct XmlError(pub String);

impl fmt::Display for XmlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "modelDescription.xml: {}", self.0)
    }
}

impl std::error::Error for XmlError {}

/// Serializes to indented XML with the declaration.
pub fn to_xml(md: &ModelDescription) -> Result<String, XmlError> {
    write_xml(md)
}

/// Parses modelDescription.xml.
#[cfg(feature = "read")]
pub fn from_xml(xml: &str) -> Result<ModelDescription, XmlError> {
    read_xml(xml)
}

/// A description of either standard as indented XML with the declaration.
pub(crate) fn write_xml<T: serde::Serialize>(md: &T) -> Result<String, XmlError> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser).map_err(|e| XmlError(e.to_string()))?;
    Ok(format!("{XML_DECLARATION}\n{body}\n"))
}

/// A description of either standard from its XML.
#[cfg(feature = "read")]
pub(crate) fn read_xml<T: serde::de::DeserializeOwned>(xml: &str) -> Result<T, XmlError> {
    quick_xml::de::from_str(xml).map_err(|e| XmlError(e.to_string()))
}
