//! Serving connections: one over stdin/stdout, or many over TCP (a thread each).

use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::protocol::{Connection, Control, write_line_error};
use crate::{BridgeError, Result, Served};

/// Longest request line read (a tap of 1000 samples x 100 channels is about 2 MB).
pub const MAX_LINE_BYTES: usize = 16 << 20;
/// Most TCP clients served at once; more are told so and disconnected.
pub const MAX_CLIENTS: usize = 64;

/// Why a connection ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// The client said `bye`.
    Bye,
    /// The input ended between messages.
    Eof,
    /// The input ended in the middle of a message (the partial line is dropped).
    Dropped,
}

/// Serves one connection: reads request lines from `input` until `bye` or its end,
/// writing one reply line per request to `output` (flushed after each reply).
///
/// Malformed lines (not JSON, not UTF-8, too long) get an error reply and the
/// connection carries on. Errors only when reading or writing fails.
pub fn serve_lines<R: BufRead, W: Write>(
    served: &Served,
    mut input: R,
    output: W,
) -> Result<Ended> {
    let mut output = BufWriter::new(output);
    let mut conn = Connection::new(served);
    let mut line = Vec::with_capacity(64 * 1024);
    let mut reply = Vec::with_capacity(64 * 1024);
    let io = |what: &str| {
        let what = what.to_string();
        move |source| BridgeError::Io { what, source }
    };
    loop {
        line.clear();
        reply.clear();
        let n = (&mut input)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut line)
            .map_err(io("reading a request"))?;
        if n == 0 {
            return Ok(Ended::Eof);
        }
        if line.last() != Some(&b'\n') {
            if line.len() <= MAX_LINE_BYTES {
                // The input ended mid-line: the client went away mid-message.
                return Ok(Ended::Dropped);
            }
            // Too long: skip to the end of this line, then carry on.
            let mut skipped = Vec::new();
            loop {
                skipped.clear();
                let m = (&mut input)
                    .take(1 << 20)
                    .read_until(b'\n', &mut skipped)
                    .map_err(io("reading a request"))?;
                if m == 0 {
                    return Ok(Ended::Dropped);
                }
                if skipped.last() == Some(&b'\n') {
                    break;
                }
            }
            write_line_error(
                &mut reply,
                &format!("the line is longer than {MAX_LINE_BYTES} bytes"),
            );
        } else {
            let text = trim(&line);
            if text.is_empty() {
                continue;
            }
            if conn.handle(text, &mut reply) == Control::Close {
                output.write_all(&reply).map_err(io("writing a reply"))?;
                output.flush().map_err(io("writing a reply"))?;
                return Ok(Ended::Bye);
            }
        }
        output.write_all(&reply).map_err(io("writing a reply"))?;
        output.flush().map_err(io("writing a reply"))?;
    }
}

fn trim(line: &[u8]) -> &[u8] {
    let end = line
        .iter()
        .rposition(|b| !b.is_ascii_whitespace())
        .map_or(0, |i| i + 1);
    &line[..end]
}

/// Serves stdin/stdout until `bye` or the end of stdin.
pub fn serve_stdio(served: &Served) -> Result<Ended> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    serve_lines(served, stdin.lock(), stdout.lock())
}

/// Binds `addr`; refuses a non-loopback address unless `allow_remote`.
pub fn bind(addr: SocketAddr, allow_remote: bool) -> Result<TcpListener> {
    if !addr.ip().is_loopback() && !allow_remote {
        return Err(BridgeError::field(
            "listen",
            format!(
                "{addr} is not a loopback address; the bridge listens on 127.0.0.1 or ::1 unless told otherwise"
            ),
        ));
    }
    TcpListener::bind(addr).map_err(|source| BridgeError::Io {
        what: format!("binding {addr}"),
        source,
    })
}

/// Serves every client of `listener`, each on its own thread, until the process ends.
/// A client that fails or disconnects (even mid-message) ends only its own connection.
pub fn serve_tcp(served: Arc<Served>, listener: TcpListener) -> Result<()> {
    let active = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        let stream = match stream {
            Ok(s) => s,
            Err(e) => {
                tracing::warn!("accepting a client failed: {e}");
                continue;
            }
        };
        if active.fetch_add(1, Ordering::SeqCst) >= MAX_CLIENTS {
            active.fetch_sub(1, Ordering::SeqCst);
            refuse(stream);
            continue;
        }
        let served = Arc::clone(&served);
        let active = Arc::clone(&active);
        let spawned = std::thread::Builder::new()
            .name("abp-bridge-client".into())
            .spawn(move || {
                serve_client(&served, stream);
                active.fetch_sub(1, Ordering::SeqCst);
            });
        if let Err(e) = spawned {
            tracing::warn!("starting a client thread failed: {e}");
        }
    }
    Ok(())
}

fn refuse(mut stream: TcpStream) {
    let mut reply = Vec::new();
    write_line_error(
        &mut reply,
        &format!("the server already serves {MAX_CLIENTS} clients"),
    );
    let _ = stream.write_all(&reply);
}

fn serve_client(served: &Served, stream: TcpStream) {
    let peer = stream
        .peer_addr()
        .map_or_else(|_| "?".to_string(), |a| a.to_string());
    // Replies go out as soon as they are written: one small message per contact.
    if let Err(e) = stream.set_nodelay(true) {
        tracing::warn!("{peer}: TCP_NODELAY: {e}");
    }
    let reader = match stream.try_clone() {
        Ok(s) => BufReader::with_capacity(64 * 1024, s),
        Err(e) => {
            tracing::warn!("{peer}: {e}");
            return;
        }
    };
    match serve_lines(served, reader, stream) {
        Ok(ended) => tracing::info!("{peer}: connection ended ({ended:?})"),
        Err(e) => tracing::info!("{peer}: connection ended: {e}"),
    }
}
