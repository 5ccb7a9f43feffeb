//! [`Counting`]: the system allocator, counting the bytes each thread holds, so
//! that a scene script's memory can be bounded (`--limit memory=N`).
//!
//! Rhai bounds the size of each string, array and map, but not a map or array
//! filled by index with big values: without this, such a script could take
//! every byte of the machine before any limit tripped. The script runs on one
//! thread, so that thread's count (allocated less freed) is what it holds; the
//! scene crate checks it at every operation. Rejected: the process's resident
//! size (a system call per operation, and it counts other threads' renders),
//! and a replacement allocator (a dependency, for one counter).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    /// Bytes this thread allocated less the bytes it freed (negative when it
    /// frees what another thread allocated).
    static HELD: Cell<i64> = const { Cell::new(0) };
}

/// Add `delta` to this thread's count (nothing during the thread's teardown).
fn count(delta: i64) {
    let _ = HELD.try_with(|h| h.set(h.get().wrapping_add(delta)));
}

/// The bytes this thread holds now (see [`HELD`]).
pub fn held() -> i64 {
    HELD.try_with(Cell::get).unwrap_or(0)
}

/// The scene language's memory probe: [`held`] of the script's thread.
pub fn probe() -> sdfray_scene::MemoryProbe {
    std::sync::Arc::new(held)
}

/// [`System`], counting.
pub struct Counting;

// SAFETY: every call goes to `System` with the caller's arguments; the count is
// a thread-local integer that never allocates
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as the caller's
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(layout.size() as i64);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as the caller's
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(layout.size() as i64);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as the caller's
        unsafe { System.dealloc(ptr, layout) };
        count(-(layout.size() as i64));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as the caller's
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            count(new_size as i64 - layout.size() as i64);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_count_follows_what_this_thread_holds() {
        let before = held();
        let v: Vec<u8> = Vec::with_capacity(10 << 20);
        assert!(held() - before >= 10 << 20);
        drop(v);
        assert!((held() - before).abs() < 1 << 20);
        // another thread's allocations are its own
        let t = std::thread::spawn(|| vec![0u8; 8 << 20]);
        let other = t.join().unwrap();
        assert!((held() - before).abs() < 1 << 20);
        drop(other);
    }
}
