//! The two drives' geometry: tracks and sectors, where the BAM, the name
//! and the directory are, and the order files fill the disk in (the choices
//! are in the parent module's docs).

use super::SECTOR_BYTES;

/// Which drive's disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The 1541's 35-track `.d64`.
    D64,
    /// The 1581's 80-track `.d81`.
    D81,
}

impl Format {
    /// The format a file name's extension names (`.d64`, `.d81`, any case).
    pub fn of_name(path: &std::path::Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "d64" => Some(Format::D64),
            "d81" => Some(Format::D81),
            _ => None,
        }
    }

    /// The format of an image `len` bytes long.
    pub fn of_len(len: usize) -> Option<Format> {
        [Format::D64, Format::D81]
            .into_iter()
            .find(|f| f.image_bytes() == len)
    }

    /// The extension and the drive, for messages (`.d64 (1541)`).
    pub fn describe(self) -> &'static str {
        match self {
            Format::D64 => ".d64 (1541)",
            Format::D81 => ".d81 (1581)",
        }
    }

    /// Tracks on the disk, numbered from 1.
    pub const fn tracks(self) -> u8 {
        match self {
            Format::D64 => 35,
            Format::D81 => 80,
        }
    }

    /// Sectors on `track`.
    pub const fn sectors_in(self, track: u8) -> u8 {
        match self {
            Format::D64 => match track {
                1..=17 => 21,
                18..=24 => 19,
                25..=30 => 18,
                _ => 17,
            },
            Format::D81 => 40,
        }
    }

    /// Sectors on the disk.
    pub fn sectors(self) -> usize {
        (1..=self.tracks()).map(|t| self.sectors_in(t) as usize).sum()
    }

    /// Bytes of a whole image (no error bytes).
    pub fn image_bytes(self) -> usize {
        self.sectors() * SECTOR_BYTES
    }

    /// The track of the BAM and the directory.
    pub const fn dir_track(self) -> u8 {
        match self {
            Format::D64 => 18,
            Format::D81 => 40,
        }
    }

    /// The first directory sector: after the BAM (D64), after the header
    /// and the two BAM sectors (D81).
    pub(super) const fn first_dir_sector(self) -> u8 {
        match self {
            Format::D64 => 1,
            Format::D81 => 3,
        }
    }

    /// Blocks free on an empty disk: every sector but the directory
    /// track's.
    pub fn free_on_empty(self) -> usize {
        self.sectors() - self.sectors_in(self.dir_track()) as usize
    }

    /// Directory entries: eight in each directory sector.
    pub fn max_files(self) -> usize {
        (self.sectors_in(self.dir_track()) - self.first_dir_sector()) as usize * 8
    }

    /// The sector interleave of a file within a track.
    pub(super) const fn file_interleave(self) -> u8 {
        match self {
            Format::D64 => 10,
            Format::D81 => 1,
        }
    }

    /// The sector interleave of the directory.
    pub(super) const fn dir_interleave(self) -> u8 {
        match self {
            Format::D64 => 3,
            Format::D81 => 1,
        }
    }

    /// Byte offset of a sector in the image.
    pub fn offset(self, track: u8, sector: u8) -> usize {
        let before: usize = (1..track).map(|t| self.sectors_in(t) as usize).sum();
        (before + sector as usize) * SECTOR_BYTES
    }

    /// The tracks in the order files fill them: outwards from the
    /// directory, below first.
    pub(super) fn track_order(self) -> impl Iterator<Item = u8> {
        let dir = self.dir_track();
        let last = self.tracks();
        (1..last).flat_map(move |d| {
            let below = dir.checked_sub(d).filter(|&t| t >= 1);
            let above = dir.checked_add(d).filter(|&t| t <= last);
            below.into_iter().chain(above)
        })
    }

    /// The directory's sectors in the order the chain links them.
    pub(super) fn dir_sectors(self) -> Vec<u8> {
        let (first, step) = (self.first_dir_sector(), self.dir_interleave());
        let n = self.sectors_in(self.dir_track());
        (first..first + step)
            .flat_map(|start| (start..n).step_by(step as usize))
            .collect()
    }

    /// Where track `t`'s BAM entry is: the offset of its free count, and
    /// how many bitmap bytes follow it.
    pub(super) fn bam_entry(self, t: u8) -> (usize, usize) {
        match self {
            Format::D64 => (self.offset(18, 0) + 4 * t as usize, 3),
            Format::D81 => {
                let sector = if t <= 40 { 1 } else { 2 };
                (self.offset(40, sector) + 0x10 + 6 * ((t - 1) % 40) as usize, 5)
            }
        }
    }

    /// Where the disk's name, and its ID, are.
    pub(super) fn name_and_id_at(self) -> (usize, usize) {
        match self {
            Format::D64 => (self.offset(18, 0) + 0x90, self.offset(18, 0) + 0xa2),
            Format::D81 => (self.offset(40, 0) + 0x04, self.offset(40, 0) + 0x16),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_geometry_is_the_drives() {
        let f = Format::D64;
        assert_eq!(f.sectors(), 683);
        assert_eq!(f.image_bytes(), 174_848);
        assert_eq!(f.offset(18, 0), 0x16500, "the BAM, where every tool looks for it");
        assert_eq!((f.free_on_empty(), f.max_files()), (664, 144));
        let order: Vec<u8> = f.track_order().take(5).collect();
        assert_eq!(order, [17, 19, 16, 20, 15]);
        assert_eq!(f.track_order().count(), 34);
        assert_eq!(f.dir_sectors()[..7], [1, 4, 7, 10, 13, 16, 2]);
        assert_eq!(f.dir_sectors().len(), 18);
        let f = Format::D81;
        assert_eq!((f.sectors(), f.image_bytes()), (3200, 819_200));
        assert_eq!(
            f.offset(40, 0),
            0x61800,
            "the header, where every tool looks for it"
        );
        assert_eq!((f.free_on_empty(), f.max_files()), (3160, 296));
        let order: Vec<u8> = f.track_order().take(4).collect();
        assert_eq!(order, [39, 41, 38, 42]);
        assert_eq!(f.track_order().count(), 79);
        assert_eq!(f.dir_sectors(), (3..40).collect::<Vec<u8>>());
    }
}
