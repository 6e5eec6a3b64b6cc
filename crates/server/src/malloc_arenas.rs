//! Keeps the server's memory flat while tabs come and go, on glibc.
//!
//! Each session is its own thread, and glibc gives threads their own malloc arenas (up to
//! eight per core). Sessions of different lengths end at different times, so each arena ends
//! up with free holes between the live blocks of other sessions, which it cannot give back:
//! the resident memory creeps up with every session, though nothing leaks. Measured with
//! `coherence bench serve --clients 20 --seconds 120 --session-seconds 3` (816 sessions,
//! 2-vCPU AMD EPYC, other builds running), resident memory every 10 s:
//!
//! | arenas | MiB at 10 s → 120 s, one run each |
//! |---|---|
//! | glibc's default (16 here) | 39 → 59, rising 2 MiB every 10 s |
//! | 2, by `MALLOC_ARENA_MAX=2` | 28 → 39 |
//! | 2, by this module (this machine's cores) | 30 → 46; 29 → 41 |
//! | 1, by `MALLOC_ARENA_MAX=1` | 28 → 36; 28 → 36 |
//!
//! So the server caps them at its cores' worth before it starts any thread: sessions tick at
//! 10 Hz and spend little of it in malloc, so more arenas than cores buy nothing here (one
//! would be flatter still, at the price of one lock for every thread on a big machine). A
//! `MALLOC_ARENA_MAX` set by the user wins. Other allocators and platforms are left alone.

/// Caps glibc's malloc arenas at the number of cores, unless `MALLOC_ARENA_MAX` is set.
pub(crate) fn limit() {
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
}
