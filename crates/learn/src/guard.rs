//! Containing a panic inside a third-party decoder without printing it.
//!
//! The `parquet` and `mcap` crates panic on some damaged files (fuzzing found `expect`s and a
//! length underflow in their decoders after a single flipped byte). To the user that is a
//! damaged file, reported as one error naming it, not a crash: the readers run those calls
//! through [`catch_quietly`]. It lives here because both readers' crates (`analyze`,
//! `teach`) build on this one.

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Whether this thread is inside [`catch_quietly`].
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

static HOOK: Once = Once::new();

/// Runs `f`; a panic inside it gives `None` and prints nothing. Panics elsewhere, on this or
/// any other thread, are printed by the panic hook that was installed before, as always.
pub fn catch_quietly<T>(f: impl FnOnce() -> T) -> Option<T> {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let outer = QUIET.with(|q| q.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(outer));
    result.ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    static PRINTED: AtomicUsize = AtomicUsize::new(0);

    // One test: the panic hook is global, and no other test of this crate touches it.
    #[test]
    fn a_panic_inside_is_none_and_silent_while_others_still_reach_the_hook() {
        panic::set_hook(Box::new(|_| {
            PRINTED.fetch_add(1, Ordering::SeqCst);
        }));
        assert_eq!(catch_quietly(|| 7), Some(7));
        let caught: Option<()> = catch_quietly(|| panic!("damaged"));
        assert_eq!(caught, None);
        assert_eq!(
            PRINTED.load(Ordering::SeqCst),
            0,
            "the hook saw a contained panic"
        );
        assert!(!QUIET.with(Cell::get));
        // Nested: the inner call leaves the outer one quiet.
        let nested = catch_quietly(|| {
            let inner: Option<()> = catch_quietly(|| panic!("inner"));
            QUIET.with(Cell::get) && inner.is_none()
        });
        assert_eq!(nested, Some(true));
        // A panic anywhere else still goes to the hook installed before.
        let elsewhere = panic::catch_unwind(|| panic!("a bug"));
        assert!(elsewhere.is_err());
        assert_eq!(PRINTED.load(Ordering::SeqCst), 1);
        let _ = panic::take_hook();
    }
}
