//! CSV trajectories: a header of field names and one row per tick, streamed to any writer
//! (bounded memory whatever the run's length). Values are written in Rust's shortest
//! round-trip form, flags as 0 / 1.

use std::io::{self, Write};

use crate::fields::Columns;
use crate::observer::{Observer, RunStart};
use crate::record::TickRecord;

/// Write the header line of `columns`.
pub fn write_header(w: &mut impl Write, columns: &Columns) -> io::Result<()> {
    writeln!(w, "{}", columns.header())
}

/// Write the row of one record.
pub fn write_row(w: &mut impl Write, columns: &Columns, record: &TickRecord) -> io::Result<()> {
    for (i, f) in columns.fields().iter().enumerate() {
        if i > 0 {
            w.write_all(b",")?;
        }
        write!(w, "{}", f.value(record))?;
    }
    w.write_all(b"\n")
}

/// Write a whole table: the header and one row per record.
pub fn write_table<'a>(
    w: &mut impl Write,
    columns: &Columns,
    records: impl IntoIterator<Item = &'a TickRecord>,
) -> io::Result<()> {
    write_header(w, columns)?;
    for r in records {
        write_row(w, columns, r)?;
    }
    Ok(())
}

/// An observer that streams the run's records as CSV. A write error does not stop the run:
/// the sink stops writing, keeps the first error and returns it from [`CsvSink::finish`].
#[derive(Debug)]
pub struct CsvSink<W: Write> {
    writer: W,
    columns: Columns,
    header_written: bool,
    rows: u64,
    error: Option<io::Error>,
}

impl<W: Write> CsvSink<W> {
    /// A sink writing `columns` to `writer`.
    pub fn new(writer: W, columns: Columns) -> Self {
        Self {
            writer,
            columns,
            header_written: false,
            rows: 0,
            error: None,
        }
    }

    /// Rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flush, and hand back the writer, or the first error.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.ensure_header();
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.writer.flush()?;
        Ok(self.writer)
    }

    fn ensure_header(&mut self) {
        if !self.header_written && self.error.is_none() {
            self.header_written = true;
            if let Err(e) = write_header(&mut self.writer, &self.columns) {
                self.error = Some(e);
            }
        }
    }
}

impl<W: Write> Observer for CsvSink<W> {
    fn on_start(&mut self, _start: &RunStart<'_>) {
        self.ensure_header();
    }

    fn on_tick(&mut self, record: &TickRecord) {
        self.ensure_header();
        if self.error.is_some() {
            return;
        }
        match write_row(&mut self.writer, &self.columns, record) {
            Ok(()) => self.rows += 1,
            Err(e) => self.error = Some(e),
        }
    }
}
