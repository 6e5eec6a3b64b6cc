//! Admission: a session slot taken under the server's cap, the session's own thread started
//! in it, and the slot given back when that thread ends.

use std::sync::atomic::Ordering;
use std::sync::mpsc::SyncSender;
use std::sync::Arc;
use std::thread::JoinHandle;

use crate::live::{Live, Shared};
use crate::outbox::{self, Inbox, WeakOutbox};
use crate::protocol::ClientMsg;
use crate::settings::default_settings;

/// Client messages waiting for the session thread, at most. The thread takes them within a
/// tick; this is more than the default rate limit lets through in two seconds (a burst of
/// 100, then 50 a second).
const INPUT_QUEUE: usize = 256;

impl Shared {
    /// Takes a session slot, or says why not.
    pub fn admit(&self) -> Result<(), String> {
        let max = self.config.max_sessions;
        self.live
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                (n < max).then_some(n + 1)
            })
            .map(|_| ())
            .map_err(|n| {
                format!(
                    "the server is full: {n} sessions are running (at most {max}); try again later"
                )
            })
    }
}

/// The tab's side of a running session.
pub struct Handle {
    /// Client messages to the session (at most [`INPUT_QUEUE`] waiting); dropping it ends
    /// the session.
    pub input: SyncSender<ClientMsg>,
    /// What the session reports.
    pub output: Inbox,
    /// For the socket's own replies, in order with the session's.
    pub replies: WeakOutbox,
    /// The session's thread.
    pub thread: JoinHandle<()>,
}

/// Starts a session in a slot taken with [`Shared::admit`]; the slot is given back when it
/// ends.
pub fn spawn(shared: Arc<Shared>) -> std::io::Result<Handle> {
    let (input, rx) = std::sync::mpsc::sync_channel(INPUT_QUEUE);
    let (tx, output) = outbox::channel(Arc::clone(&shared.traffic));
    let replies = tx.downgrade();
    let id = shared.started.fetch_add(1, Ordering::SeqCst) + 1;
    let thread_shared = Arc::clone(&shared);
    let spawned = std::thread::Builder::new()
        .name(format!("session-{id}"))
        .spawn(move || {
            let _slot = Slot(Arc::clone(&thread_shared));
            let settings = default_settings(&thread_shared.config);
            Live::new(thread_shared, id, settings, tx).run(rx);
        });
    match spawned {
        Ok(thread) => Ok(Handle {
            input,
            output,
            replies,
            thread,
        }),
        Err(e) => {
            shared.live.fetch_sub(1, Ordering::SeqCst);
            Err(e)
        }
    }
}

/// Gives a session's slot back when its thread ends, even by a panic.
struct Slot(Arc<Shared>);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.live.fetch_sub(1, Ordering::SeqCst);
        self.0.ended.notify_waiters();
    }
}
