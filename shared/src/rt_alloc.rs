//! A global allocator for real-time processes: blocks freed by a thread go to that thread's
//! own free list and are handed out again in O(1), without a lock and without calling the
//! backing allocator. After warm-up, a loop that frees what it allocates each cycle never
//! reaches malloc: iceoryx2 0.10 does this with the sample state of every `send` (small blocks,
//! which every thread keeps), rapier with its step's scratch (SIMD-aligned) and a rollout's
//! copy of the start world (blocks up to 128 KiB, which threads marked real-time keep,
//! [`mark_realtime_thread`]).
//!
//! Sizes are served in power-of-two classes from 16 bytes to 128 KiB, in two alignments (16
//! and 64 bytes: SIMD lanes); a free block holds the address of the next one (an intrusive
//! list, as glibc's tcache), so a list costs no memory of its own and its depth is a budget,
//! not an array. An ordinary thread keeps up to [`ORDINARY_BLOCKS`] blocks of each class up to
//! [`ORDINARY_MAX_CLASS`] bytes; a real-time thread keeps up to [`REALTIME_BUDGET`] bytes of
//! blocks of any class, and gives them back to the global allocator when it exits (the cache
//! itself has no destructor, so the allocator may use it at any time, during the thread's
//! other local destructors too; an ordinary thread's few blocks stay with it).

use std::alloc::{GlobalAlloc, Layout};
use std::cell::UnsafeCell;
use std::ptr::null_mut;

/// The smallest class (bytes), a power of two that holds a list link.
const MIN_CLASS: usize = 16;
/// Size classes per alignment: 16 bytes to 128 KiB.
const SIZES: usize = 14;
/// The alignments served, each with its own classes: blocks of a larger alignment come to the
/// allocator as SIMD lanes (rapier's solver), and a list must hand out what its layout asks.
const ALIGNS: [usize; 2] = [16, 64];
/// Lists per thread.
const CLASSES: usize = SIZES * ALIGNS.len();
/// Blocks an ordinary thread keeps per class.
pub const ORDINARY_BLOCKS: usize = 64;
/// The largest class an ordinary thread keeps (bytes).
pub const ORDINARY_MAX_CLASS: usize = 128;
/// Bytes of free blocks a real-time thread keeps, over all its classes: a rapier rollout
/// thread holds 2.5-2.8 MiB between iterations, its reserve included, for batches of 1 to 16
/// (`controller/tests/no_alloc_rapier.rs` prints it).
pub const REALTIME_BUDGET: usize = 8 << 20;

struct Cache {
    /// The first free block of each class (null: none); a free block's first word is the next.
    heads: [*mut u8; CLASSES],
    /// Free blocks per class.
    len: [usize; CLASSES],
    /// Bytes in all lists.
    bytes: usize,
    /// Keeps blocks up to [`REALTIME_BUDGET`] ([`mark_realtime_thread`]).
    realtime: bool,
    /// Keeps none: the thread is exiting ([`return_free_blocks`]).
    draining: bool,
}

const fn class_size(c: usize) -> usize {
    MIN_CLASS << (c % SIZES)
}

const fn class_align(c: usize) -> usize {
    ALIGNS[c / SIZES]
}

thread_local! {
    // const-initialised and without Drop: usable from inside the allocator at any time
    static CACHE: UnsafeCell<Cache> = const {
        UnsafeCell::new(Cache {
            heads: [null_mut(); CLASSES],
            len: [0; CLASSES],
            bytes: 0,
            realtime: false,
            draining: false,
        })
    };
    // the destructor that gives a real-time thread's blocks back when it exits
    static RETURN_ON_EXIT: ReturnOnExit = const { ReturnOnExit };
}

/// Runs [`return_free_blocks`] as a real-time thread exits.
struct ReturnOnExit;

impl Drop for ReturnOnExit {
    fn drop(&mut self) {
        return_free_blocks();
    }
}

impl Cache {
    /// Whether a freed block of class `c` stays in this thread's list.
    fn keeps(&self, c: usize) -> bool {
        if self.draining {
            false
        } else if self.realtime {
            self.bytes + class_size(c) <= REALTIME_BUDGET
        } else {
            class_size(c) <= ORDINARY_MAX_CLASS && self.len[c] < ORDINARY_BLOCKS
        }
    }
}

/// Bytes of each class a real-time thread reserves when it is marked, in at least 2 and at
/// most 256 blocks (classes of the 64-byte alignment up to 1 KiB only). A library's demand
/// after warm-up may still pass the peak warm-up saw (a rollout with more contacts than any
/// before); the reserve serves it. About 2.8 MiB a thread.
pub const RESERVE_BYTES_PER_CLASS: usize = 256 << 10;

/// Blocks of class `c` a real-time thread reserves.
const fn reserve_blocks(c: usize) -> usize {
    if class_align(c) > ALIGNS[0] && class_size(c) > 1024 {
        return 0;
    }
    let n = RESERVE_BYTES_PER_CLASS / class_size(c);
    if n < 2 {
        2
    } else if n > 256 {
        256
    } else {
        n
    }
}

