//! A cap on the connections one port holds open at once, shared by the REST and gRPC listeners.
//!
//! Each accepted connection holds one slot until it is dropped. At the cap the listener stops
//! accepting, so new connections wait in the kernel's listen backlog (and are served as slots
//! free) instead of being accepted and reset: a client sees a slow connect, not a refused one.
//! A connection must send its first byte within the client timeout or it is closed, on both
//! ports (a gRPC client that never sends the HTTP/2 preface would otherwise hold its slot for
//! good: HTTP/2 keepalive starts only after the preface); later silence is bounded by the
//! header-read timeout on REST ([`super::http`]) and HTTP/2 keepalive on gRPC.

use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use futures_util::Stream;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tonic::transport::server::{Connected, TcpConnectInfo};

/// TCP keepalive probes on every accepted connection: dead peers (a controller that lost power,
/// a NAT that forgot the flow) are found and their slots freed.
pub const TCP_KEEPALIVE: Duration = Duration::from_secs(60);
/// Pause after a failed `accept` (most often the process is out of file descriptors), so the
/// loop does not spin while connections close; axum's `serve` does the same.
const ACCEPT_RETRY: Duration = Duration::from_millis(50);

/// The slots of one listener.
#[derive(Debug, Clone)]
pub struct ConnectionLimit {
    slots: Arc<Semaphore>,
    max: usize,
    first_byte_within: Duration,
}

/// A connection counted against its listener's limit until it is dropped.
#[derive(Debug)]
pub struct Counted<T> {
    io: T,
    _slot: OwnedSemaphorePermit,
    /// Until the peer's first byte: when it must have come.
    first_byte_by: Option<Pin<Box<tokio::time::Sleep>>>,
}

impl ConnectionLimit {
    pub fn new(max_connections: usize, first_byte_within: Duration) -> Self {
        let max = max_connections.max(1);
        Self {
            slots: Arc::new(Semaphore::new(max)),
            max,
            first_byte_within,
        }
    }

    /// Connections open now.
    pub fn open(&self) -> usize {
        self.max - self.slots.available_permits()
    }

    /// The next connection, once a slot is free; accept errors are logged and retried, never
    /// returned, so that a full descriptor table does not stop the server.
    pub async fn accept(&self, listener: &TcpListener) -> Counted<TcpStream> {
        let slot = Arc::clone(&self.slots)
            .acquire_owned()
            .await
            .expect("the connection semaphore is never closed");
        loop {
            match listener.accept().await {
                Ok((stream, _)) => {
                    configure(&stream);
                    return Counted {
                        io: stream,
                        _slot: slot,
                        first_byte_by: Some(Box::pin(tokio::time::sleep(self.first_byte_within))),
                    };
                }
                Err(e) => {
                    tracing::warn!(error = %e, "accepting a connection failed");
                    tokio::time::sleep(ACCEPT_RETRY).await;
                }
            }
        }
    }

    /// The listener's connections as the stream tonic serves.
    pub fn incoming(
        self,
        listener: TcpListener,
    ) -> impl Stream<Item = io::Result<Counted<TcpStream>>> {
        futures_util::stream::unfold((self, listener), |(limit, listener)| async move {
            let stream = limit.accept(&listener).await;
            Some((Ok(stream), (limit, listener)))
        })
    }
}

/// Small replies (a health check, an error) go out at once rather than after Nagle's delay,
/// and keepalive finds dead peers.
fn configure(stream: &TcpStream) {
    if let Err(e) = stream.set_nodelay(true) {
        tracing::debug!(error = %e, "TCP_NODELAY");
    }
    let keepalive = socket2::TcpKeepalive::new().with_time(TCP_KEEPALIVE);
    if let Err(e) = socket2::SockRef::from(stream).set_tcp_keepalive(&keepalive) {
        tracing::debug!(error = %e, "TCP keepalive");
    }
}

impl<T: AsyncRead + Unpin> AsyncRead for Counted<T> {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        let before = buf.filled().len();
        let read = Pin::new(&mut this.io).poll_read(cx, buf);
        if let Some(deadline) = &mut this.first_byte_by {
            match &read {
                Poll::Ready(Ok(())) if buf.filled().len() > before => this.first_byte_by = None,
                Poll::Pending if deadline.as_mut().poll(cx).is_ready() => {
                    return Poll::Ready(Err(io::Error::new(
                        io::ErrorKind::TimedOut,
                        "the client sent nothing within the client timeout",
                    )));
                }
                _ => {}
            }
        }
        read
    }
}

impl<T: AsyncWrite + Unpin> AsyncWrite for Counted<T> {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.get_mut().io).poll_write(cx, buf)
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().io).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().io).poll_shutdown(cx)
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.get_mut().io).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.io.is_write_vectored()
    }
}

impl Connected for Counted<TcpStream> {
    type ConnectInfo = TcpConnectInfo;

    fn connect_info(&self) -> Self::ConnectInfo {
        self.io.connect_info()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn at_the_limit_the_next_connection_waits_for_a_slot() {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let limit = ConnectionLimit::new(1, Duration::from_secs(60));
        let _a = TcpStream::connect(addr).await.unwrap();
        let _b = TcpStream::connect(addr).await.unwrap();
        let first = limit.accept(&listener).await;
        assert_eq!(limit.open(), 1);
        let second = tokio::time::timeout(Duration::from_millis(200), limit.accept(&listener));
        assert!(second.await.is_err(), "accepted past the limit");
        drop(first);
        let second = tokio::time::timeout(Duration::from_secs(5), limit.accept(&listener))
            .await
            .expect("a freed slot admits the waiting connection");
        assert_eq!(limit.open(), 1);
        drop(second);
        assert_eq!(limit.open(), 0);
    }

    #[tokio::test]
    async fn a_connection_that_stays_silent_is_closed_and_one_that_talks_is_not() {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let limit = ConnectionLimit::new(4, Duration::from_millis(200));
        let _silent = TcpStream::connect(addr).await.unwrap();
        let mut silent = limit.accept(&listener).await;
        let mut buf = [0u8; 8];
        let e = tokio::time::timeout(Duration::from_secs(5), silent.read(&mut buf))
            .await
            .expect("the deadline fired")
            .unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::TimedOut);

        let mut talking = TcpStream::connect(addr).await.unwrap();
        let mut served = limit.accept(&listener).await;
        talking.write_all(b"x").await.unwrap();
        assert_eq!(served.read(&mut buf).await.unwrap(), 1);
        // Past the first byte, silence is the protocol's business.
        let later = tokio::time::timeout(Duration::from_millis(400), served.read(&mut buf)).await;
        assert!(
            later.is_err(),
            "a connection that talked was cut: {later:?}"
        );
    }
}
