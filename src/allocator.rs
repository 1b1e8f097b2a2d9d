//! The program's memory allocator: mimalloc, for its arenas on transparent huge pages.
//!
//! The main job touches about 210 MB (the 48 MB heights and label grid, masks, the reachable
//! sets' grids, raster buffers). Under glibc's malloc every 4 KiB page of it faulted in once,
//! zeroed by the kernel: 57 thousand page faults, a seventh of the job's CPU time. mimalloc
//! reserves its arena in one block and asks for transparent huge pages on it
//! (`MADV_HUGEPAGE`, which this kernel's `madvise` THP setting honours), so the same memory
//! arrives in 2 MiB pages: about 430 faults, system time 0.14 → 0.06 s, the main job's wall
//! time 0.89× and CPU 0.91× (farm-bench, 31 pairs against the glibc build, 2-core VM,
//! 2026-12-25); its peak resident memory is larger (290 against 212 MiB: huge pages are
//! resident whole, and freed memory is kept for reuse). It replaces glibc's mmap and trim
//! thresholds, which this module used to set (commit a3465f52). The library crates and the
//! Python module leave the allocator to their host.
//!
//! May touch: the process's global allocator, nothing else.

/// The global allocator of the `axel` program.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
