//! The `pathwise` launcher, built inside the test package (see Cargo.toml).

/// Small blocks recycled per thread: the 1 kHz loop never reaches malloc after warm-up.
#[global_allocator]
static ALLOCATOR: pathwise_shared::rt_alloc::RtAllocator<std::alloc::System> =
    pathwise_shared::rt_alloc::RtAllocator::new(std::alloc::System);

fn main() {
    pathwise::main_entry()
}
