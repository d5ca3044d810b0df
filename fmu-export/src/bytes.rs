//! Little-endian byte encoding for serialized FMU states, with bounds-checked reads.

use crate::model::{ModelError, ModelResult};

/// Appends values to a byte buffer.
#[derive(Debug, Default)]
pub struct Writer {
    bytes: Vec<u8>,
}

impl Writer {
    /// An empty buffer.
    pub fn new() -> Self {
        Writer::default()
    }

    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    /// Raw bytes.
    pub fn raw(&mut self, b: &[u8]) {
        self.bytes.extend_from_slice(b);
    }

    /// A u32.
    pub fn u32(&mut self, v: u32) {
        self.raw(&v.to_le_bytes());
    }

    /// A u64.
    pub fn u64(&mut self, v: u64) {
        self.raw(&v.to_le_bytes());
    }

    /// An i32.
    pub fn i32(&mut self, v: i32) {
        self.raw(&v.to_le_bytes());
    }

    /// An f64, bit-exact.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    /// A bool as one byte.
    pub fn bool(&mut self, v: bool) {
        self.raw(&[u8::from(v)]);
    }

    /// A length-prefixed UTF-8 string.
    pub fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.raw(s.as_bytes());
    }
}

/// Reads values back, refusing to read past the end.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// Reads `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, at: 0 }
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    /// The next `n` raw bytes.
    pub fn raw(&mut self, n: usize) -> ModelResult<&'a [u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| {
            ModelError(format!(
                "serialized state is truncated: {n} bytes wanted at offset {}, {} left",
                self.at,
                self.remaining()
            ))
        })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn array<const N: usize>(&mut self) -> ModelResult<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.raw(N)?);
        Ok(a)
    }

    /// A u32.
    pub fn u32(&mut self) -> ModelResult<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    /// A u64.
    pub fn u64(&mut self) -> ModelResult<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// An i32.
    pub fn i32(&mut self) -> ModelResult<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    /// An f64.
    pub fn f64(&mut self) -> ModelResult<f64> {
        Ok(f64::from_bits(self.u64()?))
    }

    /// A bool; only 0 and 1 are accepted.
    pub fn bool(&mut self) -> ModelResult<bool> {
        match self.array::<1>()? {
            [0] => Ok(false),
            [1] => Ok(true),
            [b] => Err(ModelError(format!(
                "serialized state: byte {b} is not a Boolean"
            ))),
        }
    }

    /// A length-prefixed UTF-8 string.
    pub fn str(&mut self) -> ModelResult<&'a str> {
        let n = usize::try_from(self.u64()?)
            .map_err(|_| ModelError("serialized state: string length overflows".into()))?;
        std::str::from_utf8(self.raw(n)?)
            .map_err(|e| ModelError(format!("serialized state: string is not UTF-8: {e}")))
    }

    /// Fails unless every byte was read.
    pub fn finish(&self) -> ModelResult {
        match self.remaining() {
            0 => Ok(()),
            n => Err(ModelError(format!(
                "serialized state: {n} unexpected trailing bytes"
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let mut w = Writer::new();
        w.u32(7);
        w.f64(-0.0);
        w.f64(f64::NAN);
        w.bool(true);
        w.i32(-5);
        w.str("héllo");
        let bytes = w.into_bytes();
        let mut r = Reader::new(&bytes);
        assert_eq!(r.u32().unwrap(), 7);
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(r.f64().unwrap().is_nan());
        assert!(r.bool().unwrap());
        assert_eq!(r.i32().unwrap(), -5);
        assert_eq!(r.str().unwrap(), "héllo");
        r.finish().unwrap();
        for cut in 0..bytes.len() {
            let mut r = Reader::new(&bytes[..cut]);
            let all = (|| -> ModelResult {
                r.u32()?;
                r.f64()?;
                r.f64()?;
                r.bool()?;
                r.i32()?;
                r.str()?;
                Ok(())
            })();
            assert!(all.is_err(), "cut at {cut}");
        }
        assert!(Reader::new(&[2]).bool().is_err());
        let mut huge = Writer::new();
        huge.u64(u64::MAX);
        assert!(Reader::new(&huge.into_bytes()).str().is_err());
    }
}
