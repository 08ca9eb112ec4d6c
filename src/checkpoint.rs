//! Checkpoint files: a run's whole state in one compact binary file, so that
//! `rheosph resume DIR` continues it bit for bit.
//!
//! Layout: the 8-byte magic `RHEOCKP3` (its last character the format number: 3 since
//! a run's checkpoint names the ranks' fluid files of a distributed run), the FNV-1a 64-bit hash of the payload
//! (little-endian), then the payload in postcard's serde encoding (f64 stored as their
//! 8 IEEE bytes, so nothing is rounded). The file is written to a temporary name and
//! renamed, so a crash while writing leaves the previous checkpoint intact.

use crate::output::write_atomic;
use anyhow::{Context, Result, bail};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

/// File name of a run's checkpoint inside its output folder.
pub const FILE: &str = "checkpoint.bin";

const MAGIC: &[u8; 8] = b"RHEOCKP3";

/// FNV-1a, 64 bit: a stable hash (unlike `std`'s, it does not change between Rust
/// releases), for the case text and for the payload check.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Writes `value` as a checkpoint file at `path` (through a temporary file).
pub fn write<T: Serialize>(path: &Path, value: &T) -> Result<u64> {
    let payload = postcard::to_stdvec(value).context("encoding the checkpoint")?;
    let mut bytes = Vec::with_capacity(payload.len() + 16);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&fnv1a64(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    write_atomic(path, &bytes)?;
    Ok(bytes.len() as u64)
}

/// Reads a checkpoint file written by [`write`], checking its magic and payload hash.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("reading the checkpoint {}", path.display()))?;
    if bytes.len() >= 16 && bytes[..7] == MAGIC[..7] && bytes[7] != MAGIC[7] {
        bail!(
            "the checkpoint {} has format {}, this build reads format {}: resume it with the \
             rheosph build that wrote it, or run the case again",
            path.display(),
            char::from(bytes[7]),
            char::from(MAGIC[7])
        );
    }
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        bail!(
            "{} is not a rheosph checkpoint (it does not start with {:?})",
            path.display(),
            std::str::from_utf8(MAGIC).unwrap_or("")
        );
    }
    let stored = u64::from_le_bytes(bytes[8..16].try_into().expect("8 bytes"));
    let payload = &bytes[16..];
    if fnv1a64(payload) != stored {
        bail!(
            "the checkpoint {} is damaged (its content hash does not match)",
            path.display()
        );
    }
    postcard::from_bytes(payload).with_context(|| {
        format!(
            "decoding the checkpoint {} (written by another rheosph version?)",
            path.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpoint of another format is refused with both format numbers named; the
    /// current format reads back what was written.
    #[test]
    fn other_formats_are_refused_by_number() {
        let dir = std::env::temp_dir().join(format!("rheosph-ckp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(FILE);
        write(&path, &vec![1.5f64, -2.0]).unwrap();
        assert_eq!(read::<Vec<f64>>(&path).unwrap(), vec![1.5, -2.0]);
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[7] = b'1';
        std::fs::write(&path, &bytes).unwrap();
        let err = format!("{:#}", read::<Vec<f64>>(&path).unwrap_err());
        assert!(
            err.contains("has format 1, this build reads format 3"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
