//! Commodore disk images: the 1541's `.d64` and the 1581's `.d81`, what
//! `crazy-tools disk` writes and what Crazy's `load "….bitmap",dev,$8000`
//! (§5.3.1) reads from.
//!
//! Both are a row of 256-byte sectors. A file is a chain of sectors, each
//! starting with the track and sector of the next (the last with track 0
//! and the index of its last byte), 254 bytes of data each; the directory
//! is a chain of sectors of eight 32-byte entries on the middle track.
//!
//! - **D64**, the standard 35-track 1541 disk (as VICE, `cc1541` and DOS
//!   2.6 use it): 683 sectors, tracks 1–17 with 21 sectors, 18–24 with 19,
//!   25–30 with 18, 31–35 with 17. Track 18 holds the BAM (sector 0, with
//!   the disk's name) and the directory (sectors 1–18), so an empty disk
//!   has 664 blocks free.
//! - **D81**, the 1581's 3.5" disk (CMD FD and SD2IEC read it too, the
//!   drives a SuperCPU owner tends to have): 80 tracks of 40 sectors, 3,200
//!   sectors. Track 40 holds the header (sector 0, with the name), the BAM
//!   (sectors 1 and 2, tracks 1–40 and 41–80, six bytes a track) and the
//!   directory (sectors 3–39), so an empty disk has 3,160 blocks free.
//!
//! Choices where the format leaves room, each as the drive's own DOS makes
//! it: files are placed from the track next to the directory outwards,
//! alternating below and above it (17, 19, 16, 20, … on a D64; 39, 41, 38,
//! … on a D81); within a track a file's sectors are 10 apart on a D64 and
//! next to each other on a D81 (the 1581 reads a whole track into its
//! buffer); directory sectors are 3 apart on a D64 and in order on a D81.

/// Bytes in a sector.
pub const SECTOR_BYTES: usize = 256;
/// Data bytes in one sector of a file.
pub const DATA_BYTES: usize = SECTOR_BYTES - 2;
/// Longest file or disk name.
pub const NAME_LEN: usize = 16;
/// The directory entry's type of a closed PRG file.
pub const TYPE_PRG: u8 = 0x82;
/// What pads a name to 16 bytes (shifted space).
pub const PAD: u8 = 0xa0;

mod format;
pub use format::Format;

/// Blocks (sectors) a file of `len` bytes takes: at least one.
pub fn blocks(len: usize) -> usize {
    len.div_ceil(DATA_BYTES).max(1)
}

/// A name in PETSCII, the way a cross-assembler stores a lowercase string:
/// `a`–`z` become `$41`–`$5A` (what the C64 shows as lowercase in its
/// lowercase set and as capitals in the other), `A`–`Z` become `$C1`–`$DA`,
/// and space, digits and `!"#$%&'()*+,-./:;<=>?@[]` stay as they are.
/// Anything else, or more than 16 characters, is `Err` with why.
pub fn petscii_name(name: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(NAME_LEN);
    for c in name.chars() {
        let b = match c {
            'a'..='z' => c as u8 - b'a' + 0x41,
            'A'..='Z' => c as u8 - b'A' + 0xc1,
            ' '..='@' | '[' | ']' => c as u8,
            _ => return Err(format!("'{}' has no place in a disk name", c.escape_default())),
        };
        out.push(b);
    }
    if out.is_empty() {
        return Err("an empty name".into());
    }
    if out.len() > NAME_LEN {
        return Err(format!(
            "\"{name}\" is {} characters, more than a disk name's {NAME_LEN}",
            out.len()
        ));
    }
    Ok(out)
}

/// The way back from [`petscii_name`] (for listings and tests).
pub fn name_text(petscii: &[u8]) -> String {
    petscii
        .iter()
        .take_while(|&&b| b != PAD)
        .map(|&b| match b {
            0x41..=0x5a => (b - 0x41 + b'a') as char,
            0xc1..=0xda => (b - 0xc1 + b'A') as char,
            0x20..=0x40 | b'[' | b']' => b as char,
            _ => '?',
        })
        .collect()
}

