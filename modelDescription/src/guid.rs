//! A GUID derived from the description itself, so that two builds of the same variable table agree
//! and any change to it gives a new GUID.

use crate::types::ModelDescription;
use crate::xml::{to_xml, XmlError};
use sha2::{Digest, Sha256};

/// The GUID of `md`: the first 128 bits of the SHA-256 of its XML with an empty `guid`, written as
/// `{8-4-4-4-12}` hex with the RFC 4122 version (8, name-based) and variant bits set.
pub fn derive_guid(md: &ModelDescription) -> Result<String, XmlError> {
    let mut blank = md.clone();
    blank.guid.clear();
    Ok(guid_of(&to_xml(&blank)?))
}

/// The name-based GUID of `text` (see [`derive_guid`]).
pub fn guid_of(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80;
    b[8] = (b[8] & 0x3f) | 0x80;
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
