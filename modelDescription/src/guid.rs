//! A GUID derived from the description itself, so that two builds of the same variable table agree
//! and any change to it gives a new GUID.
//!
//! The digest is taken of the description's content as serde sees it, not of its XML: the same
//! content, written as a self-delimiting byte stream straight into SHA-256. An FMU derives its
//! GUID when a host first instantiates it, and the XML made that slow: for a two-state model the
//! digest of the XML took 31 us of the 40 us the whole description took (quick-xml checks every
//! name it writes), the digest of the content takes 9.

use crate::types::ModelDescription;
use crate::xml::XmlError;
use serde::ser::{self, Serialize};
use sha2::{Digest, Sha256};

/// The GUID of `md`: the first 128 bits of the SHA-256 of its content with an empty `guid` (see
/// [`content_digest`]), written as `{8-4-4-4-12}` hex with the RFC 4122 version (8, name-based)
/// and variant bits set.
pub fn derive_guid(md: &ModelDescription) -> Result<String, XmlError> {
    let mut blank = md.clone();
    blank.guid.clear();
    Ok(guid_of(content_digest(&blank)?))
}

/// The name-based GUID of a SHA-256 digest (see [`derive_guid`]).
pub fn guid_of(digest: [u8; 32]) -> String {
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

/// The SHA-256 of `value`'s content: every value serde's data model sees, each with a tag of its
/// kind, strings with their length, struct fields with their names, sequences and structs closed
/// by an end mark. Two values of one type have the same digest only if they serialize alike: a
/// field left out (`skip_serializing_if`) is told from another by its name, a string from two by
/// its length.
pub fn content_digest<T: Serialize + ?Sized>(value: &T) -> Result<[u8; 32], XmlError> {
    let mut content = Content(Sha256::new());
    value.serialize(&mut content)?;
    Ok(content.0.finalize().into())
}

/// The byte stream of [`content_digest`], fed to the hash as it is written.
struct Content(Sha256);

/// What each value of serde's data model is tagged with.
#[derive(Clone, Copy)]
enum Tag {
    Bool = 1,
    Signed,
    Unsigned,
    Float,
    Char,
    Str,
    Bytes,
    None,
    Some,
    Unit,
    UnitStruct,
    UnitVariant,
    NewtypeStruct,
    NewtypeVariant,
    Seq,
    Tuple,
    TupleStruct,
    TupleVariant,
    Map,
    Struct,
    StructVariant,
}

/// Marks an element of a sequence, map or struct (the end is marked by [`END`]).
const ITEM: u8 = 0xfe;
/// Closes a sequence, map or struct.
const END: u8 = 0xff;

impl Content {
    fn tag(&mut self, tag: Tag) {
        self.0.update([tag as u8]);
    }

    fn text(&mut self, s: &str) {
        self.0.update((s.len() as u64).to_le_bytes());
        self.0.update(s.as_bytes());
    }

    fn variant(&mut self, tag: Tag, name: &str, index: u32, variant: &str) {
        self.tag(tag);
        self.text(name);
        self.0.update(index.to_le_bytes());
        self.text(variant);
    }
}

impl ser::Error for XmlError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        XmlError(msg.to_string())
    }
}

/// Serializer methods that write their value as the wider type's (one integer tag, one float tag).
macro_rules! widened {
    ($($method:ident($t:ty) => $wider:ident;)*) => {
        $(fn $method(self, v: $t) -> Result<(), XmlError> {
            self.$wider(v.into())
        })*
    };
}

