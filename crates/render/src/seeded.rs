//! Seeded uniform numbers for the crate's randomized tests: xorshift32, so a
//! failing case reruns exactly. (A `rand` dev-dependency was not worth one
//! three-line generator.)

/// Numbers in [0, 1] from `seed` (nonzero), the same sequence on every run.
pub(crate) fn uniform(mut seed: u32) -> impl FnMut() -> f32 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed as f32 / u32::MAX as f32
    }
}
