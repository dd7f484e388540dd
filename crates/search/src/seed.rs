//! Seeds of the seeded searches, derived from one run seed.

/// The seed of start `i` of a multi-start search seeded with `seed` (SplitMix64 of both, so
/// neighbouring seeds give unrelated starts).
pub fn start_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
