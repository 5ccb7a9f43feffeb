//! [`multiversion!`](crate::multiversion): one function compiled for each SIMD
//! level the batch kernel knows, picked at run time by [`crate::SimdLevel`].
//!
//! The marchers' lane loops and the shader's lighting, specular and display
//! passes need it (the batch kernel, one function, has its wrappers written
//! out in `batch.rs`), so it lives here beside the level detection. Rejected: compiling the
//! whole binary for a newer CPU (`-C target-cpu`), which would not run on an
//! older one; and a dependency for it (the macro is a few lines).

/// Define `$name` that runs `$inner` compiled for the widest instruction set the
/// CPU has: `$inner` is `#[inline(always)]`, so each `#[target_feature]` wrapper
/// gets its own vectorized copy. `$name` picks the copy by
/// [`simd_level`](crate::simd_level) itself (a level passed in by the caller
/// would let a safe caller pick instructions the CPU lacks).
#[macro_export]
#[doc(hidden)]
macro_rules! multiversion {
    ($vis:vis fn $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty => $inner:path) => {
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
                unsafe fn wide($($arg: $ty),*) -> $ret {
                    $inner($($arg),*)
                }
                #[target_feature(enable = "avx2,fma")]
                unsafe fn avx2($($arg: $ty),*) -> $ret {
                    $inner($($arg),*)
                }
                match $crate::simd_level() {
                    // SAFETY: the level was detected on this CPU
                    $crate::SimdLevel::Avx512 => return unsafe { wide($($arg),*) },
                    // SAFETY: as above
                    $crate::SimdLevel::Avx2 => return unsafe { avx2($($arg),*) },
                    $crate::SimdLevel::Baseline => {}
                }
            }
            $inner($($arg),*)
        }
    };
}
