//! One connection: its head read within [`HEAD_TIME`] of accept, one
//! answer, a clean close.

use super::{ANSWER_TIME, CHUNK, HEAD_TIME, MAX_CONNECTIONS, MAX_HEAD, Shared, TIMEOUT};
use super::{edit, files};
use crazy_tools::http::{self, Head, Method, Plan, Read};
use std::io::{ErrorKind, Read as _, Seek, SeekFrom, Write};
use std::net::{Shutdown, TcpStream};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant, UNIX_EPOCH};

/// After the answer: how long, and how many bytes, of what the client
/// still sends are read and dropped, so that closing does not reset the
/// connection (the kernel sends RST when unread bytes are left) and the
/// client gets the answer.
const DRAIN_TIME: Duration = Duration::from_secs(2);
const DRAIN_BYTES: usize = 1024 * 1024;

/// Reads the head in a head slot, then answers: refusals and 503 in the
/// head slot, everything else in an answer slot.
pub(super) fn handle(stream: TcpStream, id: u64, shared: &Shared) {
    let accepted = Instant::now();
    let head = read_head(&stream, accepted + HEAD_TIME);
    let (head, rest) = match head {
        Ok(h) => h,
        Err(code) => {
            if let Some(code) = code {
                let _ = short(&stream, code, "", &[]);
                close(&stream);
            }
            shared.leave_heads(id);
            return;
        }
    };
    if shared.answering.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
        shared.answering.fetch_sub(1, Ordering::SeqCst);
        let _ = short(&stream, 503, "busy", &[]);
        close(&stream);
        shared.leave_heads(id);
        return;
    }
    shared.leave_heads(id);
    let _ = answer(&stream, &head, &rest, shared);
    close(&stream);
    shared.answering.fetch_sub(1, Ordering::SeqCst);
}

/// The head and the bytes read after it (a PUT's body begins there), or
/// the status to refuse it with (none: the client left, or the connection
/// was closed to make room).
fn read_head(mut stream: &TcpStream, deadline: Instant) -> Result<(Head, Vec<u8>), Option<u16>> {
    // On the thread's stack, as the file's chunk is: mimalloc commits a
    // thread's heap in large steps (a 64 KiB buffer there cost 1.2 MB
    // resident a connection, measured), a stack only the pages touched.
    let mut buf = [0u8; MAX_HEAD];
    let mut n = 0;
    // Bounded: each pass reads at least a byte of at most MAX_HEAD, or
    // ends; and the whole by the deadline.
    loop {
        match http::read_head(&buf[..n]) {
            Read::Head { head, len } => return Ok((*head, buf[len..n].to_vec())),
            Read::Refused(r) => return Err(Some(r.status())),
            // `More` only below MAX_HEAD: there is room.
            Read::More => {}
        }
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(Some(408));
        }
        stream.set_read_timeout(Some(left)).map_err(|_| None)?;
        match stream.read(&mut buf[n..]) {
            Ok(0) => return Err(None),
            Ok(k) => n += k,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return Err(Some(408));
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => return Err(None),
        }
    }
}

/// Says no more, then reads what the client still sends (bounded) until it
/// closes too.
fn close(stream: &TcpStream) {
    let _ = stream.shutdown(Shutdown::Write);
    let until = Instant::now() + DRAIN_TIME;
    let mut buf = [0u8; 4096];
    let mut left = DRAIN_BYTES;
    while left > 0 {
        let t = until.saturating_duration_since(Instant::now());
        if t.is_zero() || stream.set_read_timeout(Some(t)).is_err() {
            break;
        }
        match (&mut &*stream).read(&mut buf) {
            Ok(0) => break,
            Ok(k) => left = left.saturating_sub(k),
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => break,
        }
    }
}

fn reason(code: u16) -> &'static str {
    match code {
        200 => "OK",
        201 => "Created",
        206 => "Partial Content",
        304 => "Not Modified",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        411 => "Length Required",
        413 => "Content Too Large",
        414 => "URI Too Long",
        415 => "Unsupported Media Type",
        416 => "Range Not Satisfiable",
        422 => "Unprocessable Content",
        428 => "Precondition Required",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "Error",
    }
}

/// Writes a status line and headers.
fn head_of(mut stream: &TcpStream, code: u16, fields: &[(&str, String)]) -> std::io::Result<()> {
    stream.set_write_timeout(Some(TIMEOUT))?;
    let mut s = format!("HTTP/1.1 {code} {}\r\n", reason(code));
    for (k, v) in fields {
        s += &format!("{k}: {v}\r\n");
    }
    s += "Cache-Control: no-cache\r\nConnection: close\r\n\r\n";
    stream.write_all(s.as_bytes())
}

