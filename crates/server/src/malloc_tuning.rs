//! Keeps the server's memory flat while tabs come and go, on glibc.
//!
//! Each session is its own thread, and glibc gives threads their own malloc arenas (up to
//! eight per core). Sessions of different lengths end at different times, so each arena ends
//! up with free holes between the live blocks of other sessions, which it cannot give back:
//! the resident memory creeps up with every session, though nothing leaks. A session's big
//! blocks make it worse: the exact MQE's per-example arrays grow to megabytes, and the
//! recording's write buffers are large. glibc serves blocks above its mmap threshold with
//! their own mappings, given back whole when freed, but it *raises* that threshold to the
//! size of every mapped block freed (up to 32 MiB), so after the first session ends the big
//! blocks land in the arenas too, and their holes are the largest. Measured with
//! `coherence bench serve --clients 20 --seconds 120 --session-seconds 3` (816–818
//! sessions, 2-vCPU AMD EPYC, other builds running), resident memory every 10 s:
//!
//! | malloc | MiB at 10 s → 120 s, one run each |
//! |---|---|
//! | glibc's default (16 arenas here) | 39 → 59, rising 2 MiB every 10 s |
//! | 2 arenas, by `MALLOC_ARENA_MAX=2` | 28 → 39 |
//! | 2 arenas (this machine's cores) | 30 → 46; 29 → 41; 30 → 39 |
//! | 1 arena, by `MALLOC_ARENA_MAX=1` | 28 → 36; 28 → 36 |
//! | 2 arenas, mmap threshold fixed at 128 KiB (`MALLOC_MMAP_THRESHOLD_=131072`) | 25 → 27, flat |
//!
//! The hour-long soak (`coherence bench serve --clients 100 --seconds 3600`, sessions of
//! 300 s) held 350 MiB at 60 minutes with the arena cap alone, still rising; with the
//! threshold fixed as well it held 165 MiB at 10 minutes and 174 at 60, never above 194
//! (`docs/benchmarks.md`).
//!
//! So before it starts any thread the server caps the arenas at its cores' worth (sessions
//! tick at 10 Hz and spend little of it in malloc, so more arenas than cores buy nothing
//! here) and fixes the mmap threshold at glibc's own starting value, 128 KiB, which also
//! stops the raising. A big block then costs a `mmap` and a `munmap`, and growing it an
//! `mremap`, a few times per session. A `MALLOC_ARENA_MAX` or `MALLOC_MMAP_THRESHOLD_` set
//! by the user wins. Other allocators and platforms are left alone.

/// glibc's initial mmap threshold (`DEFAULT_MMAP_THRESHOLD_MIN`), kept fixed.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const MMAP_THRESHOLD: libc::c_int = 128 * 1024;

/// Caps glibc's malloc arenas at the number of cores and fixes its mmap threshold, each
/// unless the user's environment sets it.
pub(crate) fn tune() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    if std::env::var_os("MALLOC_ARENA_MAX").is_none() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let arenas = libc::c_int::try_from(cores).unwrap_or(libc::c_int::MAX);
        // SAFETY: mallopt only sets a tuning value of glibc's allocator; it is called here
        // before the server starts its threads, and a refusal (return value 0) only leaves
        // glibc's default in place.
        unsafe {
            libc::mallopt(libc::M_ARENA_MAX, arenas);
        }
    }
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    if std::env::var_os("MALLOC_MMAP_THRESHOLD_").is_none() {
        // SAFETY: as above.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
        }
    }
}
