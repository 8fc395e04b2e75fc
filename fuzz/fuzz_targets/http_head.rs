//! Bytes as the start of a request, as `serve` reads it
//! (`crazy_tools::http`): no panic; "read on" only below the bound; a head
//! read or refused stays so whatever follows it, and a shorter part of it
//! is "read on"; what is sent of a file stays within the file.
#![no_main]
use crazy_tools::http::{self, MAX_HEAD, Plan, Read};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let r = http::read_head(data);
    let mut more = data.to_vec();
    more.extend_from_slice(b"\r\n\r\nGET / HTTP/1.1\r\n\r\n");
    match &r {
        Read::More => assert!(data.len() < MAX_HEAD),
        Read::Head { head, len } => {
            assert!(*len <= data.len().min(MAX_HEAD));
            assert_eq!(http::read_head(&data[..*len]), r);
            assert_eq!(http::read_head(&data[..*len - 1]), Read::More);
            assert_eq!(http::read_head(&more), r);
            assert!(head.path.starts_with('/'));
            for len in [0, 1, data.len() as u64, u64::MAX] {
                for modified in [None, Some(0), Some(784_111_777)] {
                    if let Plan::Part { first, last } = http::plan(head, len, modified) {
                        assert!(first <= last && last < len);
                    }
                }
            }
            for date in [&head.if_modified_since, &head.if_range].into_iter().flatten() {
                if let Some(t) = http::parse_date(date) {
                    assert_eq!(http::format_date(t), *date);
                }
            }
        }
        Read::Refused(_) => assert_eq!(http::read_head(&more), r),
    }
});
