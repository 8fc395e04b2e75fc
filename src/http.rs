//! HTTP/1.x request heads as `crazy-tools serve` reads them, and what a
//! file's answer is: pure functions over bytes, so that they can be fuzzed
//! (`fuzz/fuzz_targets/http_head.rs`) and tested without a socket.
//!
//! A head is the request line and the header lines up to the first empty
//! line, each ended by LF or CR LF (RFC 9112 §2.2 allows a bare LF), all
//! within [`MAX_HEAD`] bytes. What is read and what is refused:
//!
//! - a request line of exactly `METHOD SP TARGET SP HTTP/1.x`: anything else
//!   (HTTP/0.9's `GET /` without a version among them) is 400, another
//!   version 505; a method other than GET, HEAD and PUT is 405 (PUT is
//!   read for the editor, `crazy-tools edit`; `serve` answers it 405);
//! - a target that starts with `/`; its path is what comes before `?` or `#`;
//! - every line UTF-8 without control characters (a tab is allowed in a
//!   value), every header `name: value` with a token for a name: else 400;
//! - a head that does not end within [`MAX_HEAD`] bytes: 414 when its
//!   request line does not, else 431 (it is never acted on cut short).
//!
//! Of the headers only `Range`, `If-Range` and `If-Modified-Since` mean
//! something here ([`plan`]), and for the editor's PUT `Content-Length`,
//! `Transfer-Encoding` and `X-Crazy-Token` (kept as sent);
//! the rest are checked and passed over.

/// The most bytes of a request's line and headers, the empty line included.
pub const MAX_HEAD: usize = 8 * 1024;

/// The methods answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The file.
    Get,
    /// The file's headers only.
    Head,
    /// A file's new bytes (the editor's save; `serve` refuses it).
    Put,
}

/// A request head that was read whole and is one this server answers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Head {
    /// GET or HEAD.
    pub method: Method,
    /// The target's path (before `?` or `#`), still percent-encoded; it
    /// starts with `/`.
    pub path: String,
    /// The `Range` header's value.
    pub range: Option<String>,
    /// The `If-Range` header's value.
    pub if_range: Option<String>,
    /// The `If-Modified-Since` header's value.
    pub if_modified_since: Option<String>,
    /// The `Content-Length` header's value.
    pub content_length: Option<String>,
    /// The `Transfer-Encoding` header's value.
    pub transfer_encoding: Option<String>,
    /// The `X-Crazy-Token` header's value: the editor's secret.
    pub token: Option<String>,
}

/// Why a head is refused: each is one status code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// 400: not a request line, a header that is not one, not UTF-8.
    BadRequest,
    /// 405: a method other than GET, HEAD and PUT.
    MethodNotAllowed,
    /// 414: the request line does not end within [`MAX_HEAD`] bytes.
    UriTooLong,
    /// 431: the head does not end within [`MAX_HEAD`] bytes.
    HeadTooLarge,
    /// 505: an HTTP version other than 1.0 and 1.1.
    VersionNotSupported,
}

impl Refusal {
    /// The status code.
    pub fn status(self) -> u16 {
        match self {
            Refusal::BadRequest => 400,
            Refusal::MethodNotAllowed => 405,
            Refusal::UriTooLong => 414,
            Refusal::HeadTooLarge => 431,
            Refusal::VersionNotSupported => 505,
        }
    }
}

/// What the bytes received so far make of a request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Read {
    /// The head has not ended and may still end within the bound: read on.
    More,
    /// The head, read whole.
    Head {
        /// What it asks (boxed: it is most of the enum's size).
        head: Box<Head>,
        /// Its length, to the end of its empty line (what follows is not
        /// the head's).
        len: usize,
    },
    /// The head, read whole (or as far as the bound), is refused.
    Refused(Refusal),
}

