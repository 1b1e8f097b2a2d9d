//! The C allocator's settings for this short-lived program (glibc on Linux only; elsewhere
//! nothing is changed).
//!
//! glibc serves blocks above a threshold (128 KiB at first, raised as such blocks are freed)
//! with their own `mmap`, and returns freed memory at the heap's top past another; each time
//! memory goes back to the kernel, the next block of that size faults its pages in again,
//! zeroed. The main job allocates and frees band buffers, masks and rasters of 0.5–30 MB by the
//! dozen, so the threshold is fixed at glibc's largest (32 MiB) and the heap kept: the process
//! holds what it freed until it exits (its peak is unchanged; farm-bench, 15 pairs against the
//! same binary without these settings: the main job's system time 0.175 → 0.133 s, its wall
//! time 0.974× — commit a3465f52). The library
//! crates (and the Python module) leave the allocator to their host.
//!
//! May touch: the process's `malloc` settings, once at start-up.

/// Sets the thresholds; call before any thread starts.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
pub fn tune() {
    const MMAP_THRESHOLD: libc::c_int = 32 << 20;
    const TRIM_THRESHOLD: libc::c_int = 1 << 30;
    // SAFETY: `mallopt` takes the allocator's own lock and only changes two parameters; a
    // value it refuses leaves the default in place (its return value says so, and then
    // nothing but speed differs).
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
        libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD);
    }
}

/// Nothing to set outside glibc.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn tune() {}
