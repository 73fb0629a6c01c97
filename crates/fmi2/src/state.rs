//! Serialized FMU state format (fmi2SerializeFMUstate).
//!
//! Layout, all integers little-endian:
//! ```text
//! offset  size  field
//! 0       8     magic  b"RFMU2ST\0"
//! 8       4     format version (1)
//! 12      4     guid length g
//! 16      g     guid (UTF-8) of the model that wrote it
//! 16+g    8     payload length p
//! 24+g    p     payload: postcard encoding of the instance snapshot
//! 24+g+p  8     FNV-1a 64 checksum of the payload
//! ```
//! Deserialization checks every field and the total size before decoding, so
//! a truncated, corrupted or foreign buffer is refused with a message.

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Magic bytes at the start of every serialized state.
pub const MAGIC: &[u8; 8] = b"RFMU2ST\0";
/// Current format version.
pub const VERSION: u32 = 1;

fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Encodes a snapshot.
pub fn encode<T: Serialize>(guid: &str, snapshot: &T) -> Result<Vec<u8>, String> {
    let payload =
        postcard::to_stdvec(snapshot).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    let mut out = Vec::with_capacity(32 + guid.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&fnv64(&payload).to_le_bytes());
    Ok(out)
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len()).ok_or_else(|| {
            format!(
                "serialized FMU state is truncated: {what} needs {n} bytes at offset {}, only {} given",
                self.pos,
                self.bytes.len()
            )
        })?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }

    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().expect("8 bytes"),
        ))
    }
}

/// Decodes a snapshot written by [`encode`] for the model with `guid`.
pub fn decode<T: DeserializeOwned>(guid: &str, bytes: &[u8]) -> Result<T, String> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(8, "magic")? != MAGIC {
        return Err(
            "serialized FMU state has a wrong magic number: not written by this FMU layer".into(),
        );
    }
    let version = r.u32("version")?;
    if version != VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}, this FMU reads version {VERSION}"
        ));
    }
    let glen = r.u32("guid length")? as usize;
    let g = r.take(glen, "guid")?;
    if g != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to guid {}, this FMU is {guid}",
            String::from_utf8_lossy(g)
        ));
    }
    let plen = usize::try_from(r.u64("payload length")?)
        .map_err(|_| "payload length overflows".to_string())?;
    let payload = r.take(plen, "payload")?;
    let sum = r.u64("checksum")?;
    if r.pos != bytes.len() {
        return Err(format!(
            "serialized FMU state has {} trailing bytes after the checksum",
            bytes.len() - r.pos
        ));
    }
    if sum != fnv64(payload) {
        return Err("serialized FMU state is corrupt: checksum mismatch".into());
    }
    postcard::from_bytes(payload)
        .map_err(|e| format!("serialized FMU state cannot be decoded: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_every_corruption_is_refused() {
        let data = (1.5f64, vec![1u32, 2, 3], String::from("x"));
        let bytes = encode("{g}", &data).unwrap();
        let back: (f64, Vec<u32>, String) = decode("{g}", &bytes).unwrap();
        assert_eq!(back, data);
        // truncated at every length
        for n in 0..bytes.len() {
            assert!(
                decode::<(f64, Vec<u32>, String)>("{g}", &bytes[..n]).is_err(),
                "len {n}"
            );
        }
        // any flipped byte
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            assert!(
                decode::<(f64, Vec<u32>, String)>("{g}", &b).is_err(),
                "byte {i}"
            );
        }
        // other guid
        let err = decode::<(f64, Vec<u32>, String)>("{other}", &bytes).unwrap_err();
        assert!(err.contains("guid"), "{err}");
    }
}