/// Reads the head at the start of `bytes` (the bytes received so far).
/// `More` only while `bytes` is shorter than [`MAX_HEAD`]; the answer for a
/// head that ended does not change with what follows it.
pub fn read_head(bytes: &[u8]) -> Read {
    let window = &bytes[..bytes.len().min(MAX_HEAD)];
    let Some(len) = head_len(window) else {
        // A request line that is refused already is answered at once: an
        // HTTP/0.9 client (`GET /` and no version) sends no empty line.
        if let Some(nl) = window.iter().position(|&b| b == b'\n')
            && let Err(r) = request_line(window[..nl].strip_suffix(b"\r").unwrap_or(&window[..nl]))
        {
            return Read::Refused(r);
        }
        if bytes.len() < MAX_HEAD {
            return Read::More;
        }
        return Read::Refused(if window.contains(&b'\n') {
            Refusal::HeadTooLarge
        } else {
            Refusal::UriTooLong
        });
    };
    match parse(&window[..len]) {
        Ok(head) => Read::Head {
            head: Box::new(head),
            len,
        },
        Err(r) => Read::Refused(r),
    }
}

/// The length of the head at the start of `bytes`, to the end of its first
/// empty line, if it has one.
fn head_len(bytes: &[u8]) -> Option<usize> {
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            if matches!(&bytes[start..i], [] | [b'\r']) {
                return Some(i + 1);
            }
            start = i + 1;
        }
    }
    None
}

/// The lines of a whole head, each without its LF or CR LF; the last (the
/// empty line) left out.
fn lines(head: &[u8]) -> impl Iterator<Item = &[u8]> {
    let body = head.strip_suffix(b"\n").unwrap_or(head);
    body.split(|&b| b == b'\n')
        .map(|l| l.strip_suffix(b"\r").unwrap_or(l))
        .filter(|l| !l.is_empty())
}

/// The request line's method and target (the method not yet checked
/// against GET and HEAD, the target not yet against `/`): its form and its
/// version. `line` is without its LF or CR LF: one CR more is the line's
/// own, and refused (the fuzzer found `…HTTP/1.1\r\r\n` read two ways).
fn request_line(line: &[u8]) -> Result<(&str, &str), Refusal> {
    let line = text(line, false)?;
    let mut parts = line.split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(Refusal::BadRequest);
    };
    if method.is_empty() || !method.bytes().all(is_token) || target.is_empty() {
        return Err(Refusal::BadRequest);
    }
    match version.strip_prefix("HTTP/").map(str::as_bytes) {
        Some(b"1.0" | b"1.1") => Ok((method, target)),
        Some([a, b'.', b]) if a.is_ascii_digit() && b.is_ascii_digit() => Err(Refusal::VersionNotSupported),
        _ => Err(Refusal::BadRequest),
    }
}

fn parse(head: &[u8]) -> Result<Head, Refusal> {
    let mut lines = lines(head);
    let (method, target) = request_line(lines.next().ok_or(Refusal::BadRequest)?)?;
    let mut h = Head {
        method: Method::Get,
        path: String::new(),
        range: None,
        if_range: None,
        if_modified_since: None,
        content_length: None,
        transfer_encoding: None,
        token: None,
    };
    for l in lines {
        let l = text(l, true)?;
        let (name, value) = l.split_once(':').ok_or(Refusal::BadRequest)?;
        if name.is_empty() || !name.bytes().all(is_token) {
            return Err(Refusal::BadRequest);
        }
        let value = value.trim_matches([' ', '\t']).to_string();
        let slot = match name.to_ascii_lowercase().as_str() {
            "range" => &mut h.range,
            "if-range" => &mut h.if_range,
            "if-modified-since" => &mut h.if_modified_since,
            "content-length" => &mut h.content_length,
            "transfer-encoding" => &mut h.transfer_encoding,
            "x-crazy-token" => &mut h.token,
            _ => continue,
        };
        // Two of one: which one the client meant is not known.
        if slot.replace(value).is_some() {
            return Err(Refusal::BadRequest);
        }
    }
    h.method = match method {
        "GET" => Method::Get,
        "HEAD" => Method::Head,
        "PUT" => Method::Put,
        _ => return Err(Refusal::MethodNotAllowed),
    };
    if !target.starts_with('/') {
        return Err(Refusal::BadRequest);
    }
    h.path = target.split(['?', '#']).next().unwrap_or("").to_string();
    Ok(h)
}

