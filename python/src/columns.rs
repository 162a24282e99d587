//! An observer of the engine that gathers every telemetry column of
//! `rig_loop::fields::FIELDS` (and the events) for numpy.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rig_loop::fields::{FIELDS, Getter};
use rig_loop::{Event, EventKind, Observer, TickRecord};

use crate::failure::Failure;

/// One column: its getter and its values, of the field's own type.
#[derive(Debug)]
enum Column {
    Real(fn(&TickRecord) -> f64, Vec<f64>),
    Count(fn(&TickRecord) -> i64, Vec<i64>),
    Unsigned(fn(&TickRecord) -> u64, Vec<u64>),
    Flag(fn(&TickRecord) -> bool, Vec<bool>),
}

impl Column {
    fn new(get: Getter) -> Self {
        match get {
            Getter::Real(g) => Self::Real(g, Vec::new()),
            Getter::Count(g) => Self::Count(g, Vec::new()),
            Getter::Unsigned(g) => Self::Unsigned(g, Vec::new()),
            Getter::Flag(g) => Self::Flag(g, Vec::new()),
        }
    }

    fn push(&mut self, r: &TickRecord) {
        match self {
            Self::Real(g, v) => v.push(g(r)),
            Self::Count(g, v) => v.push(g(r)),
            Self::Unsigned(g, v) => v.push(g(r)),
            Self::Flag(g, v) => v.push(g(r)),
        }
    }

    /// The number of values.
    #[cfg(test)]
    fn len(&self) -> usize {
        match self {
            Self::Real(_, v) => v.len(),
            Self::Count(_, v) => v.len(),
            Self::Unsigned(_, v) => v.len(),
            Self::Flag(_, v) => v.len(),
        }
    }

    /// The values as a numpy array (the vector's buffer, not a copy).
    fn into_py(self, py: Python<'_>) -> Bound<'_, PyAny> {
        match self {
            Self::Real(_, v) => PyArray1::from_vec(py, v).into_any(),
            Self::Count(_, v) => PyArray1::from_vec(py, v).into_any(),
            Self::Unsigned(_, v) => PyArray1::from_vec(py, v).into_any(),
            Self::Flag(_, v) => PyArray1::from_vec(py, v).into_any(),
        }
    }
}

/// Every field of every tick, and every event, in memory (16 bytes or less per field and
/// tick: about 1.5 KB per tick, 7 MB for a 4.5 s stop).
#[derive(Debug)]
pub struct ColumnSink {
    columns: Vec<(&'static str, Column)>,
    events: Vec<Event>,
}

impl ColumnSink {
    /// Empty columns for every field of `FIELDS`.
    pub fn new() -> Self {
        Self {
            columns: FIELDS
                .iter()
                .map(|f| (f.name, Column::new(f.get)))
                .collect(),
            events: Vec::new(),
        }
    }

    /// The number of columns.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// The number of ticks gathered (the same in every column).
    #[cfg(test)]
    pub fn ticks(&self) -> usize {
        let lengths: Vec<usize> = self.columns.iter().map(|(_, c)| c.len()).collect();
        assert!(lengths.windows(2).all(|w| w[0] == w[1]), "{lengths:?}");
        lengths.first().copied().unwrap_or(0)
    }

    /// The number of events gathered.
    #[cfg(test)]
    pub fn event_count(&self) -> usize {
        self.events.len()
    }

    /// The columns as a dict of numpy arrays (in table order) and the events as a list of
    /// dicts.
    pub fn into_py(
        self,
        py: Python<'_>,
    ) -> Result<(Bound<'_, PyDict>, Bound<'_, PyList>), Failure> {
        let columns = PyDict::new(py);
        for (name, column) in self.columns {
            columns.set_item(name, column.into_py(py))?;
        }
        let events = PyList::empty(py);
        for e in &self.events {
            events.append(event_to_py(py, e)?)?;
        }
        Ok((columns, events))
    }
}

impl Observer for ColumnSink {
    fn on_event(&mut self, event: &Event) {
        self.events.push(*event);
    }

    fn on_tick(&mut self, record: &TickRecord) {
        for (_, column) in &mut self.columns {
            column.push(record);
        }
    }
}

/// An event as a dict: `tick`, `time_s`, `kind` (its label, e.g. `"road change"`), and
/// `active` for the on/off kinds, `boundary_time_s` and `alpha_before` for a road change,
/// `reason` for the stop.
fn event_to_py<'py>(py: Python<'py>, e: &Event) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tick", e.tick)?;
    d.set_item("time_s", e.time_s)?;
    d.set_item("kind", e.kind.label())?;
    match e.kind {
        EventKind::BrakeRequest(on)
        | EventKind::Saturation(on)
        | EventKind::Fault(on)
        | EventKind::EstimatorDegraded(on) => d.set_item("active", on)?,
        EventKind::RoadChange {
            boundary_time_s,
            alpha_before,
        } => {
            d.set_item("boundary_time_s", boundary_time_s)?;
            d.set_item("alpha_before", alpha_before)?;
        }
        EventKind::Stop(reason) => d.set_item("reason", reason.name())?,
    }
    Ok(d)
}
