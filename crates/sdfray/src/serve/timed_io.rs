//! [`TimedIo`]: a connection whose writes must make progress. hyper bounds how
//! long a client may take to send a request's head, not how long it may take
//! to read the answer: a client that sends requests and never reads kept its
//! connection, and its place among the [`MAX_CONNECTIONS`](super::api::MAX_CONNECTIONS),
//! for as long as it stayed, and a few hundred such locked everyone else out.
//! Here a write that has waited the idle time for the client to take any of it
//! fails, and hyper closes the connection.
//!
//! Rejected: a deadline on the whole response (a large image to a slow but
//! reading client is fine), and a crate for it (`tokio-io-timeout`: a
//! dependency for forty lines).

use std::io;
use std::pin::Pin;
use std::task::{Context, Poll};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::time::{Instant, Sleep};

/// `io`, whose writes fail once one has waited `idle` without the client
/// taking a byte.
pub struct TimedIo<T> {
    io: T,
    idle: Duration,
    /// Armed when a write first waits; disarmed when one goes through.
    deadline: Pin<Box<Sleep>>,
    waiting: bool,
}

impl<T> TimedIo<T> {
    pub fn new(io: T, idle: Duration) -> TimedIo<T> {
        TimedIo { io, idle, deadline: Box::pin(tokio::time::sleep(idle)), waiting: false }
    }

    /// What a write (or flush) that returned `poll` means: through, it
    /// disarms the deadline; waiting, it arms it the first time and fails once
    /// it has passed.
    fn progress<R>(&mut self, cx: &mut Context<'_>, poll: Poll<io::Result<R>>) -> Poll<io::Result<R>> {
        if poll.is_ready() {
            self.waiting = false;
            return poll;
        }
        if !self.waiting {
            self.waiting = true;
            self.deadline.as_mut().reset(Instant::now() + self.idle);
        }
        match self.deadline.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "the client took none of the response for the idle time",
            ))),
            Poll::Pending => Poll::Pending,
        }
    }
}

impl<T: AsyncRead + Unpin> AsyncRead for TimedIo<T> {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.io).poll_read(cx, buf)
    }
}

impl<T: AsyncWrite + Unpin> AsyncWrite for TimedIo<T> {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.io).poll_write(cx, buf);
        self.progress(cx, poll)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let poll = Pin::new(&mut self.io).poll_flush(cx);
        self.progress(cx, poll)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.io).poll_shutdown(cx)
    }
}
