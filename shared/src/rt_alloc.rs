//! A global allocator for real-time processes: small blocks freed by a thread go to that
//! thread's own free list and are handed out again in O(1), without a lock and without calling
//! the backing allocator. After warm-up, a loop that frees what it allocates each cycle (as
//! iceoryx2 0.10 does with the sample state of every `send`) never reaches malloc.

use std::alloc::{GlobalAlloc, Layout};
use std::cell::UnsafeCell;

/// Block sizes served from the per-thread lists (bytes); larger blocks go to the backing
/// allocator directly.
const CLASSES: [usize; 4] = [16, 32, 64, 128];
/// Alignment of every pooled block.
const ALIGN: usize = 16;
/// Blocks kept per size class and thread.
const SLOTS: usize = 64;

struct Cache {
    blocks: [[*mut u8; SLOTS]; CLASSES.len()],
    len: [usize; CLASSES.len()],
}

thread_local! {
    // const-initialised and without Drop: usable from inside the allocator at any time
    static CACHE: UnsafeCell<Cache> = const {
        UnsafeCell::new(Cache {
            blocks: [[std::ptr::null_mut(); SLOTS]; CLASSES.len()],
            len: [0; CLASSES.len()],
        })
    };
}

/// The allocator, over a backing allocator `A` (the system's in production).
pub struct RtAllocator<A> {
    backing: A,
}

impl<A> RtAllocator<A> {
    /// Pools small blocks in front of `backing`.
    pub const fn new(backing: A) -> Self {
        Self { backing }
    }
}

fn class_of(l: &Layout) -> Option<usize> {
    if l.align() > ALIGN {
        return None;
    }
    CLASSES.iter().position(|c| l.size() <= *c)
}

fn class_layout(c: usize) -> Layout {
    // SAFETY: sizes and alignment are non-zero powers of two.
    unsafe { Layout::from_size_align_unchecked(CLASSES[c], ALIGN) }
}

// SAFETY: pooled blocks are only handed out for layouts their class covers (size <= class,
// align <= 16) and are always returned to the backing allocator with the class layout they
// were obtained with; each thread touches only its own cache.
unsafe impl<A: GlobalAlloc> GlobalAlloc for RtAllocator<A> {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let Some(c) = class_of(&l) else {
            // SAFETY: forwarded with the caller's layout.
            return unsafe { self.backing.alloc(l) };
        };
        let pooled = CACHE
            .try_with(|cache| {
                // SAFETY: this thread's cache; the allocator is not re-entered meanwhile.
                let cache = unsafe { &mut *cache.get() };
                if cache.len[c] > 0 {
                    cache.len[c] -= 1;
                    Some(cache.blocks[c][cache.len[c]])
                } else {
                    None
                }
            })
            .ok()
            .flatten();
        match pooled {
            Some(p) => p,
            // SAFETY: a valid non-zero class layout.
            None => unsafe { self.backing.alloc(class_layout(c)) },
        }
    }

    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        let Some(c) = class_of(&l) else {
            // SAFETY: the block came from the backing allocator with this layout.
            return unsafe { self.backing.dealloc(p, l) };
        };
        let kept = CACHE
            .try_with(|cache| {
                // SAFETY: this thread's cache; the allocator is not re-entered meanwhile.
                let cache = unsafe { &mut *cache.get() };
                if cache.len[c] < SLOTS {
                    cache.blocks[c][cache.len[c]] = p;
                    cache.len[c] += 1;
                    true
                } else {
                    false
                }
            })
            .unwrap_or(false);
        if !kept {
            // SAFETY: small blocks always come from the backing allocator with the class layout.
            unsafe { self.backing.dealloc(p, class_layout(c)) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::alloc::System;

    #[test]
    fn a_freed_small_block_is_reused_and_large_ones_pass_through() {
        let a = RtAllocator::new(System);
        let small = Layout::from_size_align(24, 8).unwrap();
        // SAFETY: matched alloc/dealloc with the same layout.
        unsafe {
            let p = a.alloc(small);
            assert!(!p.is_null());
            p.write_bytes(0xAB, 24);
            a.dealloc(p, small);
            let q = a.alloc(small);
            assert_eq!(p, q, "served from the thread's free list");
            a.dealloc(q, small);
            let big = Layout::from_size_align(4096, 8).unwrap();
            let b = a.alloc(big);
            assert!(!b.is_null());
            a.dealloc(b, big);
            let aligned = Layout::from_size_align(16, 64).unwrap();
            let c = a.alloc(aligned);
            assert_eq!(c as usize % 64, 0);
            a.dealloc(c, aligned);
        }
    }
}
