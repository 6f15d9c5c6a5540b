//! CRC-32C of every blob and JSON text the store writes, checked on every read. A mismatch is a
//! [`Damage`]: the store never hands out bytes that differ from those it was given.

use super::JobId;

/// The checksum as stored (an INTEGER column; CRC-32C fits in 32 bits).
pub(crate) fn crc(bytes: &[u8]) -> i64 {
    crc32c::crc32c(bytes) as i64
}

/// Which kind of stored row a [`Damage`] is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blob {
    Checkpoint,
    Frame,
    Distribution,
    /// A finished job's end state (what extending it continues from).
    EndState,
}

impl Blob {
    pub fn as_str(self) -> &'static str {
        match self {
            Blob::Checkpoint => "checkpoint",
            Blob::Frame => "frame",
            Blob::Distribution => "distribution",
            Blob::EndState => "end state",
        }
    }
}

/// A stored row whose bytes no longer match their checksum (or could not be decoded).
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    pub job_id: JobId,
    pub what: Blob,
    /// The sample index (a checkpoint's next sample, a frame's or a distribution's index).
    pub idx: Option<i64>,
    /// A distribution's kind.
    pub kind: Option<String>,
    pub detail: String,
}

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "job {}: the {}", self.job_id, self.what.as_str())?;
        if let Some(k) = &self.kind {
            write!(f, " {k:?}")?;
        }
        match (self.what, self.idx) {
            (Blob::Checkpoint | Blob::EndState, Some(i)) => write!(f, " (next sample {i})")?,
            (_, Some(-1)) => write!(f, " of the job's end")?,
            (_, Some(i)) => write!(f, " at sample {i}")?,
            (_, None) => {}
        }
        write!(f, " is damaged: {}", self.detail)
    }
}

/// Checks `bytes` against the stored checksum (`None`: written before checksums, unchecked).
pub(crate) fn verify(
    bytes: &[u8],
    stored: Option<i64>,
    job_id: &str,
    what: Blob,
    idx: Option<i64>,
    kind: Option<&str>,
) -> Result<(), Damage> {
    let Some(stored) = stored else { return Ok(()) };
    let found = crc(bytes);
    if found == stored {
        return Ok(());
    }
    Err(Damage {
        job_id: job_id.into(),
        what,
        idx,
        kind: kind.map(str::to_string),
        detail: format!(
            "its {} bytes have CRC-32C {found:08x}, but {stored:08x} was stored with them",
            bytes.len()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flipped_bit_is_damage_and_an_unchecked_row_passes() {
        // The standard check value of CRC-32C (RFC 3720, appendix B.4).
        assert_eq!(crc(b"123456789"), 0xe306_9283);
        let mut b = b"some frame bytes".to_vec();
        let c = crc(&b);
        assert!(verify(&b, Some(c), "j", Blob::Frame, Some(3), None).is_ok());
        assert!(verify(&b, None, "j", Blob::Frame, Some(3), None).is_ok());
        for bit in [0, 7, 8 * b.len() - 1] {
            b[bit / 8] ^= 1 << (bit % 8);
            let d = verify(&b, Some(c), "j", Blob::Frame, Some(3), None).unwrap_err();
            assert_eq!(d.what, Blob::Frame);
            let text = d.to_string();
            assert!(
                text.starts_with("job j: the frame at sample 3 is damaged"),
                "{text}"
            );
            assert!(text.contains(&format!("{c:08x} was stored")), "{text}");
            b[bit / 8] ^= 1 << (bit % 8);
        }
    }
}
