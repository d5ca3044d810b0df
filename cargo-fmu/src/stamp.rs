//! Writes the identity stamp of fmu-export ([`fmu_export::stamp`]) into each platform's binary as
//! it goes into the archives, and reads it back for `cargo fmu check`.
//!
//! A universal Mach-O is stamped slice by slice. A Mach-O slice with a code signature (Apple
//! silicon loads no other) gets the page hashes of the pages the stamp changed written anew, so
//! that the signature stays valid; [`signature_problems`] verifies every page of it. A PE gets its
//! optional-header checksum computed anew where the linker wrote one (MinGW's does; Windows checks
//! it for drivers only, but a tool that checks it must find it right).

use fmu_export::stamp::{self, FIELD, GUID_AT, LEN, MARKER, TOKEN_AT, WRITTEN_AT};
use object::read::macho::{FatArch, MachOFatFile32};
use sha2::{Digest, Sha256};
use std::ops::Range;

/// Writes `guid` and `token` into every slice of `binary` (one, or each of a universal Mach-O's).
pub fn write(binary: &mut [u8], guid: &str, token: &str) -> Result<(), String> {
    for range in slices(binary)? {
        write_slice(&mut binary[range], guid, token)?;
    }
    Ok(())
}

/// The stamp of every slice of `binary`: (GUID, token) where written, None where not.
pub fn read(binary: &[u8]) -> Result<Vec<Option<(String, String)>>, String> {
    slice_bytes(binary)?
        .into_iter()
        .map(|slice| Ok(stamp::read(&slice[find(slice)?..])))
        .collect()
}

/// The byte ranges of a binary's slices: the whole of a thin one, each architecture's of a
/// universal Mach-O.
fn slices(binary: &[u8]) -> Result<Vec<Range<usize>>, String> {
    let Ok(fat) = MachOFatFile32::parse(binary) else {
        return Ok(std::iter::once(0..binary.len()).collect());
    };
    fat.arches()
        .iter()
        .map(|arch| {
            let (offset, size) = arch.file_range();
            let (start, len) = (offset as usize, size as usize);
            start
                .checked_add(len)
                .filter(|&end| end <= binary.len())
                .map(|end| start..end)
                .ok_or_else(|| format!("universal binary: slice {start}+{len} lies outside it"))
        })
        .collect()
}

/// The offset of the one stamp in `slice` (a thin binary, or one slice of a universal one).
pub fn find(slice: &[u8]) -> Result<usize, String> {
    let mut hits = slice
        .windows(MARKER.len())
        .enumerate()
        .filter(|(_, w)| *w == MARKER)
        .map(|(i, _)| i);
    match (hits.next(), hits.next()) {
        (Some(at), None) if at + LEN <= slice.len() => Ok(at),
        (None, _) => Err(
            "the binary holds no identity stamp of fmu-export (is it built by export_fmu! of this \
             fmu-export?)"
                .into(),
        ),
        (Some(_), None) => Err("the binary's identity stamp is cut off by its end".into()),
        (Some(_), Some(_)) => Err(
            "the binary holds the identity stamp's marker more than once: which one the code \
             reads is unknown"
                .into(),
        ),
    }
}

fn write_slice(slice: &mut [u8], guid: &str, token: &str) -> Result<(), String> {
    let at = find(slice)?;
    for (field, what, text) in [
        (GUID_AT, "GUID", guid),
        (TOKEN_AT, "instantiation token", token),
    ] {
        if text.is_empty() || text.len() > FIELD {
            return Err(format!(
                "the {what} '{text}' has {} bytes, where a stamp holds 1 to {FIELD}",
                text.len()
            ));
        }
        let start = at + field;
        slice[start] = text.len() as u8;
        slice[start + 1..start + 1 + FIELD].fill(0);
        slice[start + 1..start + 1 + text.len()].copy_from_slice(text.as_bytes());
    }
    slice[at + WRITTEN_AT] = 1;
    if let Some(signature) = code_signature(slice)? {
        rehash_pages(slice, &signature, at..at + LEN)?;
    }
    mend_pe_checksum(slice)
}

/// Where a PE's optional-header checksum is, and what it holds (None for another format).
fn pe_checksum_field(slice: &[u8]) -> Result<Option<(usize, u32)>, String> {
    use object::read::pe::ImageNtHeaders;
    use object::LittleEndian as LE;
    let Ok(dos) = object::pe::ImageDosHeader::parse(slice) else {
        return Ok(None);
    };
    let nt = dos.nt_headers_offset() as usize;
    let mut offset = nt as u64;
    let (headers, _) = object::pe::ImageNtHeaders64::parse(slice, &mut offset)
        .map_err(|e| format!("a PE whose headers cannot be read: {e}"))?;
    // The signature (4 bytes), the file header (20), then CheckSum at 64 in the optional header.
    let at = nt + 4 + 20 + 64;
    Ok(Some((at, headers.optional_header().check_sum.get(LE))))
}

