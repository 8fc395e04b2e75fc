//! The search's per-setting tables as bytes, so that a process can start
//! with the ones an earlier process built (issue 36; docs/speed.md, "The
//! tables on disk"): the far views' and jumps' grouped shapes, and each
//! setting's Gram sums. They depend on the setting alone, yet cost a third
//! of a one-texture process at the wall setting; `make` runs one process
//! per texture. (The terms' own bands are built again: they cost a tenth
//! of that, and would treble the file.)
//!
//! This module only turns the process's kept tables into bytes and back;
//! where the bytes live is the command line's business. Read back, a table
//! is exactly the one that was built (every `f64` by its bits), so a search
//! from tables read back writes the same bytes as one that built them.
//!
//! What is refused, and then simply built again: bytes that do not start
//! with [`MAGIC`] and this [`FORMAT`], that name another build ([`stamp`]:
//! the library's sources, its dependencies, target and compiler, and the
//! machine's maths library), whose
//! CRC-32 does not match, that end early or go on, or whose tables have
//! the wrong sizes for what they are. The numbers themselves are not
//! checked: a table with a good checksum is the one the named build wrote.

use super::Search;
use super::geometry::{Geometry, Sums};
use super::heights::{Kron, Shapes};
use super::term::Band;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::far::WALL_HEIGHTS;

/// The first bytes of a table file.
pub const MAGIC: &[u8; 8] = b"CRAZYTBL";

/// The layout's version.
pub const FORMAT: u32 = 1;

/// The build of the sources these tables are for (`build.rs`: the sources,
/// `Cargo.lock`, the target, the compiler and its flags).
pub const SOURCES: &str = env!("CRAZY_TOOLS_SOURCES");

/// What a file's tables were built by: [`SOURCES`], and the bits the
/// machine's maths library gives for the functions the tables' kernels
/// call (`exp` above all, glibc's or musl's, of one version or another):
/// a home folder shared between machines or builds never hands one's
/// tables to the other.
pub fn stamp() -> u64 {
    let mut h = u64::from_str_radix(SOURCES, 16).unwrap_or(0) ^ 0xcbf2_9ce4_8422_2325;
    let probes = [
        (-0.5f64).exp(),
        (-1.234_567_890_123f64).exp(),
        (-7.25f64 / 9.0).exp(),
        3.3f64.ln(),
        0.7f64.powf(2.4),
        0.3f64.cbrt(),
        1.1f64.sin(),
        1.1f64.cos(),
    ];
    for v in probes {
        h = fnv1a(h, &v.to_bits().to_le_bytes());
    }
    h
}

/// FNV-1a (64 bits) of `bytes`, going on from `h`.
fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The most bytes a table file may hold: the demo's wall setting writes
/// about 2 MB (docs/speed.md).
pub const MOST_BYTES: u64 = 64 << 20;

/// The header: magic, format, sources, CRC-32 of the rest.
const HEADER: usize = 8 + 4 + 8 + 4;

/// Why bytes were not taken as tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Refused {
    /// Not a table file, or one of another layout.
    #[error("not a table file of this layout")]
    Format,
    /// Written by another build of the library's sources.
    #[error("written by another build")]
    Build,
    /// The checksum does not match: the file is damaged.
    #[error("checksum does not match")]
    Checksum,
    /// It ends early, goes on past its end, or a table is the wrong size.
    #[error("damaged (byte {0})")]
    Damaged(usize),
}

/// The name of the file that holds the tables of `searches`' settings:
/// the sources' build and every setting's key, so another build or
/// another mix of settings reads another file.
pub fn file_name(searches: &[Search]) -> String {
    let mut keys: Vec<[u64; 8]> = searches.iter().map(Geometry::key).collect();
    keys.sort_unstable();
    keys.dedup();
    let mut h = fnv1a(0xcbf2_9ce4_8422_2325, &stamp().to_le_bytes());
    h = fnv1a(h, &FORMAT.to_le_bytes());
    for k in keys.iter().flatten() {
        h = fnv1a(h, &k.to_le_bytes());
    }
    format!("dbs-{h:016x}.tables")
}

/// Whether this process holds, built or read back, the tables of every
/// setting of `searches`: a file is only worth writing, or enough once
/// read, when it does.
pub fn holds(searches: &[Search]) -> bool {
    searches.iter().all(|s| Geometry::holds(&Geometry::key(s)))
}

