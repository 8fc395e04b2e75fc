//! The 1541's disk image, `.d64`: what `crazy-tools disk` writes and what
//! Crazy's `load "….bitmap",dev,$8000` (§5.3.1) reads from.
//!
//! The layout is the standard 35-track one (as VICE, `cc1541` and the 1541's
//! DOS 2.6 use it): 683 sectors of 256 bytes, tracks 1–17 with 21 sectors,
//! 18–24 with 19, 25–30 with 18, 31–35 with 17. Track 18 holds the BAM
//! (sector 0) and the directory (sectors 1–18, eight 32-byte entries
//! each), so an empty disk has 664 blocks free. A file is a chain of
//! sectors, each starting with the track and sector of the next (the last
//! with track 0 and the index of its last byte), 254 bytes of data each.
//!
//! Choices where the format leaves room, each as the 1541 makes it: files
//! are placed from track 17 outwards, alternating below and above the
//! directory (17, 19, 16, 20, …), with an interleave of 10 sectors within a
//! track; directory sectors follow each other with an interleave of 3.

/// Tracks on a standard disk.
pub const TRACKS: u8 = 35;
/// Bytes in a sector.
pub const SECTOR_BYTES: usize = 256;
/// Sectors on the disk.
pub const SECTORS: usize = 683;
/// Bytes of a whole image (683 x 256; no error bytes).
pub const IMAGE_BYTES: usize = SECTORS * SECTOR_BYTES;
/// The track of the BAM and the directory.
pub const DIR_TRACK: u8 = 18;
/// Blocks free on an empty disk: every sector but track 18's 19.
pub const FREE_ON_EMPTY: usize = SECTORS - 19;
/// Data bytes in one sector of a file.
pub const DATA_BYTES: usize = SECTOR_BYTES - 2;
/// Longest file or disk name.
pub const NAME_LEN: usize = 16;
/// Directory entries: 18 sectors of 8.
pub const MAX_FILES: usize = 18 * 8;
/// The directory entry's type of a closed PRG file.
pub const TYPE_PRG: u8 = 0x82;
/// What pads a name to 16 bytes (shifted space).
pub const PAD: u8 = 0xa0;
/// The sector interleave of a file, as the 1541 writes it.
const FILE_INTERLEAVE: u8 = 10;
/// The sector interleave of the directory.
const DIR_INTERLEAVE: u8 = 3;

/// Sectors on `track` (1..=35).
pub const fn sectors_in(track: u8) -> u8 {
    match track {
        1..=17 => 21,
        18..=24 => 19,
        25..=30 => 18,
        _ => 17,
    }
}

/// Byte offset of a sector in the image.
pub fn offset(track: u8, sector: u8) -> usize {
    let before: usize = (1..track).map(|t| sectors_in(t) as usize).sum();
    (before + sector as usize) * SECTOR_BYTES
}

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