/// Lets this thread keep up to [`REALTIME_BUDGET`] bytes of freed blocks of any class (up to
/// 128 KiB), and reserves [`RESERVE_BYTES_PER_CLASS`] of each class in its lists: for the
/// real-time loops whose libraries allocate and free larger blocks each cycle (the planner's
/// rollout threads). Call it at the thread's start; the reserve comes from the global
/// allocator (this one in every pathwise binary; elsewhere it is allocated and freed). The
/// blocks go back to the global allocator when the thread exits.
pub fn mark_realtime_thread() {
    let _ = CACHE.try_with(|cache| {
        // SAFETY: this thread's cache; the allocator is not running on this thread meanwhile.
        unsafe { (*cache.get()).realtime = true };
    });
    // registers the exit hook (outside the allocator: the registration may allocate)
    let _ = RETURN_ON_EXIT.try_with(|_| ());
    for c in 0..CLASSES {
        let l = class_layout(c);
        let mut blocks = [null_mut(); 256];
        for b in &mut blocks[..reserve_blocks(c)] {
            // SAFETY: a valid non-zero layout.
            *b = unsafe { std::alloc::alloc(l) };
        }
        for b in blocks.into_iter().filter(|b| !b.is_null()) {
            // SAFETY: allocated just above with this layout.
            unsafe { std::alloc::dealloc(b, l) };
        }
    }
}

/// Gives every block in this thread's free lists back to the global allocator, and keeps none
/// from now on: for a thread that is done (a real-time thread's exit runs it).
pub fn return_free_blocks() {
    loop {
        let block = CACHE
            .try_with(|cache| {
                // SAFETY: this thread's cache; the borrow ends before the block is freed.
                let cache = unsafe { &mut *cache.get() };
                cache.draining = true;
                let c = (0..CLASSES).find(|&c| !cache.heads[c].is_null())?;
                let p = cache.heads[c];
                // SAFETY: a free block of class `c`, whose first word is the link.
                cache.heads[c] = unsafe { *(p as *mut *mut u8) };
                cache.len[c] -= 1;
                cache.bytes -= class_size(c);
                Some((p, c))
            })
            .ok()
            .flatten();
        let Some((p, c)) = block else {
            return;
        };
        // SAFETY: the block came from the backing allocator with its class layout; the global
        // allocator (this one) passes it on, keeping none while draining.
        unsafe { std::alloc::dealloc(p, class_layout(c)) };
    }
}

/// Bytes held in this thread's free lists.
pub fn thread_cached_bytes() -> usize {
    // SAFETY: this thread's cache, read between allocations.
    CACHE
        .try_with(|cache| unsafe { (*cache.get()).bytes })
        .unwrap_or(0)
}

/// The allocator, over a backing allocator `A` (the system's in production).
pub struct RtAllocator<A> {
    backing: A,
}

impl<A> RtAllocator<A> {
    /// Pools blocks of up to 128 KiB in front of `backing`.
    pub const fn new(backing: A) -> Self {
        Self { backing }
    }
}

fn class_of(l: &Layout) -> Option<usize> {
    let group = ALIGNS.iter().position(|a| l.align() <= *a)?;
    if l.size() > class_size(SIZES - 1) {
        return None;
    }
    let s = l.size().max(MIN_CLASS);
    // the class of 16 is 0, of 17..=32 is 1, ..., of 64 KiB + 1..=128 KiB is 13
    let size = (usize::BITS - (s - 1).leading_zeros() - MIN_CLASS.trailing_zeros()) as usize;
    Some(group * SIZES + size)
}

fn class_layout(c: usize) -> Layout {
    // SAFETY: sizes and alignments are non-zero powers of two.
    unsafe { Layout::from_size_align_unchecked(class_size(c), class_align(c)) }
}