/// The PE checksum of `slice` (the image checksum of imagehlp's CheckSumMappedFile): the 16-bit
/// one's-complement-style sum of the file's words with the checksum field taken as zero, plus the
/// file's length.
fn pe_checksum(slice: &[u8], field: usize) -> u32 {
    let mut sum: u64 = 0;
    for (i, pair) in slice.chunks(2).enumerate() {
        let word = if (field..field + 4).contains(&(2 * i)) {
            0
        } else {
            u64::from(pair[0]) | pair.get(1).map_or(0, |&b| u64::from(b) << 8)
        };
        sum += word;
        sum = (sum & 0xffff) + (sum >> 16);
    }
    sum = (sum & 0xffff) + (sum >> 16);
    (sum as u32).wrapping_add(slice.len() as u32)
}

/// Writes a PE's checksum anew where the linker wrote one (MinGW's ld does; zero means none).
fn mend_pe_checksum(slice: &mut [u8]) -> Result<(), String> {
    if let Some((at, stored)) = pe_checksum_field(slice)? {
        if stored != 0 {
            let sum = pe_checksum(slice, at);
            slice[at..at + 4].copy_from_slice(&sum.to_le_bytes());
        }
    }
    Ok(())
}

/// Whether a PE's nonzero checksum is that of its bytes (empty for another format or none).
pub fn pe_checksum_problems(slice: &[u8]) -> Vec<String> {
    match pe_checksum_field(slice) {
        Ok(Some((at, stored))) if stored != 0 && stored != pe_checksum(slice, at) => vec![format!(
            "its PE checksum {stored:#x} is not that of its bytes ({:#x})",
            pe_checksum(slice, at)
        )],
        Ok(_) => vec![],
        Err(e) => vec![e],
    }
}

/// Where a Mach-O slice's code signature is, and its code directories.
struct Signature {
    /// Each CodeDirectory's offset in the slice.
    directories: Vec<usize>,
}

const SUPERBLOB: u32 = 0xfade_0cc0;
const CODE_DIRECTORY: u32 = 0xfade_0c02;
const SHA256: u8 = 2;

fn be32(bytes: &[u8], at: usize) -> Result<u32, String> {
    bytes
        .get(at..at + 4)
        .map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
        .ok_or_else(|| format!("code signature: a field at {at} lies outside the binary"))
}

/// The code signature of a Mach-O slice (None for another format or an unsigned one).
fn code_signature(slice: &[u8]) -> Result<Option<Signature>, String> {
    use object::macho;
    use object::read::macho::{LoadCommandVariant, MachHeader};
    let Ok(header) = macho::MachHeader64::<object::Endianness>::parse(slice, 0) else {
        return Ok(None);
    };
    let endian = header.endian().map_err(|e| format!("Mach-O header: {e}"))?;
    let mut commands = header
        .load_commands(endian, slice, 0)
        .map_err(|e| format!("Mach-O load commands: {e}"))?;
    let mut blob = None;
    while let Some(command) = commands
        .next()
        .map_err(|e| format!("a Mach-O load command cannot be read: {e}"))?
    {
        if let Ok(LoadCommandVariant::LinkeditData(d)) = command.variant() {
            if command.cmd() == macho::LC_CODE_SIGNATURE {
                blob = Some(d.dataoff.get(endian) as usize);
            }
        }
    }
    let Some(start) = blob else {
        return Ok(None);
    };
    if be32(slice, start)? != SUPERBLOB {
        return Err(format!(
            "code signature at {start}: no SuperBlob (magic {:#x})",
            be32(slice, start)?
        ));
    }
    let count = be32(slice, start + 8)? as usize;
    let mut directories = vec![];
    for i in 0..count {
        let offset = be32(slice, start + 12 + 8 * i + 4)? as usize;
        let at = start + offset;
        if be32(slice, at)? == CODE_DIRECTORY {
            directories.push(at);
        }
    }
    if directories.is_empty() {
        return Err("code signature without a CodeDirectory".into());
    }
    Ok(Some(Signature { directories }))
}

/// A CodeDirectory's page geometry: where its code hashes start, how many, the page size and
/// the limit of the signed bytes.
struct Pages {
    hashes: usize,
    count: usize,
    page: usize,
    limit: usize,
}