/// One file for the disk: its PETSCII name and every byte of it (a PRG's
/// load address first).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct File {
    /// The name, PETSCII, at most 16 bytes.
    pub name: Vec<u8>,
    /// The directory entry's type ([`TYPE_PRG`]).
    pub kind: u8,
    /// The contents.
    pub data: Vec<u8>,
}

/// Why a disk cannot be written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Full {
    /// The files need more blocks than the disk has.
    Blocks {
        /// Blocks the files need.
        needed: usize,
    },
    /// More files than the directory holds.
    Entries {
        /// Files given.
        files: usize,
    },
}

/// A sector map: `used[track][sector]`.
type Used = Vec<Vec<bool>>;

/// The image of a `format` disk named `name` (PETSCII, at most 16 bytes)
/// with disk ID `id`, holding `files` in order. Names are the caller's to
/// keep unique and short ([`petscii_name`]).
pub fn write(format: Format, name: &[u8], id: [u8; 2], files: &[File]) -> Result<Vec<u8>, Full> {
    if files.len() > format.max_files() {
        return Err(Full::Entries { files: files.len() });
    }
    let needed: usize = files.iter().map(|f| blocks(f.data.len())).sum();
    if needed > format.free_on_empty() {
        return Err(Full::Blocks { needed });
    }
    let dir = format.dir_track();
    let mut img = vec![0u8; format.image_bytes()];
    let mut used: Used = (0..=format.tracks())
        .map(|t| vec![false; if t == 0 { 0 } else { format.sectors_in(t) as usize }])
        .collect();
    // The directory track is the directory's: files never go there. Its
    // system sectors (BAM, header) are marked used, as the drive does.
    for s in 0..format.first_dir_sector() {
        used[dir as usize][s as usize] = true;
    }
    let mut starts = Vec::with_capacity(files.len());
    let mut cursor = Cursor::default();
    for f in files {
        let chunks: Vec<&[u8]> = if f.data.is_empty() {
            vec![&[]]
        } else {
            f.data.chunks(DATA_BYTES).collect()
        };
        let places: Vec<(u8, u8)> = (0..chunks.len())
            .map(|_| cursor.next(format, &mut used).expect("blocks were counted"))
            .collect();
        for (i, (chunk, &(t, s))) in chunks.iter().zip(&places).enumerate() {
            let at = format.offset(t, s);
            let link = match places.get(i + 1) {
                Some(&(nt, ns)) => [nt, ns],
                // The last sector: no next track, the index of its last byte.
                None => [0, (chunk.len() + 1) as u8],
            };
            img[at..at + 2].copy_from_slice(&link);
            img[at + 2..at + 2 + chunk.len()].copy_from_slice(chunk);
        }
        starts.push(places[0]);
    }
    let dir_sectors: Vec<u8> = format
        .dir_sectors()
        .into_iter()
        .take(files.len().div_ceil(8).max(1))
        .collect();
    for (k, &sector) in dir_sectors.iter().enumerate() {
        used[dir as usize][sector as usize] = true;
        let at = format.offset(dir, sector);
        let link = match dir_sectors.get(k + 1) {
            Some(&next) => [dir, next],
            None => [0, 0xff],
        };
        img[at..at + 2].copy_from_slice(&link);
        for (e, (f, &(t, s))) in files.iter().zip(&starts).enumerate().skip(k * 8).take(8) {
            let entry = at + (e % 8) * 32;
            img[entry + 2] = f.kind;
            img[entry + 3] = t;
            img[entry + 4] = s;
            img[entry + 5..entry + 21].copy_from_slice(&padded(&f.name));
            let n = blocks(f.data.len()) as u16;
            img[entry + 30..entry + 32].copy_from_slice(&n.to_le_bytes());
        }
    }
    write_bam(format, &mut img, &used, dir_sectors[0], id);
    let (name_at, id_at) = format.name_and_id_at();
    img[name_at..name_at + NAME_LEN].copy_from_slice(&padded(name));
    img[name_at + 16..name_at + 18].copy_from_slice(&[PAD, PAD]);
    img[id_at..id_at + 2].copy_from_slice(&id);
    img[id_at + 2] = PAD;
    // The DOS type after the ID, then padding.
    let (dos, pad) = match format {
        Format::D64 => (b"2A", 4),
        Format::D81 => (b"3D", 2),
    };
    img[id_at + 3..id_at + 5].copy_from_slice(dos);
    img[id_at + 5..id_at + 5 + pad].fill(PAD);
    Ok(img)
}

