//! `choreo live --serve`: a page that draws the live dancer as its frames are made. An HTTP
//! server (axum on a one-thread tokio runtime, on a thread of its own) answers two paths and
//! nothing else: `/`, the page (the HTML player's figure in its live mode), and `/frames`, a
//! WebSocket that sends every frame made from then on as the figure's points (little-endian
//! `f32` x, y, z). It listens on loopback unless told otherwise, takes at most
//! `max_clients` sockets at once, ignores whatever a client sends, and a client that is slow
//! skips frames rather than holding the dance up.

use anyhow::{Context, Result};
use axum::Router;
use axum::body::Bytes;
use axum::extract::State;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use tokio::sync::{broadcast, oneshot};

/// The page's path of the frames' WebSocket.
pub const FRAMES_PATH: &str = "/frames";
/// Frames a client may fall behind before it skips ahead (a second at 26 fps, and some).
const BACKLOG: usize = 64;
/// The largest message a client may send (all are ignored; a larger one closes its socket).
const MAX_CLIENT_MESSAGE: usize = 4096;

/// The running server; [`PageServer::finish`] ends every socket and stops it.
pub struct PageServer {
    address: SocketAddr,
    frames: broadcast::Sender<Bytes>,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

struct Shared {
    page: String,
    frames: broadcast::Sender<Bytes>,
    clients: AtomicUsize,
    max_clients: usize,
}

/// Counts a client while its socket lives.
struct ClientSlot(Arc<Shared>);

impl Drop for ClientSlot {
    fn drop(&mut self) {
        self.0.clients.fetch_sub(1, Ordering::SeqCst);
    }
}

impl PageServer {
    /// Listens on `listen` (port 0: any free one) and serves `page` and the frames from a
    /// thread of its own.
    ///
    /// # Errors
    /// The address cannot be listened on (taken, not this machine's), or the runtime cannot
    /// start.
    pub fn start(listen: SocketAddr, page: String, max_clients: usize) -> Result<PageServer> {
        let listener = std::net::TcpListener::bind(listen)
            .with_context(|| format!("cannot listen on {listen}"))?;
        listener.set_nonblocking(true)?;
        let address = listener.local_addr()?;
        let (frames, _) = broadcast::channel(BACKLOG);
        let shared = Arc::new(Shared {
            page,
            frames: frames.clone(),
            clients: AtomicUsize::new(0),
            max_clients,
        });
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .context("starting the page's server")?;
        let (stop, stopped) = oneshot::channel::<()>();
        let router = Router::new()
            .route("/", get(the_page))
            .route(FRAMES_PATH, get(frames_socket))
            // Browsers ask for one; an empty answer keeps their consoles free of 404s.
            .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
            .fallback(not_found)
            .with_state(shared);
        let thread = std::thread::Builder::new()
            .name("choreo-live-page".into())
            .spawn(move || {
                runtime.block_on(async move {
                    let Ok(listener) = tokio::net::TcpListener::from_std(listener) else {
                        return;
                    };
                    let server = axum::serve(listener, router).with_graceful_shutdown(async {
                        let _ = stopped.await;
                    });
                    if let Err(error) = server.await {
                        eprintln!("the live page's server stopped: {error}");
                    }
                });
            })
            .context("starting the page's server")?;
        Ok(PageServer {
            address,
            frames,
            stop: Some(stop),
            thread: Some(thread),
        })
    }

    /// Where it listens.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Sends a frame (the figure's points) to every client connected now.
    pub fn send(&self, points: &[[f32; 3]]) {
        let bytes: Vec<u8> = points
            .iter()
            .flatten()
            .flat_map(|value| value.to_le_bytes())
            .collect();
        // No client connected is no error: the frame is simply not seen.
        let _ = self.frames.send(Bytes::from(bytes));
    }

    /// Closes every client's socket (an empty frame tells each to) and stops the server.
    pub fn finish(mut self) {
        let _ = self.frames.send(Bytes::new());
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

async fn the_page(State(shared): State<Arc<Shared>>) -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        shared.page.clone(),
    )
        .into_response()
}

async fn not_found() -> Response {
    (
        StatusCode::NOT_FOUND,
        "not found: this server has / and /frames only\n",
    )
        .into_response()
}

async fn frames_socket(State(shared): State<Arc<Shared>>, upgrade: WebSocketUpgrade) -> Response {
    let taken = shared.clients.fetch_add(1, Ordering::SeqCst);
    let slot = ClientSlot(Arc::clone(&shared));
    if taken >= shared.max_clients {
        return (
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "{} clients watch already, the most this server takes\n",
                shared.max_clients
            ),
        )
            .into_response();
    }
    let frames = shared.frames.subscribe();
    upgrade
        .max_message_size(MAX_CLIENT_MESSAGE)
        .on_upgrade(move |socket| send_frames(socket, frames, slot))
}

/// Sends the frames to one client until the dance ends or the client goes.
async fn send_frames(
    mut socket: WebSocket,
    mut frames: broadcast::Receiver<Bytes>,
    _slot: ClientSlot,
) {
    loop {
        tokio::select! {
            frame = frames.recv() => match frame {
                Ok(frame) if frame.is_empty() => break,
                Ok(frame) => {
                    if socket.send(Message::Binary(frame)).await.is_err() {
                        return;
                    }
                }
                // Fallen behind: the frames it missed are gone; it goes on from the newest.
                Err(broadcast::error::RecvError::Lagged(_)) => {}
                Err(broadcast::error::RecvError::Closed) => break,
            },
            incoming = socket.recv() => match incoming {
                // Whatever a client says is not listened to; a close, an error or a message
                // past the limit ends its socket.
                Some(Ok(Message::Close(_))) | Some(Err(_)) | None => return,
                Some(Ok(_)) => {}
            },
        }
    }
    let _ = socket.send(Message::Close(None)).await;
}