/// A text answer's head alone (to a HEAD): its length, and `extra`.
pub(super) fn text_answer(
    stream: &TcpStream,
    code: u16,
    len: usize,
    extra: &[(&str, String)],
) -> std::io::Result<()> {
    let mut fields = vec![("Content-Length", len.to_string())];
    fields.extend(extra.iter().cloned());
    head_of(stream, code, &fields)
}

/// A short text answer (an error's, `/_watch`'s, an edited file's).
pub(super) fn short(
    mut stream: &TcpStream,
    code: u16,
    body: &str,
    extra: &[(&str, String)],
) -> std::io::Result<()> {
    let body = if body.is_empty() { reason(code) } else { body };
    let mut fields = vec![
        ("Content-Type", "text/plain; charset=utf-8".to_string()),
        ("Content-Length", body.len().to_string()),
    ];
    fields.extend(extra.iter().cloned());
    head_of(stream, code, &fields)?;
    stream.write_all(body.as_bytes())?;
    stream.flush()
}

/// The answer to a head that was read (`rest`: the bytes after it).
fn answer(stream: &TcpStream, head: &Head, rest: &[u8], shared: &Shared) -> std::io::Result<()> {
    let until = Instant::now() + ANSWER_TIME;
    if let Some(ed) = &shared.edit
        && head.path.starts_with("/_edit/")
    {
        return edit::answer(stream, head, rest, ed, until);
    }
    if head.method == Method::Put {
        let _ = short(stream, 405, "", &[]);
        return Ok(());
    }
    let get = head.method == Method::Get;
    let text = |code, body: &str| {
        if get {
            short(stream, code, body, &[])
        } else {
            head_of(stream, code, &[("Content-Length", body.len().to_string())])
        }
    };
    if head.path == "/_watch" {
        let build = shared.build.load(Ordering::SeqCst);
        return if build > 0 {
            text(200, &build.to_string())
        } else {
            text(404, "not watching")
        };
    }
    let Some((path, mut file, len, modified)) = files::open(&shared.root, &head.path) else {
        return text(404, "not found");
    };
    let secs = modified
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map(|d| d.as_secs());
    let mut fields = vec![("Accept-Ranges", "bytes".to_string())];
    if let Some(s) = secs {
        fields.push(("Last-Modified", http::format_date(s)));
    }
    let (code, first, count) = match http::plan(head, len, secs) {
        Plan::NotModified => return head_of(stream, 304, &fields),
        Plan::Unsatisfiable => {
            fields.push(("Content-Range", format!("bytes */{len}")));
            return short(stream, 416, "", &fields);
        }
        Plan::Whole => (200, 0, len),
        Plan::Part { first, last } => {
            fields.push(("Content-Range", format!("bytes {first}-{last}/{len}")));
            (206, first, last - first + 1)
        }
    };
    fields.push(("Content-Type", files::content_type(&path).to_string()));
    fields.push(("Content-Length", count.to_string()));
    head_of(stream, code, &fields)?;
    if !get {
        return Ok(());
    }
    file.seek(SeekFrom::Start(first))?;
    send(stream, &mut file, count, until)
}

/// Sends `count` bytes of `file` a [`CHUNK`] at a time, each write within
/// [`TIMEOUT`] and the whole by `until`. A file that shrank meanwhile ends
/// the answer short (the client sees fewer bytes than announced).
fn send(mut stream: &TcpStream, file: &mut std::fs::File, count: u64, until: Instant) -> std::io::Result<()> {
    let mut buf = [0u8; CHUNK];
    let mut left = count;
    // Bounded: `left` falls by at least a byte a pass, or the pass ends it.
    while left > 0 {
        let want = buf.len().min(usize::try_from(left).unwrap_or(usize::MAX));
        let got = match file.read(&mut buf[..want]) {
            Ok(0) => return Err(ErrorKind::UnexpectedEof.into()),
            Ok(k) => k,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        let mut out = &buf[..got];
        while !out.is_empty() {
            let t = until.saturating_duration_since(Instant::now()).min(TIMEOUT);
            if t.is_zero() {
                return Err(ErrorKind::TimedOut.into());
            }
            stream.set_write_timeout(Some(t))?;
            match stream.write(out) {
                Ok(0) => return Err(ErrorKind::WriteZero.into()),
                Ok(k) => out = &out[k..],
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        left -= got as u64;
    }
    stream.flush()
}