fn pages(slice: &[u8], cd: usize) -> Result<Pages, String> {
    let hash_offset = be32(slice, cd + 16)? as usize;
    let count = be32(slice, cd + 28)? as usize;
    let limit = be32(slice, cd + 32)? as usize;
    let (size, kind, log2) = match slice.get(cd + 36..cd + 40) {
        Some(b) => (b[0], b[1], b[3]),
        None => return Err("code signature: CodeDirectory cut off".into()),
    };
    if kind != SHA256 || size != 32 {
        return Err(format!(
            "code signature: hash type {kind} of {size} bytes, where only SHA-256 (type 2, 32 \
             bytes) is written here"
        ));
    }
    if log2 == 0 || log2 > 20 || limit > slice.len() {
        return Err(format!(
            "code signature: page size 2^{log2} or code limit {limit} (of {} bytes) makes no sense",
            slice.len()
        ));
    }
    let page = 1usize << log2;
    if count != limit.div_ceil(page) || cd + hash_offset + 32 * count > slice.len() {
        return Err(format!(
            "code signature: {count} page hashes for {limit} bytes in pages of {page}"
        ));
    }
    Ok(Pages {
        hashes: cd + hash_offset,
        count,
        page,
        limit,
    })
}

fn page_hash(slice: &[u8], p: &Pages, i: usize) -> [u8; 32] {
    let end = ((i + 1) * p.page).min(p.limit);
    Sha256::digest(&slice[i * p.page..end]).into()
}

/// Writes anew the hashes of the pages that `changed` touches, in every CodeDirectory.
fn rehash_pages(slice: &mut [u8], s: &Signature, changed: Range<usize>) -> Result<(), String> {
    for &cd in &s.directories {
        let p = pages(slice, cd)?;
        if changed.end > p.limit {
            return Err("the identity stamp lies outside the signed bytes".into());
        }
        for i in changed.start / p.page..=(changed.end - 1) / p.page {
            let hash = page_hash(slice, &p, i);
            slice[p.hashes + 32 * i..p.hashes + 32 * (i + 1)].copy_from_slice(&hash);
        }
    }
    Ok(())
}

/// Every page of a Mach-O slice whose hash in its code signature is not that of its bytes (empty
/// for a valid signature, an unsigned slice, or another format).
pub fn signature_problems(slice: &[u8]) -> Vec<String> {
    let check = || -> Result<Vec<String>, String> {
        let Some(s) = code_signature(slice)? else {
            return Ok(vec![]);
        };
        let mut wrong = vec![];
        for &cd in &s.directories {
            let p = pages(slice, cd)?;
            for i in 0..p.count {
                if slice[p.hashes + 32 * i..p.hashes + 32 * (i + 1)] != page_hash(slice, &p, i) {
                    wrong.push(i);
                }
            }
        }
        Ok(match wrong.as_slice() {
            [] => vec![],
            pages => vec![format!(
                "code signature: the hash of page {pages:?} is not that of its bytes"
            )],
        })
    };
    check().unwrap_or_else(|e| vec![e])
}

/// The slices of a binary as byte slices, for the checks.
pub fn slice_bytes(binary: &[u8]) -> Result<Vec<&[u8]>, String> {
    Ok(slices(binary)?.into_iter().map(|r| &binary[r]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A blank stamp in some bytes, as the linker leaves it.
    fn blank_in(before: usize, after: usize) -> Vec<u8> {
        let mut bytes = vec![0xa5; before];
        bytes.extend(MARKER);
        bytes.resize(before + LEN, 0);
        bytes.extend(vec![0x5a; after]);
        bytes
    }

    #[test]
    fn a_stamp_is_written_read_back_and_refused_where_it_cannot_be() {
        let mut b = blank_in(100, 50);
        assert_eq!(read(&b).unwrap(), [None]);
        write(&mut b, "{0123}", "{abcdef}").unwrap();
        let pair = |g: &str, t: &str| Some((g.to_string(), t.to_string()));
        assert_eq!(read(&b).unwrap(), [pair("{0123}", "{abcdef}")]);
        // A shorter text later leaves nothing of the longer one.
        write(&mut b, "{9}", "{8}").unwrap();
        assert_eq!(read(&b).unwrap(), [pair("{9}", "{8}")]);
        let e = write(&mut b, &"x".repeat(65), "t").unwrap_err();
        assert!(e.contains("GUID") && e.contains("65 bytes"), "{e}");
        let e = write(&mut [0; 200], "g", "t").unwrap_err();
        assert!(e.contains("no identity stamp"), "{e}");
        let mut twice = blank_in(10, 0);
        twice.extend(blank_in(0, 10));
        let e = write(&mut twice, "g", "t").unwrap_err();
        assert!(e.contains("more than once"), "{e}");
        let mut cut = blank_in(10, 0);
        cut.truncate(10 + LEN - 1);
        assert!(write(&mut cut, "g", "t").unwrap_err().contains("cut off"));
    }

    #[test]
    fn the_pe_checksum_sums_words_with_carries_and_adds_the_length() {
        // Words 0x0201 and 0xffff: 0x10200 folds to 0x0201; plus the length 4.
        assert_eq!(pe_checksum(&[1, 2, 0xff, 0xff], 100), 0x0201 + 4);
        // The field's own bytes count as zero; an odd last byte is a word of its own.
        assert_eq!(pe_checksum(&[9, 9, 9, 9, 7], 0), 7 + 5);
    }
}