/// A name padded to 16 bytes with [`PAD`] (cut at 16).
fn padded(name: &[u8]) -> [u8; NAME_LEN] {
    let mut out = [PAD; NAME_LEN];
    let n = name.len().min(NAME_LEN);
    out[..n].copy_from_slice(&name[..n]);
    out
}

/// The BAM: a free count and a bitmap (1 = free, sector 0 in bit 0) for
/// every track, after the format's header bytes.
fn write_bam(format: Format, img: &mut [u8], used: &Used, first_dir: u8, id: [u8; 2]) {
    let dir = format.dir_track();
    match format {
        // The link to the first directory sector, DOS version "A".
        Format::D64 => {
            let bam = format.offset(18, 0);
            img[bam..bam + 4].copy_from_slice(&[dir, first_dir, b'A', 0]);
        }
        // The header links to the directory, DOS version "D"; each BAM
        // sector has the version, its complement, the ID and the I/O byte
        // ($C0: verify on, CRC check on), the first linking to the second.
        Format::D81 => {
            let header = format.offset(40, 0);
            img[header..header + 4].copy_from_slice(&[dir, first_dir, b'D', 0]);
            for (sector, link) in [(1u8, [dir, 2]), (2, [0, 0xff])] {
                let at = format.offset(40, sector);
                img[at..at + 6].copy_from_slice(&[link[0], link[1], b'D', !b'D', id[0], id[1]]);
                img[at + 6] = 0xc0;
            }
        }
    }
    for t in 1..=format.tracks() {
        let (at, bytes) = format.bam_entry(t);
        let mut bits = 0u64;
        let mut free = 0u8;
        for (s, &u) in used[t as usize].iter().enumerate() {
            if !u {
                bits |= 1 << s;
                free += 1;
            }
        }
        img[at] = free;
        img[at + 1..at + 1 + bytes].copy_from_slice(&bits.to_le_bytes()[..bytes]);
    }
}

/// Where the next block of a file goes: the tracks in [`Format`]'s order,
/// sectors the format's interleave apart within a track.
#[derive(Default)]
struct Cursor {
    /// The track being filled and the last sector used on it.
    at: Option<(u8, u8)>,
}

impl Cursor {
    fn next(&mut self, format: Format, used: &mut Used) -> Option<(u8, u8)> {
        let tracks: Vec<u8> = format.track_order().collect();
        let start = match self.at {
            Some((t, _)) => tracks.iter().position(|&x| x == t).unwrap_or(0),
            None => 0,
        };
        for &t in &tracks[start..] {
            let n = format.sectors_in(t);
            let row = &mut used[t as usize];
            if row.iter().all(|&u| u) {
                continue;
            }
            let first = match self.at {
                Some((at, s)) if at == t => (s + format.file_interleave()) % n,
                _ => 0,
            };
            // From `first`, the next free sector going round the track.
            let s = (0..n).map(|k| (first + k) % n).find(|&s| !row[s as usize])?;
            row[s as usize] = true;
            self.at = Some((t, s));
            return Some((t, s));
        }
        None
    }
}

/// A disk read back: its format, name, ID, files and free blocks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Disk {
    /// Which drive's disk, from the image's size.
    pub format: Format,
    /// The disk's name (PETSCII, without padding).
    pub name: Vec<u8>,
    /// The disk ID.
    pub id: [u8; 2],
    /// The files, in directory order.
    pub files: Vec<File>,
    /// "Blocks free" as the BAM counts it (the directory track not counted).
    pub free: usize,
}

