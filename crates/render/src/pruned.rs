//! Pruned tapes, remembered per thread: the tape that a parent tape simplifies
//! to under a set of interval choices is looked up before it is built again.
//!
//! Neighbouring tiles and bundles prove the same shapes away (the floor beneath
//! every shadow bundle that rises from it, the same two spheres beside a strip
//! of tiles), so most simplifications repeat one that this thread did moments
//! before. A hit skips the simplification and keeps the register program and
//! min tree that the first use built, which a fresh tape would build again.
//!
//! An entry is keyed by the parent's address and the choices themselves,
//! compared in full (a hash alone could collide). It holds a `Weak` of the
//! parent: that keeps the parent's allocation, so no other tape can take its
//! address while the entry lives, without keeping the parent's ops alive. The
//! cache is bounded by entries and by the ops it holds, and is emptied when
//! either bound is reached, and by every render as it starts ([`clear`]): a
//! frame's cost does not depend on what rendered before it on the same threads
//! (the bench's repeats, the explorer's frames), and nothing stays held between
//! renders.
//!
//! Rejected: a cache shared by every thread (a lock or a concurrent map on
//! every cell of every tile, for entries that the neighbouring tiles of the
//! same thread mostly use), and a unique id stored in every tape (a field
//! crate change for what an address and a `Weak` give).

use sdfray_field::{Choice, Tape};
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Weak};

/// The most entries per thread.
const MAX_ENTRIES: usize = 2048;

/// The most ops per thread, counted over the keys' choices and the pruned
/// tapes (about 40 bytes an op with its program: 10 MiB).
const MAX_OPS: usize = 1 << 18;

/// The longest parent looked up. A long tape's cells seldom repeat their
/// choices, and hashing and comparing them costs more than the hits save
/// (callgrind, 256×256, one thread: with every parent cached, `blobs-1000` took
/// 2.9% more instructions shaded and 3.8% more in depth mode; with this bound
/// it takes the same as uncached, and the showcase's 130-op tape gains 2.5%).
const MAX_PARENT: usize = 512;

struct Entry {
    parent: Weak<Tape>,
    choices: Box<[Choice]>,
    pruned: Arc<Tape>,
}

#[derive(Default)]
struct Cache {
    /// By hash of (parent address, choices); collisions share a bucket.
    map: HashMap<u64, Vec<Entry>>,
    /// The pruned tapes by hash of their ops: other choices (or another parent)
    /// that simplify to the same ops share one tape, and its program.
    by_ops: HashMap<u64, Vec<Arc<Tape>>>,
    entries: usize,
    ops: usize,
}

thread_local! {
    static CACHE: RefCell<Cache> = RefCell::new(Cache::default());
}

/// One step of the fast hash below (Fx's rotate, xor and multiply).
fn mix(h: u64, w: u64) -> u64 {
    (h.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95)
}

/// A fast hash of the parent's address and the choices (eight choices a word).
fn key(parent: *const Tape, choices: &[Choice]) -> u64 {
    let h = choices
        .chunks(8)
        .fold(mix(0, parent as usize as u64), |h, chunk| mix(h, chunk.iter().fold(0u64, |w, c| (w << 8) | *c as u64)));
    h ^ choices.len() as u64
}

/// A fast hash of a tape's operands, immediates and outputs (equal ops hash
/// equal; the op codes are left to the comparison).
fn ops_key(tape: &Tape) -> u64 {
    let h = tape.ssa().iter().fold(0u64, |h, op| {
        let h = mix(h, op.imm as u64);
        mix(h, (op.a as u64) << 32 | op.b as u64 ^ (op.c as u64) << 16)
    });
    tape.ssa_outputs().iter().fold(h, |h, &o| mix(h, o as u64))
}