/// Every table this process has built or read back, as bytes: the same
/// tables give the same bytes.
pub fn export() -> Vec<u8> {
    let mut w = Writer(Vec::new());
    // By key: which search built which first is the threads' timing.
    let mut shapes = Shapes::all_kept();
    shapes.sort_by_key(|(k, _)| *k);
    w.len(shapes.len());
    for (key, s) in &shapes {
        w.u64(*key);
        w.len(s.jump.len());
        s.jump.iter().for_each(|k| w.kron(k));
        w.len(s.far.len());
        for (k, heights) in &s.far {
            w.kron(k);
            w.len(heights.len());
            heights.iter().for_each(|&h| w.u32(h));
        }
    }
    let mut sums = Geometry::all_kept();
    sums.sort_by_key(|(k, _)| *k);
    w.len(sums.len());
    for (key, s) in &sums {
        key.iter().for_each(|&k| w.u64(k));
        for terms in &s.seeing {
            w.len(terms.len());
            terms.iter().for_each(|&t| w.len(t));
        }
        for table in std::iter::once(&s.quad).chain(&s.cross) {
            table.iter().flatten().for_each(|&v| w.f64(v));
        }
    }
    let payload = w.0;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&stamp().to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Takes `bytes` ([`export`]'s) as this process's tables, or refuses them
/// whole (nothing is kept from bytes refused). Returns how many tables.
pub fn import(bytes: &[u8]) -> Result<usize, Refused> {
    if bytes.len() < HEADER || &bytes[..8] != MAGIC || bytes[8..12] != FORMAT.to_le_bytes() {
        return Err(Refused::Format);
    }
    if bytes[12..20] != stamp().to_le_bytes() {
        return Err(Refused::Build);
    }
    let payload = &bytes[HEADER..];
    if bytes[20..24] != crc32fast::hash(payload).to_le_bytes() {
        return Err(Refused::Checksum);
    }
    let mut r = Reader { b: payload, at: 0 };
    let parsed = parse(&mut r).ok_or(Refused::Damaged(HEADER + r.at))?;
    if r.at != payload.len() {
        return Err(Refused::Damaged(HEADER + r.at));
    }
    let (shapes, sums) = parsed;
    let count = shapes.len() + sums.len();
    for (key, s) in shapes {
        Shapes::keep(key, s);
    }
    for (key, s) in sums {
        Geometry::keep_read(key, s);
    }
    Ok(count)
}

type Parsed = (Vec<(u64, Shapes)>, Vec<([u64; 8], Sums)>);

fn parse(r: &mut Reader) -> Option<Parsed> {
    let n = TEXTURE_W * TEXTURE_H;
    let mut shapes = Vec::new();
    for _ in 0..r.count(12)? {
        let key = r.u64()?;
        let jump = (0..r.count(28)?).map(|_| r.kron()).collect::<Option<_>>()?;
        let mut far = Vec::new();
        for _ in 0..r.count(32)? {
            let k = r.kron()?;
            let heights: Vec<u32> = (0..r.count(4)?).map(|_| r.u32()).collect::<Option<_>>()?;
            // Each far group's heights are wall heights, and there are some
            // (its targets divide by how many).
            if heights.is_empty() || !heights.iter().all(|h| WALL_HEIGHTS.contains(h)) {
                return None;
            }
            far.push((k, heights));
        }
        shapes.push((key, Shapes { jump, far }));
    }
    let mut sums = Vec::new();
    for _ in 0..r.count(64)? {
        let mut key = [0; 8];
        for k in &mut key {
            *k = r.u64()?;
        }
        let seeing = (0..n)
            .map(|_| {
                (0..r.count(4)?)
                    .map(|_| r.count(0))
                    .collect::<Option<Vec<usize>>>()
            })
            .collect::<Option<_>>()?;
        let (quad, right, down) = (r.triples(n)?, r.triples(n)?, r.triples(n)?);
        sums.push((
            key,
            Sums {
                seeing,
                quad,
                cross: [right, down],
            },
        ));
    }
    Some((shapes, sums))
}

struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// A count or an index (every one here is far below 2^32).
    fn len(&mut self, v: usize) {
        self.u32(u32::try_from(v).unwrap_or(u32::MAX));
    }
    fn band(&mut self, b: &Band) {
        self.len(b.r);
        self.len(b.m.len());
        b.m.iter().for_each(|&v| self.f64(v));
    }
    fn kron(&mut self, k: &Kron) {
        self.band(&k.ax);
        self.band(&k.ay);
        self.f64(k.share);
    }
}

/// An `f64` from its eight little-endian bytes (`c` is eight long).
fn f64_of(c: &[u8]) -> f64 {
    let mut b = [0; 8];
    b.copy_from_slice(c);
    f64::from_bits(u64::from_le_bytes(b))
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let bytes = self.b.get(self.at..self.at + N)?.try_into().ok()?;
        self.at += N;
        Some(bytes)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn f64(&mut self) -> Option<f64> {
        self.u64().map(f64::from_bits)
    }
    /// The next `n` bytes.
    fn bytes(&mut self, n: usize) -> Option<&[u8]> {
        let b = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(b)
    }
    /// `n` colours of three `f64`s, read as one slice (a geometry's tables
    /// are most of the file).
    fn triples(&mut self, n: usize) -> Option<Vec<[f64; 3]>> {
        let b = self.bytes(n.checked_mul(24)?)?;
        Some(
            b.chunks_exact(24)
                .map(|c| [f64_of(&c[..8]), f64_of(&c[8..16]), f64_of(&c[16..])])
                .collect(),
        )
    }
    /// A count of things each at least `each` bytes long: refused when the
    /// bytes left cannot hold them, so a damaged count allocates nothing.
    fn count(&mut self, each: usize) -> Option<usize> {
        let n = usize::try_from(self.u32()?).ok()?;
        (n.checked_mul(each)? <= self.b.len() - self.at).then_some(n)
    }
    /// A band over `n` samples: a radius below `n` and `n` rows of its
    /// width.
    fn band(&mut self, n: usize) -> Option<Band> {
        let r = self.count(0)?;
        let len = self.count(8)?;
        if r >= n || len != n.checked_mul(2 * r + 1)? {
            return None;
        }
        let m = self.bytes(8 * len)?.chunks_exact(8).map(f64_of).collect();
        Some(Band { r, m })
    }
    /// A far view's or a jump's quadratic on the texture's grid.
    fn kron(&mut self) -> Option<Kron> {
        let ax = self.band(TEXTURE_W)?;
        let ay = self.band(TEXTURE_H)?;
        let share = self.f64()?;
        Some(Kron { ax, ay, share })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::c64::palette::SEED_GENERAL_COLORMAP as PENS;

    /// The tests here forget and read back the process's tables: one at a
    /// time.
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());

    fn wall() -> Search {
        Search {
            shimmer_weight: 1.0,
            ..Search::default()
        }
    }

    /// Tables read back are the ones built: a search from them writes the
    /// same texture. (Other tests search at the same time, so how many
    /// tables the process holds is theirs too.)
    #[test]
    fn tables_read_back_give_the_same_bytes() {
        let _one = ONE.lock().unwrap_or_else(|e| e.into_inner());
        let s = wall();
        let img = image::RgbImage::from_fn(80, 160, |x, y| image::Rgb([(x * 3) as u8, (y + 40) as u8, 90]));
        let (built, _) = super::super::search(&img, &PENS, &s);
        let bytes = export();
        assert!(bytes.len() > HEADER);
        // Only what is read back: the still search's and the wall's sums,
        // and the wall's shapes.
        Geometry::forget_built();
        Shapes::forget_built();
        assert!(import(&bytes).is_ok_and(|n| n >= 3));
        assert!(holds(&[s]));
        let (again, _) = super::super::search(&img, &PENS, &s);
        assert!(built == again);
        // And they were the ones used: the same tables again.
        let sums = Geometry::all_kept();
        let key = Geometry::key(&s);
        assert!(sums.iter().any(|(k, _)| *k == key));
    }

    /// Each kind of damage is refused, and nothing of it is kept.
    #[test]
    fn damaged_tables_are_refused() {
        let _one = ONE.lock().unwrap_or_else(|e| e.into_inner());
        let s = wall();
        let img = image::RgbImage::from_pixel(80, 160, image::Rgb([120, 80, 40]));
        let _ = super::super::search(&img, &PENS, &s);
        let good = export();
        assert_eq!(import(&good[..HEADER - 1]), Err(Refused::Format));
        let mut other = good.clone();
        other[0] ^= 1;
        assert_eq!(import(&other), Err(Refused::Format));
        let mut other = good.clone();
        other[8] = 2;
        assert_eq!(import(&other), Err(Refused::Format));
        let mut other = good.clone();
        other[12] ^= 1;
        assert_eq!(import(&other), Err(Refused::Build));
        for at in [HEADER, HEADER + 100, good.len() / 2, good.len() - 1] {
            let mut flipped = good.clone();
            flipped[at] ^= 0x10;
            assert_eq!(import(&flipped), Err(Refused::Checksum), "a bit flipped at {at}");
        }
        assert_eq!(import(&good[..good.len() - 8]), Err(Refused::Checksum));
        // A good checksum over a payload whose counts lie.
        let with = |payload: &[u8]| {
            let mut b = good[..HEADER].to_vec();
            b[20..24].copy_from_slice(&crc32fast::hash(payload).to_le_bytes());
            b.extend_from_slice(payload);
            b
        };
        assert!(matches!(import(&with(&[0xff; 4])), Err(Refused::Damaged(_))));
        let mut longer = good[HEADER..].to_vec();
        longer.push(0);
        assert!(matches!(import(&with(&longer)), Err(Refused::Damaged(_))));
        // A jump whose band across is not 80 rows of its width.
        let mut payload = Writer(Vec::new());
        payload.len(1);
        payload.u64(1.0f64.to_bits());
        payload.len(1);
        payload.band(&Band {
            r: 2,
            m: vec![0.0; 79 * 5],
        });
        payload.band(&Band {
            r: 0,
            m: vec![0.0; 160],
        });
        payload.f64(1.0);
        payload.len(0);
        payload.len(0);
        assert!(matches!(import(&with(&payload.0)), Err(Refused::Damaged(_))));
    }
}