/// A line as text: UTF-8, no control character (a tab only in a header).
fn text(line: &[u8], header: bool) -> Result<&str, Refusal> {
    let s = std::str::from_utf8(line).map_err(|_| Refusal::BadRequest)?;
    let bad = |c: char| c.is_control() && !(header && c == '\t');
    if s.chars().any(bad) {
        Err(Refusal::BadRequest)
    } else {
        Ok(s)
    }
}

/// A token's characters (RFC 9110 §5.6.2).
fn is_token(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b"!#$%&'*+-.^_`|~".contains(&b)
}

/// What to send of a file of `len` bytes last changed at `modified`
/// (seconds since 1970, if known), for a GET or HEAD of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plan {
    /// 200: the whole file.
    Whole,
    /// 206: a part of the file.
    Part {
        /// Its first byte's offset.
        first: u64,
        /// Its last byte's offset (within the file).
        last: u64,
    },
    /// 304: not changed since the client's copy.
    NotModified,
    /// 416: the range asked for starts past the file's end.
    Unsatisfiable,
}

/// The answer to `head` for a file of `len` bytes changed at `modified`.
/// `If-Modified-Since` first (RFC 9110 §13.2.2): a date the file is not
/// newer than is 304. Then one `Range` of bytes: 206 for the part, 416 for
/// a range past the end; a range that does not parse, several ranges, or an
/// `If-Range` other than the file's `Last-Modified` is the whole file
/// (a server may ignore a Range, §14.2).
pub fn plan(head: &Head, len: u64, modified: Option<u64>) -> Plan {
    if let (Some(since), Some(m)) = (head.if_modified_since.as_deref().and_then(parse_date), modified)
        && m <= since
    {
        return Plan::NotModified;
    }
    let Some(range) = head.range.as_deref() else {
        return Plan::Whole;
    };
    if let Some(cond) = head.if_range.as_deref()
        && modified.map(format_date).as_deref() != Some(cond)
    {
        return Plan::Whole;
    }
    bytes_range(range, len).unwrap_or(Plan::Whole)
}

/// One `bytes=` range of a file of `len` bytes; none when it does not parse
/// or names several.
fn bytes_range(range: &str, len: u64) -> Option<Plan> {
    let spec = range.strip_prefix("bytes=")?.trim_matches([' ', '\t']);
    let (a, b) = spec.split_once('-')?;
    let number = |s: &str| -> Option<Option<u64>> {
        if s.is_empty() || !s.bytes().all(|c| c.is_ascii_digit()) {
            return None;
        }
        // Past u64: larger than any file.
        Some(s.parse().ok())
    };
    match (a.is_empty(), b.is_empty()) {
        // -N: the last N bytes.
        (true, false) => match number(b)? {
            Some(0) => Some(Plan::Unsatisfiable),
            _ if len == 0 => Some(Plan::Unsatisfiable),
            n => Some(Plan::Part {
                first: len.saturating_sub(n.unwrap_or(u64::MAX)),
                last: len - 1,
            }),
        },
        (false, _) => {
            let first = number(a)?;
            let last = if b.is_empty() { Some(u64::MAX) } else { number(b)? };
            let last = last.unwrap_or(u64::MAX);
            match first {
                Some(f) if f > last => None,
                Some(f) if f < len => Some(Plan::Part {
                    first: f,
                    last: last.min(len - 1),
                }),
                _ => Some(Plan::Unsatisfiable),
            }
        }
        (true, true) => None,
    }
}

const DAYS: [&str; 7] = ["Thu", "Fri", "Sat", "Sun", "Mon", "Tue", "Wed"];
const MONTHS: [&str; 12] = [
    "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
];

/// Seconds since 1970 as an IMF-fixdate (RFC 9110 §5.6.7):
/// `Sun, 06 Nov 1994 08:49:37 GMT`.
pub fn format_date(secs: u64) -> String {
    let days = secs / 86_400;
    let rest = secs % 86_400;
    let (y, m, d) = civil(days as i64);
    format!(
        "{}, {d:02} {} {y:04} {:02}:{:02}:{:02} GMT",
        DAYS[(days % 7) as usize],
        MONTHS[(m - 1) as usize],
        rest / 3600,
        rest / 60 % 60,
        rest % 60
    )
}

