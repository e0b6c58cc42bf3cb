//! Stable hashes for batch jobs: FNV-1a 64 of bytes, the same on every machine, Rust version
//! and run (std's `DefaultHasher` is not promised to be). They detect change and spread jobs
//! over shards; they are not cryptographic, and nothing here defends against a file made to
//! collide.

use std::path::Path;
use tangent_core::io::FileError;

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64, fed in pieces.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(OFFSET)
    }
}

impl Fnv {
    pub fn write(&mut self, bytes: &[u8]) -> &mut Self {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(PRIME);
        }
        self
    }

    /// A string followed by a 0 byte, so that ("ab", "c") and ("a", "bc") differ.
    pub fn field(&mut self, s: &str) -> &mut Self {
        self.write(s.as_bytes()).write(&[0])
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// FNV-1a 64 of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    Fnv::default().write(bytes).finish()
}

pub use tangent_core::batch::summary::hex;

/// FNV-1a 64 of the bytes of the regular file at `path` (`builtin:NAME` resolved), read as
/// every input is read ([`read_bounded`](tangent_core::io::read::read_bounded): a regular file
/// only, refused over `limit` bytes).
pub fn file_hash(path: &Path, limit: u64) -> Result<u64, FileError> {
    let resolved = tangent_core::io::builtin::resolve(path)?;
    let bytes = tangent_core::io::read::read_bounded(&resolved, limit)?;
    Ok(fnv1a64(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_published_values() {
        // From the FNV reference (draft-eastlake-fnv): "" and "a" and "foobar".
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
        assert_ne!(
            Fnv::default().field("ab").field("c").finish(),
            Fnv::default().field("a").field("bc").finish()
        );
    }

    #[test]
    fn a_file_hashes_as_its_bytes_and_a_folder_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("x.bvh");
        let bytes: Vec<u8> = (0..200_000u32).map(|i| (i * 7) as u8).collect();
        std::fs::write(&f, &bytes).unwrap();
        assert_eq!(file_hash(&f, 1 << 20).unwrap(), fnv1a64(&bytes));
        assert!(file_hash(&f, 1000).is_err());
        assert!(file_hash(dir.path(), 1 << 20).is_err());
    }
}
