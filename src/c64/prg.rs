//! C64 program files: a two-byte little-endian load address, then the bytes
//! that go there. Every file crazy-tools writes (`.bitmap`, `.map`, `.key`,
//! `.koa`, `.prg`) is one of these.

use crate::error::{Error, Problem, Result};
use std::path::Path;

/// A memory image and the address its first byte loads to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Prg {
    /// Where the first data byte goes (`$8000`, `$c000`, ...).
    pub load: u16,
    /// The bytes after the header.
    pub data: Vec<u8>,
}

impl Prg {
    /// A memory image at `load`.
    pub fn new(load: u16, data: Vec<u8>) -> Self {
        Prg { load, data }
    }

    /// The file's bytes: `load.to_le_bytes()` then the data.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.data.len() + 2);
        out.extend_from_slice(&self.load.to_le_bytes());
        out.extend_from_slice(&self.data);
        out
    }

    /// Parses `bytes` read from `path`, which must load at `load` and hold
    /// exactly `len` data bytes. The error says which byte is wrong.
    pub fn parse_exact(path: &Path, bytes: &[u8], load: u16, len: usize) -> Result<Prg> {
        if bytes.len() != len + 2 {
            let at = bytes.len().min(len + 2);
            return Err(Error::problem(
                path,
                Some(format!("byte {at}")),
                Problem::WrongLength {
                    got: bytes.len(),
                    expected: len + 2,
                    load,
                },
            ));
        }
        let got = u16::from_le_bytes([bytes[0], bytes[1]]);
        if got != load {
            let at = if bytes[0] != load.to_le_bytes()[0] { 0 } else { 1 };
            return Err(Error::problem(
                path,
                Some(format!("byte {at}")),
                Problem::WrongLoadAddress { got, expected: load },
            ));
        }
        Ok(Prg::new(load, bytes[2..].to_vec()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_little_endian() {
        assert_eq!(Prg::new(0x8000, vec![7]).to_bytes(), [0x00, 0x80, 7]);
        assert_eq!(Prg::new(0xc000, vec![]).to_bytes(), [0x00, 0xc0]);
        assert_eq!(Prg::new(0x5000, vec![]).to_bytes(), [0x00, 0x50]);
    }

    #[test]
    fn parse_names_the_wrong_byte() {
        let p = Path::new("t.bitmap");
        let e = Prg::parse_exact(p, &[0x00, 0x81, 1], 0x8000, 1).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.bitmap:byte 1: load address is $8100, expected $8000"
        );
        let e = Prg::parse_exact(p, &[0x00, 0x80], 0x8000, 1).unwrap_err();
        assert!(e.to_string().contains("file is 2 bytes, expected 3"), "{e}");
        assert_eq!(
            Prg::parse_exact(p, &[0x00, 0x80, 9], 0x8000, 1).unwrap(),
            Prg::new(0x8000, vec![9])
        );
    }
}