/// An IMF-fixdate as seconds since 1970 (the other two forms of §5.6.7,
/// obsolete, and anything else: none, and the header is passed over).
pub fn parse_date(s: &str) -> Option<u64> {
    let b = s.as_bytes();
    if b.len() != 29 || &b[3..5] != b", " || &b[25..] != b" GMT" {
        return None;
    }
    let num = |r: std::ops::Range<usize>| -> Option<u64> {
        let t = s.get(r)?;
        t.bytes().all(|c| c.is_ascii_digit()).then(|| t.parse().ok())?
    };
    let (d, y) = (num(5..7)?, num(12..16)?);
    let m = MONTHS.iter().position(|&m| s.get(8..11) == Some(m))? as u64 + 1;
    let (hh, mm, ss) = (num(17..19)?, num(20..22)?, num(23..25)?);
    let seps = [(7, b' '), (11, b' '), (16, b' '), (19, b':'), (22, b':')];
    if seps.iter().any(|&(i, c)| b[i] != c)
        || !(1..=31).contains(&d)
        || y < 1970
        || hh > 23
        || mm > 59
        || ss > 59
    {
        return None;
    }
    let days = days_from_civil(y as i64, m as i64, d as i64);
    let t = days as u64 * 86_400 + hh * 3600 + mm * 60 + ss;
    // A date that is not one (30 February, the wrong weekday) is none.
    (format_date(t) == s).then_some(t)
}