/// The image of a disk named `name` (PETSCII, at most 16 bytes) with disk
/// ID `id`, holding `files` in order. Names are the caller's to keep
/// unique and short ([`petscii_name`]).
pub fn write(name: &[u8], id: [u8; 2], files: &[File]) -> Result<Vec<u8>, Full> {
    if files.len() > MAX_FILES {
        return Err(Full::Entries { files: files.len() });
    }
    let needed: usize = files.iter().map(|f| blocks(f.data.len())).sum();
    if needed > FREE_ON_EMPTY {
        return Err(Full::Blocks { needed });
    }
    let mut img = vec![0u8; IMAGE_BYTES];
    let mut used = vec![vec![false; 21]; TRACKS as usize + 1];
    // Track 18 is the directory's: files never go there. The BAM marks
    // used the sectors it and the directory take, as the 1541 does.
    used[DIR_TRACK as usize][0] = true;
    let mut starts = Vec::with_capacity(files.len());
    let mut cursor = Cursor::default();
    for f in files {
        let chunks: Vec<&[u8]> = if f.data.is_empty() {
            vec![&[]]
        } else {
            f.data.chunks(DATA_BYTES).collect()
        };
        let places: Vec<(u8, u8)> = (0..chunks.len())
            .map(|_| cursor.next(&mut used).expect("blocks were counted"))
            .collect();
        for (i, (chunk, &(t, s))) in chunks.iter().zip(&places).enumerate() {
            let at = offset(t, s);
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
    // The directory: 8 entries a sector, sectors 1, 4, 7, … of track 18.
    // 1, 4, …, 16, 2, 5, …, 17, 3, …, 18: the 1541's order.
    let dir_sectors: Vec<u8> = (1..=DIR_INTERLEAVE)
        .flat_map(|first| (first..sectors_in(DIR_TRACK)).step_by(DIR_INTERLEAVE as usize))
        .take(files.len().div_ceil(8).max(1))
        .collect();
    for (k, &sector) in dir_sectors.iter().enumerate() {
        used[DIR_TRACK as usize][sector as usize] = true;
        let at = offset(DIR_TRACK, sector);
        let link = match dir_sectors.get(k + 1) {
            Some(&next) => [DIR_TRACK, next],
            None => [0, 0xff],
        };
        img[at..at + 2].copy_from_slice(&link);
        for (e, (f, &(t, s))) in files.iter().zip(&starts).enumerate().skip(k * 8).take(8) {
            let entry = at + (e % 8) * 32;
            img[entry + 2] = f.kind;
            img[entry + 3] = t;
            img[entry + 4] = s;
            let mut padded = [PAD; NAME_LEN];
            padded[..f.name.len()].copy_from_slice(&f.name);
            img[entry + 5..entry + 21].copy_from_slice(&padded);
            let n = blocks(f.data.len()) as u16;
            img[entry + 30..entry + 32].copy_from_slice(&n.to_le_bytes());
        }
    }
    // The BAM: the first directory sector, DOS version "A", a free count and
    // a bitmap (1 = free) for every track, then the disk's name and ID.
    let bam = offset(DIR_TRACK, 0);
    img[bam..bam + 4].copy_from_slice(&[DIR_TRACK, 1, b'A', 0]);
    for t in 1..=TRACKS {
        let e = bam + 4 * t as usize;
        let mut bits = 0u32;
        let mut free = 0u8;
        for s in 0..sectors_in(t) {
            if !used[t as usize][s as usize] {
                bits |= 1 << s;
                free += 1;
            }
        }
        img[e] = free;
        img[e + 1..e + 4].copy_from_slice(&bits.to_le_bytes()[..3]);
    }
    let mut padded = [PAD; NAME_LEN];
    padded[..name.len().min(NAME_LEN)].copy_from_slice(&name[..name.len().min(NAME_LEN)]);
    img[bam + 0x90..bam + 0xa0].copy_from_slice(&padded);
    img[bam + 0xa0..bam + 0xa2].copy_from_slice(&[PAD, PAD]);
    img[bam + 0xa2..bam + 0xa4].copy_from_slice(&id);
    img[bam + 0xa4] = PAD;
    img[bam + 0xa5..bam + 0xa7].copy_from_slice(b"2A");
    img[bam + 0xa7..bam + 0xab].copy_from_slice(&[PAD; 4]);
    Ok(img)
}

/// Where the next block of a file goes: the 1541's order of tracks (17,
/// 19, 16, 20, …, then 1 and 35), sectors 10 apart within a track.
#[derive(Default)]
struct Cursor {
    /// The track being filled and the last sector used on it.
    at: Option<(u8, u8)>,
}

/// The tracks in the order files fill them.
fn track_order() -> impl Iterator<Item = u8> {
    (1..DIR_TRACK).flat_map(|d| {
        let below = DIR_TRACK.checked_sub(d).filter(|&t| t >= 1);
        let above = Some(DIR_TRACK + d).filter(|&t| t <= TRACKS);
        below.into_iter().chain(above)
    })
}

impl Cursor {
    fn next(&mut self, used: &mut [Vec<bool>]) -> Option<(u8, u8)> {
        let tracks: Vec<u8> = track_order().collect();
        let start = match self.at {
            Some((t, _)) => tracks.iter().position(|&x| x == t).unwrap_or(0),
            None => 0,
        };
        for &t in &tracks[start..] {
            let n = sectors_in(t);
            if (0..n).all(|s| used[t as usize][s as usize]) {
                continue;
            }
            let first = match self.at {
                Some((at, s)) if at == t => (s + FILE_INTERLEAVE) % n,
                _ => 0,
            };
            // From `first`, the next free sector going round the track.
            let s = (0..n)
                .map(|k| (first + k) % n)
                .find(|&s| !used[t as usize][s as usize])?;
            used[t as usize][s as usize] = true;
            self.at = Some((t, s));
            return Some((t, s));
        }
        None
    }
}

/// A disk read back: its name, ID, files and free blocks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Disk {
    /// The disk's name (PETSCII, without padding).
    pub name: Vec<u8>,
    /// The disk ID.
    pub id: [u8; 2],
    /// The files, in directory order.
    pub files: Vec<File>,
    /// "Blocks free" as the BAM counts it (track 18 not counted).
    pub free: usize,
}

/// Reads an image as [`write()`] writes it (and as a 1541 would): the BAM's
/// name, the directory chain, every file's sector chain. Chains are
/// followed at most [`SECTORS`] steps, so a looping chain ends; what does
/// not hold together is `Err` with why.
pub fn read(img: &[u8]) -> Result<Disk, String> {
    if img.len() != IMAGE_BYTES {
        return Err(format!(
            "{} bytes, not the {IMAGE_BYTES} of a 35-track image",
            img.len()
        ));
    }
    let sector = |t: u8, s: u8| -> Result<&[u8], String> {
        if !(1..=TRACKS).contains(&t) || s >= sectors_in(t) {
            return Err(format!("a link to track {t} sector {s}, which does not exist"));
        }
        let at = offset(t, s);
        Ok(&img[at..at + SECTOR_BYTES])
    };
    let bam = sector(DIR_TRACK, 0)?;
    let strip = |b: &[u8]| b.iter().copied().take_while(|&c| c != PAD).collect::<Vec<u8>>();
    let name = strip(&bam[0x90..0xa0]);
    let id = [bam[0xa2], bam[0xa3]];
    let free = (1..=TRACKS)
        .filter(|&t| t != DIR_TRACK)
        .map(|t| bam[4 * t as usize] as usize)
        .sum();
    let mut files = Vec::new();
    let (mut t, mut s) = (bam[0], bam[1]);
    let mut steps = 0;
    while t != 0 {
        steps += 1;
        if steps > SECTORS {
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
                if n > SECTORS {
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
    fn the_geometry_is_the_1541s() {
        let total: usize = (1..=TRACKS).map(|t| sectors_in(t) as usize).sum();
        assert_eq!(total, SECTORS);
        assert_eq!(IMAGE_BYTES, 174_848);
        assert_eq!(offset(18, 0), 0x16500, "the BAM, where every tool looks for it");
        assert_eq!(FREE_ON_EMPTY, 664);
        let order: Vec<u8> = track_order().take(5).collect();
        assert_eq!(order, [17, 19, 16, 20, 15]);
        assert_eq!(track_order().count(), 34);
    }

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

    #[test]
    fn an_empty_disk_has_664_blocks_free_and_files_read_back() {
        let empty = write(b"EMPTY", *b"01", &[]).unwrap();
        let d = read(&empty).unwrap();
        assert_eq!(
            (d.free, d.files.len(), d.name.as_slice()),
            (664, 0, &b"EMPTY"[..])
        );
        let files: Vec<File> = [0usize, 1, 253, 254, 255, 6402, 4098, 258]
            .iter()
            .enumerate()
            .map(|(i, &len)| File {
                name: format!("F{i}").into_bytes(),
                kind: TYPE_PRG,
                data: (0..len).map(|k| (k * 7 + i) as u8).collect(),
            })
            .collect();
        let img = write(b"TEST", *b"ab", &files).unwrap();
        let d = read(&img).unwrap();
        assert_eq!(d.files, files);
        let used: usize = files.iter().map(|f| blocks(f.data.len())).sum();
        assert_eq!(d.free, 664 - used);
        assert_eq!(d.id, *b"ab");
    }

    #[test]
    fn a_full_disk_and_a_full_directory_are_refused() {
        let big = File {
            name: b"BIG".to_vec(),
            kind: TYPE_PRG,
            data: vec![0; 664 * DATA_BYTES],
        };
        assert!(
            write(b"X", *b"00", std::slice::from_ref(&big)).is_ok(),
            "664 blocks fit"
        );
        let bigger = File {
            data: vec![0; 664 * DATA_BYTES + 1],
            ..big
        };
        assert_eq!(write(b"X", *b"00", &[bigger]), Err(Full::Blocks { needed: 665 }));
        let many: Vec<File> = (0..145)
            .map(|i| File {
                name: format!("{i}").into_bytes(),
                kind: TYPE_PRG,
                data: vec![1],
            })
            .collect();
        assert_eq!(write(b"X", *b"00", &many), Err(Full::Entries { files: 145 }));
        let d = read(&write(b"X", *b"00", &many[..144]).unwrap()).unwrap();
        assert_eq!(d.files.len(), 144);
    }
}
