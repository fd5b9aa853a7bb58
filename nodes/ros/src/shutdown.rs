//! SIGINT/SIGTERM → one shared cancellation signal.
//!
//! Nodes select on [`Shutdown::wait`] in their loop, return from `main`'s task, and drop their
//! ros2-client node and context, which tells DDS peers that the participant left.

use std::sync::Arc;

use tokio::sync::watch;

/// A cloneable "please stop" flag with an async wait.
#[derive(Debug, Clone)]
pub struct Shutdown {
    tx: Arc<watch::Sender<bool>>,
    rx: watch::Receiver<bool>,
}

impl Default for Shutdown {
    fn default() -> Self {
        Self::new()
    }
}

impl Shutdown {
    /// A new, untriggered signal.
    pub fn new() -> Self {
        let (tx, rx) = watch::channel(false);
        Self {
            tx: Arc::new(tx),
            rx,
        }
    }

    /// Asks everyone holding a clone to stop.
    pub fn trigger(&self) {
        self.tx.send_replace(true);
    }

    /// Has [`Self::trigger`] been called?
    pub fn is_triggered(&self) -> bool {
        *self.rx.borrow()
    }

    /// Resolves once the signal is triggered (immediately if it already is).
    pub async fn wait(&self) {
        let mut rx = self.rx.clone();
        // `wait_for` only fails when the sender is gone, which cannot happen while `self`
        // holds it.
        let _ = rx.wait_for(|stop| *stop).await;
    }

    /// Spawns a task (on the current tokio runtime) that triggers the signal on SIGINT or
    /// SIGTERM. Fails if the signal handlers cannot be installed.
    pub fn install_signal_handlers(&self) -> std::io::Result<()> {
        use tokio::signal::unix::{signal, SignalKind};
        let mut int = signal(SignalKind::interrupt())?;
        let mut term = signal(SignalKind::terminate())?;
        let me = self.clone();
        tokio::spawn(async move {
            let name = tokio::select! {
                _ = int.recv() => "SIGINT",
                _ = term.recv() => "SIGTERM",
            };
            tracing::info!("{name} received, shutting down");
            me.trigger();
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn trigger_wakes_every_clone() {
        let s = Shutdown::new();
        let c = s.clone();
        assert!(!c.is_triggered());
        let waiter = tokio::spawn(async move { c.wait().await });
        s.trigger();
        waiter.await.unwrap();
        assert!(s.is_triggered());
        // Waiting after the fact returns at once.
        s.wait().await;
    }
}
