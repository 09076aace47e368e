//! FNV-1a, 64 bit: a stable, dependency-free fingerprint of bytes (device
//! files, OBJ meshes, checkpoint records); not a cryptographic hash.

/// FNV-1a over `bytes`, continuing from `h` (start from `FNV_OFFSET`).
pub fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
