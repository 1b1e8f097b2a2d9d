//! The file beneath the MCAP writer, kept a readable MCAP at every moment: what the writer
//! writes waits in memory until the writer flushes (it does at each closed chunk), which puts
//! it on disk in one write at the end of the committed data, followed by a provisional end of file — a
//! DataEnd record, a Footer that announces no summary, the closing magic — that the next
//! flush overwrites. A recorder killed between flushes leaves a valid MCAP without a
//! summary, which every reader (the Python and Rust `mcap` libraries, Foxglove) reads to
//! its last chunk, seeking or not; [`CrashSafeFile::close`], after the writer's own summary
//! and footer, trims the file to them.
//!
//! May touch: std::fs::File, std::io.

use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};

/// MCAP's magic, at both ends of a file.
const MAGIC: [u8; 8] = *b"\x89MCAP0\r\n";
/// DataEnd record: opcode 0x0F, length 4, data-section CRC 0 ("not available").
const DATA_END: [u8; 13] = [0x0F, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
/// Footer record: opcode 0x02, length 20, summary start 0 (no summary), summary-offset
/// start 0, summary CRC 0.
const FOOTER_NO_SUMMARY: [u8; 29] = {
    let mut r = [0u8; 29];
    r[0] = 0x02;
    r[1] = 20;
    r
};

/// A file that ends in a valid MCAP end after every commit.
#[derive(Debug)]
pub(crate) struct CrashSafeFile {
    file: File,
    /// Bytes of the writer's data on disk, before the provisional end.
    committed: u64,
    /// The writer's bytes since the last commit.
    pending: Vec<u8>,
}

impl CrashSafeFile {
    pub(crate) fn new(file: File) -> Self {
        Self {
            file,
            committed: 0,
            pending: Vec::new(),
        }
    }

    /// Writes what is pending and trims the provisional end: to be called once the writer
    /// has written its own summary and footer.
    pub(crate) fn close(mut self) -> io::Result<()> {
        self.commit(false)
    }

    /// Writes what is pending at the end of the committed data, in one write, then the
    /// provisional end (`provisional_end`), or trims the file to its data.
    fn commit(&mut self, provisional_end: bool) -> io::Result<()> {
        let data = self.pending.len() as u64;
        if provisional_end {
            self.pending.extend_from_slice(&DATA_END);
            self.pending.extend_from_slice(&FOOTER_NO_SUMMARY);
            self.pending.extend_from_slice(&MAGIC);
        }
        self.file.seek(SeekFrom::Start(self.committed))?;
        self.file.write_all(&self.pending)?;
        self.committed += data;
        self.pending.clear();
        if !provisional_end {
            self.file.set_len(self.committed)?;
        }
        Ok(())
    }

    /// The writer's position: everything it wrote, committed or not.
    fn position(&self) -> u64 {
        self.committed + self.pending.len() as u64
    }
}

impl Write for CrashSafeFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }

    /// Puts what the writer wrote on disk, followed by the provisional end.
    fn flush(&mut self) -> io::Result<()> {
        self.commit(true)
    }
}

/// The writer only asks for its position (it is told not to seek); a seek anywhere else
/// is refused.
impl Seek for CrashSafeFile {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let end = self.position();
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::Current(d) | SeekFrom::End(d) => end.checked_add_signed(d),
        };
        if target == Some(end) {
            Ok(end)
        } else {
            Err(io::Error::new(
                io::ErrorKind::Unsupported,
                "the MCAP file is written append-only",
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_flush_leaves_data_then_a_provisional_end_and_the_last_trims_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.mcap");
        let mut f = CrashSafeFile::new(File::create(&path).unwrap());
        f.write_all(b"0123456789").unwrap();
        assert_eq!(f.stream_position().unwrap(), 10);
        assert_eq!(std::fs::read(&path).unwrap(), b"", "nothing before a flush");
        f.flush().unwrap();
        let tail: Vec<u8> = [&DATA_END[..], &FOOTER_NO_SUMMARY, &MAGIC].concat();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            [&b"0123456789"[..], &tail].concat()
        );
        f.write_all(b"ab").unwrap();
        f.flush().unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            [&b"0123456789ab"[..], &tail].concat(),
            "the next flush overwrites the provisional end"
        );
        assert!(f.seek(SeekFrom::Start(3)).is_err());
        f.write_all(b"c").unwrap();
        f.close().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"0123456789abc");
    }
}