/// `tape` simplified under `choices` (see [`Tape::simplify`]), from this
/// thread's cache when the same parent was simplified under the same choices.
pub(crate) fn simplified(tape: &Arc<Tape>, choices: &[Choice]) -> Arc<Tape> {
    if tape.len() > MAX_PARENT {
        return Arc::new(tape.simplify(choices));
    }
    let h = key(Arc::as_ptr(tape), choices);
    CACHE.with(|cell| {
        let mut cache = cell.borrow_mut();
        // a hit: the same parent (alive: the caller holds it) and the same choices
        if let Some(bucket) = cache.map.get(&h)
            && let Some(e) = bucket.iter().find(|e| e.parent.as_ptr() == Arc::as_ptr(tape) && *e.choices == *choices)
        {
            return e.pruned.clone();
        }
        // a miss: build it (or find the same ops from other choices), making room
        // for it by emptying a full cache
        let fresh = tape.simplify(choices);
        let ops = choices.len() + fresh.ssa().len();
        if cache.entries >= MAX_ENTRIES || cache.ops + ops > MAX_OPS {
            *cache = Cache::default();
        }
        let hk = ops_key(&fresh);
        let same = |t: &&Arc<Tape>| t.ssa() == fresh.ssa() && t.ssa_outputs() == fresh.ssa_outputs();
        let pruned = match cache.by_ops.get(&hk).and_then(|b| b.iter().find(same)) {
            Some(t) => t.clone(),
            None => {
                let t = Arc::new(fresh);
                cache.by_ops.entry(hk).or_default().push(t.clone());
                t
            }
        };
        // (an entry is at most twice MAX_PARENT ops and a few inputs: it always fits)
        cache.entries += 1;
        cache.ops += ops;
        let entry = Entry { parent: Arc::downgrade(tape), choices: choices.into(), pruned: pruned.clone() };
        cache.map.entry(h).or_default().push(entry);
        pruned
    })
}

/// Empty this thread's cache (a render calls it on every thread of its pool as
/// it starts).
pub(crate) fn clear() {
    CACHE.with(|cell| *cell.borrow_mut() = Cache::default());
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdfray_field::{Interval, IntervalEval, sphere};

    fn pruned_choices(tape: &Tape, x: f32) -> Vec<Choice> {
        let mut ev = IntervalEval::new(tape);
        let (a, b) = (Interval::new(x - 0.1, x + 0.1), Interval::new(-0.1, 0.1));
        ev.eval(a, b, b);
        ev.choices().to_vec()
    }

    /// Four spheres of radius `r` in a row.
    fn row_of(r: f32) -> Arc<Tape> {
        let mut f = sphere(r);
        for x in [2.0, 4.0, 6.0] {
            f = f.union(&sphere(r).translate(glam::Vec3::new(x, 0.0, 0.0)));
        }
        Arc::new(f.compile().unwrap())
    }

    fn row() -> Arc<Tape> {
        row_of(0.5)
    }

    #[test]
    fn the_same_parent_and_choices_give_the_same_tape_and_others_do_not() {
        let (tape, other) = (row(), row());
        let near_first = pruned_choices(&tape, 0.0);
        let near_last = pruned_choices(&tape, 6.0);
        assert_ne!(near_first, near_last);
        let a = simplified(&tape, &near_first);
        // a repeat is the cached tape itself, with the ops a fresh simplification gives
        assert!(Arc::ptr_eq(&a, &simplified(&tape, &near_first)));
        assert_eq!(a.ssa(), tape.simplify(&near_first).ssa());
        assert!(a.len() < tape.len());
        // other choices give their own ops
        let b = simplified(&tape, &near_last);
        assert_ne!(a.ssa(), b.ssa());
        assert_eq!(b.ssa(), tape.simplify(&near_last).ssa());
        // another parent with the same ops shares the tape (and its program)
        assert!(Arc::ptr_eq(&a, &simplified(&other, &near_first)));
    }

    #[test]
    fn a_dropped_parent_is_never_matched_by_a_new_tape() {
        // the entry's weak reference keeps the old allocation, so a new tape (here
        // with other constants, the same shape of ops) never takes the old one's
        // address and its entry: each gets its own ops
        let old = row();
        let choices = pruned_choices(&old, 0.0);
        let _ = simplified(&old, &choices);
        let old_ptr = Arc::as_ptr(&old);
        drop(old);
        for k in 0..64 {
            let new = row_of(0.3 + 0.01 * k as f32);
            assert_ne!(Arc::as_ptr(&new), old_ptr);
            assert_eq!(simplified(&new, &choices).ssa(), new.simplify(&choices).ssa());
        }
    }

    #[test]
    fn the_cache_stays_within_its_bounds() {
        // one entry per parent: past the bound the cache empties and starts again
        let tapes: Vec<Arc<Tape>> = (0..MAX_ENTRIES + 10).map(|_| row()).collect();
        let choices = pruned_choices(&tapes[0], 0.0);
        for t in &tapes {
            let _ = simplified(t, &choices);
        }
        CACHE.with(|cell| {
            let cache = cell.borrow();
            assert!(cache.entries <= 10, "not emptied: {} entries", cache.entries);
            assert_eq!(cache.entries, cache.map.values().map(Vec::len).sum::<usize>());
        });
        // and clearing empties it
        clear();
        CACHE.with(|cell| {
            let cache = cell.borrow();
            assert!(cache.map.is_empty() && cache.by_ops.is_empty() && cache.entries == 0 && cache.ops == 0);
        });
    }
}