/// Reads an image as [`write()`] writes it (and as the drive would): the
/// format from the image's size, the name, the directory chain, every
/// file's sector chain. Chains are followed at most as many steps as the
/// disk has sectors, so a looping chain ends; what does not hold together
/// is `Err` with why.
pub fn read(img: &[u8]) -> Result<Disk, String> {
    let Some(format) = Format::of_len(img.len()) else {
        return Err(format!(
            "{} bytes, neither the {} of a 35-track .d64 nor the {} of a .d81",
            img.len(),
            Format::D64.image_bytes(),
            Format::D81.image_bytes()
        ));
    };
    let limit = format.sectors();
    let sector = |t: u8, s: u8| -> Result<&[u8], String> {
        if !(1..=format.tracks()).contains(&t) || s >= format.sectors_in(t) {
            return Err(format!("a link to track {t} sector {s}, which does not exist"));
        }
        let at = format.offset(t, s);
        Ok(&img[at..at + SECTOR_BYTES])
    };
    let strip = |b: &[u8]| b.iter().copied().take_while(|&c| c != PAD).collect::<Vec<u8>>();
    let (name_at, id_at) = format.name_and_id_at();
    let name = strip(&img[name_at..name_at + NAME_LEN]);
    let id = [img[id_at], img[id_at + 1]];
    let free = (1..=format.tracks())
        .filter(|&t| t != format.dir_track())
        .map(|t| img[format.bam_entry(t).0] as usize)
        .sum();
    let mut files = Vec::new();
    let head = sector(format.dir_track(), 0)?;
    let (mut t, mut s) = (head[0], head[1]);
    let mut steps = 0;
    while t != 0 {
        steps += 1;
        if steps > limit {
            return Err("the directory's chain loops".into());
        }
        let d = sector(t, s)?;
        for e in d.chunks_exact(32) {
            if e[2] == 0 {
                continue;
            }
            let mut data = Vec::new();
            let (mut ft, mut fs) = (e[3], e[4]);
            let mut n = 0;
            loop {
                n += 1;
                if n > limit {
                    return Err(format!("the chain of \"{}\" loops", name_text(&e[5..21])));
                }
                let b = sector(ft, fs)?;
                if b[0] == 0 {
                    let last = (b[1] as usize).clamp(1, SECTOR_BYTES - 1);
                    data.extend_from_slice(&b[2..last + 1]);
                    break;
                }
                data.extend_from_slice(&b[2..]);
                (ft, fs) = (b[0], b[1]);
            }
            files.push(File {
                name: strip(&e[5..21]),
                kind: e[2],
                data,
            });
        }
        (t, s) = (d[0], d[1]);
    }
    Ok(Disk {
        format,
        name,
        id,
        files,
        free,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_petscii_as_a_cross_assembler_stores_them() {
        assert_eq!(petscii_name("redbrick.bitmap").unwrap(), b"REDBRICK.BITMAP");
        assert_eq!(petscii_name("letterA.bitmap").unwrap()[6], 0xc1);
        assert_eq!(
            name_text(&petscii_name("letterA.bitmap").unwrap()),
            "letterA.bitmap"
        );
        assert!(
            petscii_name("blackbrick.bitmap")
                .unwrap_err()
                .contains("17 characters")
        );
        assert!(petscii_name("é").is_err() && petscii_name("").is_err());
    }

    fn some_files() -> Vec<File> {
        [0usize, 1, 253, 254, 255, 6402, 4098, 258, 40 * 254 + 3]
            .iter()
            .enumerate()
            .map(|(i, &len)| File {
                name: format!("F{i}").into_bytes(),
                kind: TYPE_PRG,
                data: (0..len).map(|k| (k * 7 + i) as u8).collect(),
            })
            .collect()
    }

    #[test]
    fn an_empty_disk_is_all_free_and_files_read_back() {
        for format in [Format::D64, Format::D81] {
            let empty = write(format, b"EMPTY", *b"01", &[]).unwrap();
            let d = read(&empty).unwrap();
            assert_eq!(
                (d.format, d.free, d.files.len(), d.name.as_slice()),
                (format, format.free_on_empty(), 0, &b"EMPTY"[..])
            );
            let files = some_files();
            let img = write(format, b"TEST", *b"ab", &files).unwrap();
            let d = read(&img).unwrap();
            assert_eq!(d.files, files);
            let used: usize = files.iter().map(|f| blocks(f.data.len())).sum();
            assert_eq!(d.free, format.free_on_empty() - used);
            assert_eq!(d.id, *b"ab");
        }
    }

    /// The D81's system sectors byte for byte as `cc1541 -n hello -i ct`
    /// writes them (its files go elsewhere: it fills from track 1), but for
    /// the BAM's copy of the ID: cc1541 leaves it in ASCII ($63 $74) where
    /// the header has PETSCII ($43 $54); here both hold the ID given.
    #[test]
    fn a_d81s_header_and_bam_are_the_1581s() {
        let img = write(Format::D81, b"HELLO", *b"CT", &[]).unwrap();
        let h = Format::D81.offset(40, 0);
        let mut header = vec![0x28, 0x03, 0x44, 0x00];
        header.extend(padded(b"HELLO"));
        header.extend([0xa0, 0xa0, b'C', b'T', 0xa0, b'3', b'D', 0xa0, 0xa0]);
        assert_eq!(img[h..h + header.len()], header[..]);
        assert!(img[h + header.len()..h + 256].iter().all(|&b| b == 0));
        let b1 = h + 256;
        assert_eq!(img[b1..b1 + 8], [0x28, 0x02, 0x44, 0xbb, b'C', b'T', 0xc0, 0]);
        assert_eq!(img[b1 + 0x10..b1 + 0x16], [0x28, 0xff, 0xff, 0xff, 0xff, 0xff]);
        let t40 = b1 + 0x10 + 39 * 6;
        assert_eq!(img[t40..t40 + 6], [0x24, 0xf0, 0xff, 0xff, 0xff, 0xff]);
        assert_eq!(img[b1 + 256..b1 + 258], [0x00, 0xff]);
        let dir = h + 3 * 256;
        assert_eq!(img[dir..dir + 2], [0x00, 0xff]);
    }

    #[test]
    fn a_full_disk_and_a_full_directory_are_refused() {
        for format in [Format::D64, Format::D81] {
            let free = format.free_on_empty();
            let big = File {
                name: b"BIG".to_vec(),
                kind: TYPE_PRG,
                data: vec![0; free * DATA_BYTES],
            };
            let img = write(format, b"X", *b"00", std::slice::from_ref(&big)).expect("a full disk fits");
            assert_eq!(read(&img).unwrap().free, 0);
            let bigger = File {
                data: vec![0; free * DATA_BYTES + 1],
                ..big
            };
            assert_eq!(
                write(format, b"X", *b"00", &[bigger]),
                Err(Full::Blocks { needed: free + 1 })
            );
            let n = format.max_files();
            let many: Vec<File> = (0..=n)
                .map(|i| File {
                    name: format!("{i}").into_bytes(),
                    kind: TYPE_PRG,
                    data: vec![1],
                })
                .collect();
            assert_eq!(
                write(format, b"X", *b"00", &many),
                Err(Full::Entries { files: n + 1 })
            );
            let d = read(&write(format, b"X", *b"00", &many[..n]).unwrap()).unwrap();
            assert_eq!(d.files.len(), n);
        }
    }

    #[test]
    fn a_looping_chain_and_a_wrong_size_are_errors() {
        assert!(read(&[0; 1000]).unwrap_err().contains("neither"));
        let files = some_files();
        let mut img = write(Format::D64, b"X", *b"00", &files[5..6]).unwrap();
        // The file starts at 17/0; point its second sector back at it.
        let second = Format::D64.offset(17, 10);
        img[second..second + 2].copy_from_slice(&[17, 0]);
        assert!(read(&img).unwrap_err().contains("loops"));
    }
}
