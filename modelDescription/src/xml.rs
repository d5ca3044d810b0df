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
    Ok(crate::annotations::write(
        write_xml(md)?,
        &md.annotations,
        false,
    ))
}

/// Parses modelDescription.xml.
#[cfg(feature = "read")]
pub fn from_xml(xml: &str) -> Result<ModelDescription, XmlError> {
    let (annotations, rest) = crate::annotations::read(xml);
    let mut md: ModelDescription = read_xml(&rest)?;
    md.annotations = annotations;
    Ok(md)
}

/// A description of either standard as indented XML with the declaration.
pub(crate) fn write_xml<T: serde::Serialize>(md: &T) -> Result<String, XmlError> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser).map_err(|e| XmlError(e.to_string()))?;
    Ok(format!("{XML_DECLARATION}\n{body}\n"))
}

/// A description of either standard from its XML; an error names the line and the element the
/// reader had come to.
#[cfg(feature = "read")]
pub(crate) fn read_xml<T: serde::de::DeserializeOwned>(xml: &str) -> Result<T, XmlError> {
    let mut de = quick_xml::de::Deserializer::from_str(xml);
    T::deserialize(&mut de).map_err(|e| {
        let at = usize::try_from(de.get_ref().get_ref().buffer_position()).unwrap_or(usize::MAX);
        match element_at(xml, at) {
            Some((line, element)) => XmlError(format!("line {line}, {element}: {e}")),
            None => XmlError(e.to_string()),
        }
    })
}

/// The line of the last start tag that begins before byte `at`, and the tag with its name
/// attribute (`<UInt8 name="u">`), where there is one.
#[cfg(feature = "read")]
fn element_at(xml: &str, at: usize) -> Option<(usize, String)> {
    let before = xml.get(..at.min(xml.len()))?;
    let start = before.rmatch_indices('<').map(|(i, _)| i).find(|&i| {
        let next = xml.as_bytes().get(i + 1).copied();
        !matches!(next, Some(b'/' | b'?' | b'!'))
    })?;
    let tag: String = xml[start + 1..]
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != '>' && *c != '/')
        .collect();
    let end = xml[start..].find('>').map_or(xml.len(), |e| start + e);
    let name = xml[start..end]
        .split_once(" name=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map(|(name, _)| format!(" name=\"{name}\""))
        .unwrap_or_default();
    let line = xml[..start].matches('\n').count() + 1;
    Some((line, format!("<{tag}{name}>")))
}
