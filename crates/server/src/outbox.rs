//! A session's messages to its tab: one bounded queue in order, in which ticks give way when
//! the tab falls behind and nothing else does.
//!
//! A tick is superseded by the next one (a tab that is behind draws only the latest robot
//! position), so a tick finding [`TICK_ROOM`] messages already waiting is dropped. Every other
//! message — hello, mode changes, laps, regions, solo laps, errors, bye — is something the
//! page needs and is never dropped: if one finds the queue full ([`OUTBOX`]), the tab is too
//! far behind to be served and is disconnected instead ([`Outbox::lost`] fires). Ticks and
//! other messages are counted apart ([`Traffic`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use tokio::sync::mpsc::error::TrySendError;
use tokio::sync::{mpsc, Notify};

use crate::protocol::ServerMsg;

/// Messages waiting for one tab, at most: six seconds of ticks at 10 Hz plus the few other
/// messages a session sends meanwhile. The largest message, a solo lap's path, is about
/// 45 kB, so a session holds at most a few MB however slow its tab.
pub const OUTBOX: usize = 64;
/// A tick is queued only while fewer than this many messages wait (two seconds of ticks):
/// a tab further behind gets the next tick instead, and the rest of the queue stays free
/// for the messages that may not be dropped.
pub const TICK_ROOM: usize = 20;

/// Counts of what tabs were not sent, over every session of a server.
#[derive(Debug, Default)]
pub struct Traffic {
    /// Ticks dropped for tabs that were behind.
    pub dropped_ticks: AtomicU64,
    /// Other messages not sent because their tab was too far behind (it is disconnected).
    pub dropped_messages: AtomicU64,
    /// Sessions whose tab was disconnected for falling behind.
    pub sessions_behind: AtomicU64,
}

/// The sending side, held by the session thread.
pub struct Outbox {
    tx: mpsc::Sender<ServerMsg>,
    lost: Arc<Notify>,
    traffic: Arc<Traffic>,
}

/// A second sending side for the socket's own replies (refused input) that does not keep the
/// queue open: once the session's [`Outbox`] is dropped, the tab's queue ends.
pub struct WeakOutbox {
    tx: mpsc::WeakSender<ServerMsg>,
    lost: Arc<Notify>,
    traffic: Arc<Traffic>,
}

/// The receiving side, held by the socket.
pub struct Inbox {
    /// Messages in order; `None` once the session has ended and the queue is empty.
    pub messages: mpsc::Receiver<ServerMsg>,
    /// Fires when a message that may not be dropped found the queue full.
    pub lost: Arc<Notify>,
}

/// A new queue counting into `traffic`.
pub fn channel(traffic: Arc<Traffic>) -> (Outbox, Inbox) {
    let (tx, messages) = mpsc::channel(OUTBOX);
    let lost = Arc::new(Notify::new());
    (
        Outbox {
            tx,
            lost: Arc::clone(&lost),
            traffic,
        },
        Inbox { messages, lost },
    )
}

fn push(tx: &mpsc::Sender<ServerMsg>, lost: &Notify, traffic: &Traffic, msg: ServerMsg) {
    let waiting = tx.max_capacity() - tx.capacity();
    if matches!(msg, ServerMsg::Tick(_)) && waiting >= TICK_ROOM {
        traffic.dropped_ticks.fetch_add(1, Ordering::Relaxed);
        return;
    }
    match tx.try_send(msg) {
        Ok(()) | Err(TrySendError::Closed(_)) => {}
        Err(TrySendError::Full(msg)) => {
            let counter = match msg {
                ServerMsg::Tick(_) => &traffic.dropped_ticks,
                _ => &traffic.dropped_messages,
            };
            counter.fetch_add(1, Ordering::Relaxed);
            // A stored permit: the socket sees it even if it is not waiting right now.
            lost.notify_one();
        }
    }
}

impl Outbox {
    /// Queues `msg` (see the module's rules).
    pub fn push(&self, msg: ServerMsg) {
        push(&self.tx, &self.lost, &self.traffic, msg);
    }

    /// The socket's handle on this queue.
    pub fn downgrade(&self) -> WeakOutbox {
        WeakOutbox {
            tx: self.tx.downgrade(),
            lost: Arc::clone(&self.lost),
            traffic: Arc::clone(&self.traffic),
        }
    }
}

impl WeakOutbox {
    /// Queues `msg` behind the session's messages; nothing once the session has ended.
    pub fn push(&self, msg: ServerMsg) {
        if let Some(tx) = self.tx.upgrade() {
            push(&tx, &self.lost, &self.traffic, msg);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::TickMsg;

    fn tick(n: u64) -> ServerMsg {
        ServerMsg::Tick(Box::new(TickMsg {
            tick: n,
            lap: 1,
            pose: [0.0; 3],
            sensors: [0.0; 8],
            action: [0.0; 2],
            teacher: false,
            mqe: None,
            examples: 0,
        }))
    }

    fn event(n: u32) -> ServerMsg {
        ServerMsg::State {
            mode: "running",
            lap: n,
        }
    }

    #[tokio::test]
    async fn ticks_give_way_and_events_are_kept_in_order_until_the_queue_is_full() {
        let traffic = Arc::new(Traffic::default());
        let (out, mut inbox) = channel(Arc::clone(&traffic));
        for n in 0..100 {
            out.push(tick(n));
        }
        let count = |c: &AtomicU64| c.load(Ordering::Relaxed);
        assert_eq!(count(&traffic.dropped_ticks), 100 - TICK_ROOM as u64);
        // Events still fit, behind the ticks, up to the queue's size.
        for n in 0..(OUTBOX - TICK_ROOM) as u32 {
            out.push(event(n));
        }
        assert_eq!(count(&traffic.dropped_messages), 0);
        let mut got = Vec::new();
        while let Ok(m) = inbox.messages.try_recv() {
            got.push(m);
        }
        assert_eq!(got.len(), OUTBOX);
        assert!(got[..TICK_ROOM]
            .iter()
            .enumerate()
            .all(|(i, m)| matches!(m, ServerMsg::Tick(t) if t.tick == i as u64)));
        assert!(got[TICK_ROOM..]
            .iter()
            .enumerate()
            .all(|(i, m)| *m == event(i as u32)));
        assert_eq!(count(&traffic.dropped_ticks), 100 - TICK_ROOM as u64);
    }

    #[tokio::test]
    async fn an_event_that_finds_the_queue_full_says_the_tab_is_lost() {
        let traffic = Arc::new(Traffic::default());
        let (out, inbox) = channel(Arc::clone(&traffic));
        for n in 0..OUTBOX as u32 {
            out.push(event(n));
        }
        let wait = std::time::Duration::from_millis(20);
        let fired = |inbox: &Inbox| {
            let lost = Arc::clone(&inbox.lost);
            async move { tokio::time::timeout(wait, lost.notified()).await.is_ok() }
        };
        assert!(!fired(&inbox).await);
        out.downgrade().push(event(0));
        assert_eq!(traffic.dropped_messages.load(Ordering::Relaxed), 1);
        assert_eq!(traffic.dropped_ticks.load(Ordering::Relaxed), 0);
        assert!(fired(&inbox).await, "told even though nobody was waiting");
    }

    #[tokio::test]
    async fn the_queue_ends_with_the_session() {
        let (out, mut inbox) = channel(Arc::default());
        let weak = out.downgrade();
        out.push(event(1));
        drop(out);
        weak.push(event(2));
        assert_eq!(inbox.messages.recv().await, Some(event(1)));
        assert_eq!(inbox.messages.recv().await, None);
    }
}