impl ser::Serializer for &mut Content {
    type Ok = ();
    type Error = XmlError;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, v: bool) -> Result<(), XmlError> {
        self.tag(Tag::Bool);
        self.0.update([v as u8]);
        Ok(())
    }
    widened! {
        serialize_i8(i8) => serialize_i128;
        serialize_i16(i16) => serialize_i128;
        serialize_i32(i32) => serialize_i128;
        serialize_i64(i64) => serialize_i128;
        serialize_u8(u8) => serialize_u128;
        serialize_u16(u16) => serialize_u128;
        serialize_u32(u32) => serialize_u128;
        serialize_u64(u64) => serialize_u128;
        serialize_f32(f32) => serialize_f64;
    }
    fn serialize_i128(self, v: i128) -> Result<(), XmlError> {
        self.tag(Tag::Signed);
        self.0.update(v.to_le_bytes());
        Ok(())
    }
    fn serialize_u128(self, v: u128) -> Result<(), XmlError> {
        self.tag(Tag::Unsigned);
        self.0.update(v.to_le_bytes());
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> Result<(), XmlError> {
        self.tag(Tag::Float);
        self.0.update(v.to_bits().to_le_bytes());
        Ok(())
    }
    fn serialize_char(self, v: char) -> Result<(), XmlError> {
        self.tag(Tag::Char);
        self.0.update(u32::from(v).to_le_bytes());
        Ok(())
    }
    fn serialize_str(self, v: &str) -> Result<(), XmlError> {
        self.tag(Tag::Str);
        self.text(v);
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<(), XmlError> {
        self.tag(Tag::Bytes);
        self.0.update((v.len() as u64).to_le_bytes());
        self.0.update(v);
        Ok(())
    }
    fn serialize_none(self) -> Result<(), XmlError> {
        self.tag(Tag::None);
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), XmlError> {
        self.tag(Tag::Some);
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), XmlError> {
        self.tag(Tag::Unit);
        Ok(())
    }
    fn serialize_unit_struct(self, name: &'static str) -> Result<(), XmlError> {
        self.tag(Tag::UnitStruct);
        self.text(name);
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
    ) -> Result<(), XmlError> {
        self.variant(Tag::UnitVariant, name, index, variant);
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        name: &'static str,
        value: &T,
    ) -> Result<(), XmlError> {
        self.tag(Tag::NewtypeStruct);
        self.text(name);
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), XmlError> {
        self.variant(Tag::NewtypeVariant, name, index, variant);
        value.serialize(self)
    }
    fn serialize_seq(self, _len: Option<usize>) -> Result<Self, XmlError> {
        self.tag(Tag::Seq);
        Ok(self)
    }
    fn serialize_tuple(self, _len: usize) -> Result<Self, XmlError> {
        self.tag(Tag::Tuple);
        Ok(self)
    }
    fn serialize_tuple_struct(self, name: &'static str, _len: usize) -> Result<Self, XmlError> {
        self.tag(Tag::TupleStruct);
        self.text(name);
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Self, XmlError> {
        self.variant(Tag::TupleVariant, name, index, variant);
        Ok(self)
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Self, XmlError> {
        self.tag(Tag::Map);
        Ok(self)
    }
    fn serialize_struct(self, name: &'static str, _len: usize) -> Result<Self, XmlError> {
        self.tag(Tag::Struct);
        self.text(name);
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Self, XmlError> {
        self.variant(Tag::StructVariant, name, index, variant);
        Ok(self)
    }
}

impl Content {
    fn item<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), XmlError> {
        self.0.update([ITEM]);
        value.serialize(self)
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), XmlError> {
        self.0.update([ITEM]);
        self.text(key);
        value.serialize(self)
    }

    fn end(&mut self) -> Result<(), XmlError> {
        self.0.update([END]);
        Ok(())
    }
}

/// One impl per compound of serde's data model, each an item or a named field.
macro_rules! compound {
    ($(item $trait:ident, $method:ident;)* $(field $ftrait:ident;)*) => {
        $(impl ser::$trait for &mut Content {
            type Ok = ();
            type Error = XmlError;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), XmlError> {
                self.item(value)
            }
            fn end(self) -> Result<(), XmlError> {
                Content::end(self)
            }
        })*
        $(impl ser::$ftrait for &mut Content {
            type Ok = ();
            type Error = XmlError;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), XmlError> {
                self.field(key, value)
            }
            fn end(self) -> Result<(), XmlError> {
                Content::end(self)
            }
        })*
    };
}

compound! {
    item SerializeSeq, serialize_element;
    item SerializeTuple, serialize_element;
    item SerializeTupleStruct, serialize_field;
    item SerializeTupleVariant, serialize_field;
    field SerializeStruct;
    field SerializeStructVariant;
}

impl ser::SerializeMap for &mut Content {
    type Ok = ();
    type Error = XmlError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), XmlError> {
        self.item(key)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), XmlError> {
        value.serialize(&mut **self)
    }
    fn end(self) -> Result<(), XmlError> {
        Content::end(self)
    }
}