/// Days since 1970-01-01 as (year, month 1..12, day 1..31), proleptic
/// Gregorian (Howard Hinnant's `civil_from_days`).
fn civil(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// The inverse of [`civil`] (Hinnant's `days_from_civil`).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y.rem_euclid(400);
    let mp = if m > 2 { m - 3 } else { m + 9 };
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head(bytes: &[u8]) -> Head {
        match read_head(bytes) {
            Read::Head { head, .. } => *head,
            other => panic!("{other:?}"),
        }
    }

    fn refused(bytes: &[u8]) -> u16 {
        match read_head(bytes) {
            Read::Refused(r) => r.status(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn heads_are_read_whole_and_checked() {
        let h = head(b"GET /a%20b?x=1 HTTP/1.1\r\nHost: x\r\nRange: bytes=0-1\r\n\r\nbody");
        assert_eq!((h.method, h.path.as_str()), (Method::Get, "/a%20b"));
        assert_eq!(h.range.as_deref(), Some("bytes=0-1"));
        assert_eq!(head(b"HEAD / HTTP/1.0\n\n").method, Method::Head);
        // The editor's save: its length and token kept as sent.
        let p = head(b"PUT /_edit/save HTTP/1.1\r\nContent-Length: 12\r\nx-crazy-token: ab\r\n\r\n");
        assert_eq!(p.method, Method::Put);
        assert_eq!(
            (p.content_length.as_deref(), p.token.as_deref()),
            (Some("12"), Some("ab"))
        );
        assert_eq!(
            refused(b"PUT / HTTP/1.1\r\nX-Crazy-Token: a\r\nX-Crazy-Token: b\r\n\r\n"),
            400
        );
        assert_eq!(read_head(b"GET / HTTP/1.1\r\nHost: x\r\n"), Read::More);
        assert_eq!(read_head(b""), Read::More);
        assert_eq!(read_head(b"GET / HT"), Read::More);
        // HTTP/0.9 sends no empty line: refused when its line ends.
        assert_eq!(refused(b"GET /\r\n"), 400);
        for (bad, code) in [
            (&b"GET /\r\n\r\n"[..], 400),
            (b"GET / HTTP/1.1 x\r\n\r\n", 400),
            (b"GET  / HTTP/1.1\r\n\r\n", 400),
            (b"GET x HTTP/1.1\r\n\r\n", 400),
            (b"GET /\xff HTTP/1.1\r\n\r\n", 400),
            (b"GET / HTTP/1.1\r\nX: \xff\r\n\r\n", 400),
            (b"GET / HTTP/1.1\r\nno colon\r\n\r\n", 400),
            (b"GET / HTTP/1.1\r\n folded: x\r\n\r\n", 400),
            (b"GET / HTTP/1.1\r\nRange: a\r\nrange: b\r\n\r\n", 400),
            (b"GET /\r HTTP/1.1\r\n\r\n", 400),
            (b"\r\n", 400),
            (b"GET / HTTP/2.0\r\n\r\n", 505),
            (b"POST / HTTP/1.1\r\n\r\n", 405),
            // Two CRs end no line: the line is refused as it is, ended or
            // not (the fuzzer's find).
            (b"a64GET / HTTP/1.1\r\r\n", 400),
            (b"a64GET / HTTP/1.1\r\r\n\r\n", 400),
            (b"GET / HTTP/1.1\r\r\n\r\n", 400),
        ] {
            assert_eq!(refused(bad), code, "{}", String::from_utf8_lossy(bad));
        }
    }

    #[test]
    fn a_head_past_the_bound_is_refused_never_cut() {
        let mut line = b"GET /".to_vec();
        line.resize(MAX_HEAD + 10, b'a');
        assert_eq!(refused(&line), 414);
        assert_eq!(refused(&line[..MAX_HEAD]), 414);
        assert_eq!(read_head(&line[..MAX_HEAD - 1]), Read::More);
        let mut headers = b"GET / HTTP/1.1\r\n".to_vec();
        while headers.len() < MAX_HEAD + 100 {
            headers.extend(b"X-A: b\r\n");
        }
        assert_eq!(refused(&headers), 431);
        // Ending exactly at the bound is a head.
        let mut exact = b"GET / HTTP/1.1\r\nX: ".to_vec();
        exact.resize(MAX_HEAD - 4, b'a');
        exact.extend(b"\r\n\r\n");
        assert_eq!(head(&exact).path, "/");
    }

    #[test]
    fn ranges_and_dates() {
        let mut h = head(b"GET / HTTP/1.1\r\n\r\n");
        assert_eq!(plan(&h, 10, Some(5)), Plan::Whole);
        let part = |first, last| Plan::Part { first, last };
        for (r, want) in [
            ("bytes=2-4", part(2, 4)),
            ("bytes=2-", part(2, 9)),
            ("bytes=2-99999999999999999999999", part(2, 9)),
            ("bytes=-3", part(7, 9)),
            ("bytes=-30", part(0, 9)),
            ("bytes=10-", Plan::Unsatisfiable),
            ("bytes=99999999999999999999999-", Plan::Unsatisfiable),
            ("bytes=-0", Plan::Unsatisfiable),
            ("bytes=4-2", Plan::Whole),
            ("bytes=0-1,3-4", Plan::Whole),
            ("items=0-1", Plan::Whole),
            ("bytes=-", Plan::Whole),
        ] {
            h.range = Some(r.into());
            assert_eq!(plan(&h, 10, Some(5)), want, "{r}");
        }
        h.range = Some("bytes=0-0".into());
        assert_eq!(plan(&h, 0, None), Plan::Unsatisfiable);
        h.if_range = Some(format_date(5));
        assert_eq!(plan(&h, 10, Some(5)), part(0, 0));
        assert_eq!(plan(&h, 10, Some(6)), Plan::Whole);
        h.if_modified_since = Some(format_date(5));
        assert_eq!(plan(&h, 10, Some(5)), Plan::NotModified);
        assert_eq!(plan(&h, 10, Some(6)), Plan::Whole);
        assert_eq!(format_date(784_111_777), "Sun, 06 Nov 1994 08:49:37 GMT");
        assert_eq!(format_date(0), "Thu, 01 Jan 1970 00:00:00 GMT");
        for t in [0, 784_111_777, 951_782_400, 1_798_675_200, 4_102_444_799] {
            assert_eq!(parse_date(&format_date(t)), Some(t), "{}", format_date(t));
        }
        for bad in [
            "Sunday, 06-Nov-94 08:49:37 GMT",
            "Sun Nov  6 08:49:37 1994",
            "Sun, 06 Nov 1994 08:49:37 UTC",
            "Mon, 06 Nov 1994 08:49:37 GMT",
            "Thu, 31 Feb 1994 08:49:37 GMT",
        ] {
            assert_eq!(parse_date(bad), None);
        }
    }
}
