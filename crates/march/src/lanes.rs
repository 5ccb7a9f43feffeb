//! What the two packet marchers share: structure-of-arrays lane blocks (with a
//! per-thread pool, so that short marches do not zero 256-lane arrays each
//! time), lane loops multiversioned by [`sdfray_field::multiversion`], and the
//! sample-point pass.
//!
//! Rejected: one generic marcher over a "ray kind" trait (the two lane updates
//! share nothing but their shape, and a trait object in the lane loop would
//! stop it from vectorizing).

use sdfray_field::{LANES, multiversion};

/// One lane block's worth of `f32`s.
pub(crate) type F = [f32; LANES];

/// Define a lane block: `f32` and `u32` arrays, one entry per lane, and the live
/// count `n`; with `copy_lane`, and `take`/`give` through a per-thread pool.
macro_rules! lanes {
    (
        $(#[$m:meta])* struct $name:ident {
            f32: [$($(#[$fm:meta])* $f:ident),* $(,)?],
            u32: [$($(#[$um:meta])* $u:ident),* $(,)?] $(,)?
        }
    ) => {
        $(#[$m])*
        struct $name {
            $($(#[$fm])* $f: [f32; sdfray_field::LANES],)*
            $($(#[$um])* $u: [u32; sdfray_field::LANES],)*
            /// Lanes `0..n` are live.
            n: usize,
        }

        impl $name {
            /// Move lane `from` into lane `to`.
            fn copy_lane(&mut self, to: usize, from: usize) {
                $( self.$f[to] = self.$f[from]; )*
                $( self.$u[to] = self.$u[from]; )*
            }

            /// The pool of this thread (lane blocks are a few KiB each).
            fn pool<R>(f: impl FnOnce(&mut Vec<Box<$name>>) -> R) -> Option<R> {
                thread_local! {
                    static POOL: std::cell::RefCell<Vec<Box<$name>>> = const { std::cell::RefCell::new(Vec::new()) };
                }
                POOL.try_with(|p| f(&mut p.borrow_mut())).ok()
            }

            /// Empty lanes, from this thread's pool when it has some.
            fn take() -> Box<$name> {
                let mut ln = Self::pool(|p| p.pop()).flatten().unwrap_or_else(|| {
                    Box::new($name {
                        $($f: [0.0; sdfray_field::LANES],)*
                        $($u: [0; sdfray_field::LANES],)*
                        n: 0,
                    })
                });
                ln.n = 0;
                ln
            }

            /// Hand lanes back to this thread's pool.
            fn give(ln: Box<$name>) {
                Self::pool(|p| {
                    if p.len() < 4 {
                        p.push(ln);
                    }
                });
            }
        }
    };
}

/// A set of lanes of a block, a bit each (bit `l % 64` of word `l / 64`).
pub(crate) type Mask = [u64; LANES / 64];

// every lane has its bit
const _: () = assert!(LANES.is_multiple_of(64));

multiversion!(pub(crate) fn mask_mv(v: &[u32; LANES], n: usize) -> Mask => mask);

/// The lanes below `n` whose entry in `v` is nonzero. Built 64 lanes to a word
/// from comparisons, so it compiles to vector tests: the marchers retire lanes
/// from it instead of scanning every lane with a branch that mispredicts on the
/// few that finished (measured: a fifth of the marchers' own time).
#[inline(always)]
fn mask(v: &[u32; LANES], n: usize) -> Mask {
    let mut m = [0u64; LANES / 64];
    for (w, word) in m.iter_mut().enumerate() {
        let mut bits = 0u64;
        for j in 0..64 {
            bits |= ((v[w * 64 + j] != 0) as u64) << j;
        }
        // only live lanes
        let lo = w * 64;
        *word = if n >= lo + 64 {
            bits
        } else if n > lo {
            bits & ((1u64 << (n - lo)) - 1)
        } else {
            0
        };
    }
    m
}

/// The lanes in `m`, highest first (the order in which finished lanes are retired:
/// every finished lane above the one retired is gone, so the last lane is live).
pub(crate) fn descending(m: Mask) -> impl Iterator<Item = usize> {
    (0..m.len()).rev().flat_map(move |w| {
        let mut bits = m[w];
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let j = 63 - bits.leading_zeros() as usize;
            bits &= !(1u64 << j);
            Some(w * 64 + j)
        })
    })
}

multiversion!(pub(crate) fn points_mv(o: [&F; 3], d: [&F; 3], t: &F, xs: &mut F, ys: &mut F, zs: &mut F, w: usize) -> () => points);

/// Every lane's sample point, `origin + dir · t`, into the evaluator's inputs.
#[inline(always)]
fn points(o: [&F; 3], d: [&F; 3], t: &F, xs: &mut F, ys: &mut F, zs: &mut F, w: usize) {
    for l in 0..w.min(LANES) {
        xs[l] = o[0][l] + d[0][l] * t[l];
        ys[l] = o[1][l] + d[1][l] * t[l];
        zs[l] = o[2][l] + d[2][l] * t[l];
    }
}

/// The sample points of lanes with fields `ox`…`dz` and `t`.
macro_rules! sample_points {
    ($ln:expr, $xs:expr, $ys:expr, $zs:expr, $w:expr) => {
        $crate::lanes::points_mv([&$ln.ox, &$ln.oy, &$ln.oz], [&$ln.dx, &$ln.dy, &$ln.dz], &$ln.t, $xs, $ys, $zs, $w)
    };
}
