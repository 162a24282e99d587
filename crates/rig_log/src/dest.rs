//! [`Destination`]: the byte stream under the MCAP writer. It counts the bytes the operating
//! system accepted and, after its first error, refuses every further write, so that a file
//! whose writing failed ends exactly where the failure happened (no buffered tail, no
//! summary, lands after it). It also carries the test hook that fails after N bytes.

use std::io::{self, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// A writer that counts, poisons itself on its first error, and can be told to fail.
#[derive(Debug)]
pub struct Destination<W> {
    inner: W,
    bytes: Arc<AtomicU64>,
    /// Bytes still accepted before the injected failure (`None`: no injected failure).
    budget: Option<u64>,
    failed: bool,
}

impl<W: Write> Destination<W> {
    /// `inner`, counting into `bytes`, failing with `ErrorKind::StorageFull` once
    /// `fail_after_bytes` bytes were written (a test hook; `None` in normal use).
    pub fn new(inner: W, bytes: Arc<AtomicU64>, fail_after_bytes: Option<u64>) -> Self {
        Self {
            inner,
            bytes,
            budget: fail_after_bytes,
            failed: false,
        }
    }

    fn poisoned() -> io::Error {
        io::Error::other("an earlier write to the log failed; nothing more is written")
    }

    fn check<T>(&mut self, result: io::Result<T>) -> io::Result<T> {
        if result.is_err() {
            self.failed = true;
        }
        result
    }
}

impl<W: Write> Write for Destination<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.failed {
            return Err(Self::poisoned());
        }
        let allowed = match self.budget {
            Some(0) if !buf.is_empty() => {
                self.failed = true;
                return Err(io::Error::new(
                    io::ErrorKind::StorageFull,
                    "injected write failure (rig_log test hook fail_after_bytes)",
                ));
            }
            Some(left) => buf.len().min(usize::try_from(left).unwrap_or(usize::MAX)),
            None => buf.len(),
        };
        let result = self.inner.write(&buf[..allowed]);
        let n = self.check(result)?;
        if let Some(left) = self.budget.as_mut() {
            *left -= n as u64;
        }
        self.bytes.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.failed {
            return Err(Self::poisoned());
        }
        let result = self.inner.flush();
        self.check(result)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fails_after_the_budget_and_stays_failed() {
        let bytes = Arc::new(AtomicU64::new(0));
        let mut d = Destination::new(Vec::new(), bytes.clone(), Some(5));
        assert_eq!(d.write(b"abc").unwrap(), 3);
        assert_eq!(d.write(b"defg").unwrap(), 2);
        let e = d.write(b"h").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        assert!(d.write(b"").is_err() && d.flush().is_err());
        assert_eq!(
            (d.inner.as_slice(), bytes.load(Ordering::Relaxed)),
            (&b"abcde"[..], 5)
        );
    }
}
