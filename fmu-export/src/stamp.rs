//! The identity stamp: the FMI 2.0 GUID and the FMI 3.0 instantiation token, written into each
//! binary by the packager after linking, so that `fmi2Instantiate` and `fmi3Instantiate` compare
//! the host's text with a few bytes instead of building the whole description to hash it.
//!
//! The packager (cargo-fmu) finds the stamp by its [`MARKER`], which occurs once in a binary that
//! links this crate, writes the two texts of the descriptions it puts into the archives (at the
//! offsets defined here), and sets the written flag; for a Mach-O with a code signature it mends the signature's page hashes, and
//! `cargo fmu check` reads the stamp back and compares it with the archive's description. A binary
//! the packager did not stamp (a test binary, a library built by plain `cargo build`) has the flag
//! clear, and the instance derives the GUID from the description as before: the stamp is a cache
//! of that computation, never a second source of truth.

/// The stamp's first bytes, by which the packager finds it. No other constant of the binary holds
/// them: they are only ever read here as the start of `STAMP`, never compared with.
pub const MARKER: [u8; 24] = *b"fmu-export:identity:v1\0\x7f";

/// The longest text a stamp field holds (a GUID or token of [`crate::describe`] has 38 bytes).
pub const FIELD: usize = 64;

/// Offsets of the stamp's parts: the written flag (1 when written), then each field as one length
/// byte followed by [`FIELD`] bytes of text, the GUID's and then the token's.
pub const WRITTEN_AT: usize = MARKER.len();
/// Offset of the GUID field's length byte.
pub const GUID_AT: usize = WRITTEN_AT + 1;
/// Offset of the token field's length byte.
pub const TOKEN_AT: usize = GUID_AT + 1 + FIELD;
/// The stamp's length.
pub const LEN: usize = TOKEN_AT + 1 + FIELD;

const fn blank() -> [u8; LEN] {
    let mut s = [0u8; LEN];
    let mut i = 0;
    while i < MARKER.len() {
        s[i] = MARKER[i];
        i += 1;
    }
    s
}

/// The stamp, blank as linked. `#[used]` keeps it even in a binary whose code never calls
/// [`written`]: the packager must find it wherever the crate is linked.
#[used]
static STAMP: [u8; LEN] = blank();

/// The texts of a written stamp.
pub struct Written {
    bytes: [u8; LEN],
}

impl Written {
    fn field(&self, at: usize) -> Option<&str> {
        let len = usize::from(self.bytes[at]);
        let text = self
            .bytes
            .get(at + 1..at + 1 + len)
            .filter(|_| len <= FIELD)?;
        std::str::from_utf8(text).ok().filter(|t| !t.is_empty())
    }

    /// The FMI 2.0 GUID.
    pub fn guid(&self) -> Option<&str> {
        self.field(GUID_AT)
    }

    /// The FMI 3.0 instantiation token.
    pub fn token(&self) -> Option<&str> {
        self.field(TOKEN_AT)
    }
}

/// The stamp as the packager wrote it into this binary, or None where it did not.
pub fn written() -> Option<&'static Written> {
    static READ: std::sync::OnceLock<Option<Written>> = std::sync::OnceLock::new();
    READ.get_or_init(|| {
        // SAFETY: STAMP is a static of LEN initialized bytes that nothing writes while the
        // program runs; the read is volatile because the packager changes the bytes in the file
        // after linking, so the compiler must not fold the blank initializer into this read.
        let bytes = unsafe { std::ptr::read_volatile(&raw const STAMP) };
        (bytes[WRITTEN_AT] == 1).then_some(Written { bytes })
    })
    .as_ref()
}

/// Reads a stamp's bytes (`stamp` starts at the marker, which the caller found it by) as
/// [`written`] does: None where the packager has not written it. For `cargo fmu check`, which so
/// reads a binary's stamp with the run time's own parser.
pub fn read(stamp: &[u8]) -> Option<(String, String)> {
    let bytes: [u8; LEN] = stamp.get(..LEN)?.try_into().ok()?;
    let w = Written { bytes };
    if bytes[WRITTEN_AT] != 1 {
        return None;
    }
    Some((w.guid()?.to_string(), w.token()?.to_string()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_test_binary_has_no_stamp() {
        assert!(super::written().is_none(), "nothing stamps a test binary");
    }
}