// SAFETY: pooled blocks are only handed out for layouts their class covers (size and
// alignment at most the class's) and are always returned to the backing allocator with the class layout they
// were obtained with; each thread touches only its own cache; a block is in at most one list,
// and its link is written only while it is free.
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
                let p = cache.heads[c];
                if p.is_null() {
                    return None;
                }
                // SAFETY: a free block of this class, 16-aligned, whose first word is the link.
                cache.heads[c] = unsafe { *(p as *mut *mut u8) };
                cache.len[c] -= 1;
                cache.bytes -= class_size(c);
                Some(p)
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
                if !cache.keeps(c) {
                    return false;
                }
                // SAFETY: the caller gives the block up; it holds at least a link, aligned.
                unsafe { *(p as *mut *mut u8) = cache.heads[c] };
                cache.heads[c] = p;
                cache.len[c] += 1;
                cache.bytes += class_size(c);
                true
            })
            .unwrap_or(false);
        if !kept {
            // SAFETY: pooled blocks always come from the backing allocator with the class layout.
            unsafe { self.backing.dealloc(p, class_layout(c)) }
        }
    }

    unsafe fn realloc(&self, p: *mut u8, l: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller guarantees a valid layout for `new_size` at `l`'s alignment.
        let new = unsafe { Layout::from_size_align_unchecked(new_size, l.align()) };
        match (class_of(&l), class_of(&new)) {
            // the block already covers the new size (a Vec growing within its class)
            (Some(a), Some(b)) if a == b => p,
            // SAFETY: a block of the backing allocator's own, with the caller's layout.
            (None, None) => unsafe { self.backing.realloc(p, l, new_size) },
            _ => {
                // SAFETY: `new` is valid; the old block is live for `l.size()` bytes and is
                // freed with its own layout after the copy.
                unsafe {
                    let q = self.alloc(new);
                    if !q.is_null() {
                        std::ptr::copy_nonoverlapping(p, q, l.size().min(new_size));
                        self.dealloc(p, l);
                    }
                    q
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::alloc::System;

    #[test]
    fn sizes_fall_in_their_power_of_two_class() {
        let class = |s| class_of(&Layout::from_size_align(s, 8).unwrap());
        assert_eq!(class(1), Some(0));
        assert_eq!(class(16), Some(0));
        assert_eq!(class(17), Some(1));
        assert_eq!(class(128), Some(3));
        assert_eq!(class(4096), Some(8));
        assert_eq!(class(128 << 10), Some(13));
        assert_eq!(class((128 << 10) + 1), None);
        let aligned = |s, a| class_of(&Layout::from_size_align(s, a).unwrap());
        assert_eq!(aligned(16, 32), Some(SIZES));
        assert_eq!(aligned(100, 64), Some(SIZES + 3));
        assert_eq!(class_layout(SIZES + 3).align(), 64);
        assert_eq!(aligned(16, 128), None);
    }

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
            let big = Layout::from_size_align(256 << 10, 8).unwrap();
            let b = a.alloc(big);
            assert!(!b.is_null());
            a.dealloc(b, big);
            for align in [32, 64, 128] {
                let aligned = Layout::from_size_align(16, align).unwrap();
                let c = a.alloc(aligned);
                assert_eq!(c as usize % align, 0);
                a.dealloc(c, aligned);
                let d = a.alloc(aligned);
                assert_eq!(d as usize % align, 0);
                a.dealloc(d, aligned);
            }
        }
    }

    #[test]
    fn an_ordinary_thread_keeps_small_blocks_and_a_realtime_one_larger_ones() {
        let a = RtAllocator::new(System);
        let mid = Layout::from_size_align(1000, 8).unwrap();
        let small = Layout::from_size_align(100, 8).unwrap();
        let run = |realtime: bool| {
            std::thread::scope(|s| {
                s.spawn(|| {
                    if realtime {
                        mark_realtime_thread();
                    }
                    // SAFETY: matched alloc/dealloc with the same layouts.
                    unsafe {
                        // (on the stack: a Vec's own buffer would be a block of 1 KiB)
                        let mut ps = [null_mut(); 100];
                        let mut qs = [null_mut(); 100];
                        for (p, q) in ps.iter_mut().zip(&mut qs) {
                            *p = a.alloc(mid);
                            *q = a.alloc(small);
                        }
                        for (p, q) in ps.into_iter().zip(qs) {
                            a.dealloc(p, mid);
                            a.dealloc(q, small);
                        }
                    }
                    thread_cached_bytes()
                })
                .join()
                .unwrap()
            })
        };
        // ordinary: 64 of the 128-byte class only; real-time: all 100 of both
        assert_eq!(run(false), ORDINARY_BLOCKS * 128);
        assert_eq!(run(true), 100 * 1024 + 100 * 128);
    }

    #[test]
    fn a_thread_that_is_done_gives_its_blocks_back_and_keeps_no_more() {
        let a = RtAllocator::new(System);
        let l = Layout::from_size_align(500, 8).unwrap();
        std::thread::scope(|s| {
            s.spawn(|| {
                mark_realtime_thread();
                // SAFETY: matched alloc/dealloc with the same layout.
                unsafe {
                    let p = a.alloc(l);
                    a.dealloc(p, l);
                    assert_eq!(thread_cached_bytes(), 512);
                    return_free_blocks();
                    assert_eq!(thread_cached_bytes(), 0);
                    let q = a.alloc(l);
                    a.dealloc(q, l);
                }
                assert_eq!(thread_cached_bytes(), 0, "none kept after");
            });
        });
    }

    #[test]
    fn realloc_keeps_the_block_within_its_class_and_moves_the_bytes_across_classes() {
        let a = RtAllocator::new(System);
        let l = Layout::from_size_align(20, 8).unwrap();
        // SAFETY: each block is reallocated from the layout it was obtained with.
        unsafe {
            let p = a.alloc(l);
            p.write_bytes(7, 20);
            let q = a.realloc(p, l, 32);
            assert_eq!(p, q, "20 and 32 bytes are one class");
            let l32 = Layout::from_size_align(32, 8).unwrap();
            let r = a.realloc(q, l32, 200 << 10);
            assert!((0..20).all(|i| *r.add(i) == 7));
            let lbig = Layout::from_size_align(200 << 10, 8).unwrap();
            let s = a.realloc(r, lbig, 10);
            assert!((0..10).all(|i| *s.add(i) == 7));
            a.dealloc(s, Layout::from_size_align(10, 8).unwrap());
        }
    }
}
