//! The versioned gain table: a JSON export with everything, and the Rust source that
//! `abs_rt` includes at compile time (no build script runs the solver).

use std::fmt::Write as _;

use nalgebra::{DMatrix, Matrix3, RowVector3};
use serde::Serialize;

use crate::SynthesisError;
use crate::descriptor::Descriptor;
use crate::model::{DesignConfig, DesignModel, N_PARAMS, VERTICES, param};
use crate::solve::{Decision, Synthesis};
use crate::verify::{Verification, physical_decision};

/// Version of the table's layout (bumped when a field changes meaning).
pub const TABLE_FORMAT_VERSION: u32 = 1;

/// FNV-1a (64 bit) of the canonical JSON of the parsed config: identifies the inputs.
pub fn config_hash(config: &DesignConfig) -> String {
    let text = serde_json::to_string(config).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in text.bytes() {
        h ^= u64::from(byte);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One vertex of the table.
#[derive(Debug, Clone, Serialize)]
pub struct VertexEntry {
    /// theta1..theta6 at the vertex.
    pub theta: [f64; N_PARAMS],
    /// Unscaled descriptor matrix `A~` (5x5, row-major) at the vertex.
    pub a_descriptor: Vec<f64>,
    /// Unscaled `B~` (5x1).
    pub b_descriptor: Vec<f64>,
    /// Physical Lyapunov block `X11` (3x3, row-major).
    pub x11: [f64; 9],
    /// Physical gain block `Y1` (1x3).
    pub y1: [f64; 3],
    /// The gain `K = Y1 X11^-1` at the vertex (for reference; the runtime interpolates X11 and
    /// Y1, not K).
    pub gain: [f64; 3],
}

/// The gain table.
#[derive(Debug, Clone, Serialize)]
pub struct GainTable {
    /// Layout version.
    pub format_version: u32,
    /// lmi_offline version.
    pub generator_version: &'static str,
    /// Hash of the parsed inputs.
    pub config_hash: String,
    /// The parsed inputs.
    pub config: DesignConfig,
    /// Constants and box.
    pub model: DesignModel,
    /// Number of vertices ([`VERTICES`]).
    pub vertices: usize,
    /// Per-vertex data.
    pub vertex_data: Vec<VertexEntry>,
    /// Scaled decision matrices as solved.
    pub decision_scaled: Decision,
    /// gamma of the scheduled design.
    pub gamma: f64,
    /// gamma of the quadratic-stability (constant) design.
    pub gamma_quadratic: Option<f64>,
    /// Solver status.
    pub status: String,
    /// Iterations.
    pub iterations: u32,
    /// Solver time (s).
    pub solve_s: f64,
    /// Margin requested (`weights.eps`).
    pub eps: f64,
    /// Margin imposed in the solver.
    pub eps_imposed: f64,
    /// The checks.
    pub verification: Verification,
}

fn flat(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

fn flat3(m: &Matrix3<f64>) -> [f64; 9] {
    core::array::from_fn(|k| m[(k / 3, k % 3)])
}

fn flat_row(m: &RowVector3<f64>) -> [f64; 3] {
    [m[0], m[1], m[2]]
}

impl GainTable {
    /// Assemble the table. Fails only on an invalid config.
    pub fn new(
        config: &DesignConfig,
        synthesis: &Synthesis,
        quadratic: Option<&Synthesis>,
        verification: Verification,
    ) -> Result<Self, SynthesisError> {
        let model = config.model()?;
        let vertex_data = (0..VERTICES)
            .map(|p| {
                let theta = model.bounds.vertex(p);
                let (a, b) = Descriptor::unscaled(
                    &model,
                    theta[param::FRICTION_FACTOR],
                    theta[param::OMEGA2_TIMES_GAIN],
                );
                let (x11, y1) = physical_decision(
                    synthesis,
                    &model,
                    theta[param::OMEGA2],
                    theta[param::OMEGA2_TIMES_GAIN],
                );
                let k = crate::descriptor::gain(&x11, &y1)
                    .unwrap_or_else(|| RowVector3::repeat(f64::NAN));
                VertexEntry {
                    theta,
                    a_descriptor: flat(&a),
                    b_descriptor: flat(&b),
                    x11: flat3(&x11),
                    y1: flat_row(&y1),
                    gain: flat_row(&k),
                }
            })
            .collect();
        Ok(Self {
            format_version: TABLE_FORMAT_VERSION,
            generator_version: env!("CARGO_PKG_VERSION"),
            config_hash: config_hash(config),
            config: config.clone(),
            model,
            vertices: VERTICES,
            vertex_data,
            decision_scaled: synthesis.decision,
            gamma: synthesis.gamma,
            gamma_quadratic: quadratic.map(|q| q.gamma),
            status: synthesis.status.clone(),
            iterations: synthesis.iterations,
            solve_s: synthesis.solve_s,
            eps: config.weights.eps,
            eps_imposed: synthesis.eps_imposed,
            verification,
        })
    }

    /// The Rust source included by `abs_rt` (`crates/abs_rt/src/gain_table.rs`).
    pub fn rust_source(&self) -> String {
        let mut s = String::new();
        self.write_header(&mut s);
        self.write_constants(&mut s);
        let x11: Vec<[f64; 9]> = self.vertex_data.iter().map(|v| v.x11).collect();
        write_table_const(
            &mut s,
            "Physical `X11` per vertex (row-major 3x3).",
            "X11",
            &x11,
        );
        let y1: Vec<[f64; 3]> = self.vertex_data.iter().map(|v| v.y1).collect();
        write_table_const(&mut s, "Physical `Y1` per vertex (1x3).", "Y1", &y1);
        s
    }

    /// The `@generated` marker and the module documentation.
    fn write_header(&self, s: &mut String) {
        let version = self.format_version;
        // writing to a String cannot fail (here and below)
        let _ = write!(
            s,
            "// @generated by `cargo run --release -p lmi_offline` from crates/lmi_offline/config/default.toml.\n\
             // Do not edit: regenerate instead (see crates/lmi_offline/README.md).\n\
             //! Gain table of the gain-scheduled slip controller (format {version}).\n\
             //!\n\
             //! Per vertex `p` of the {VERTICES}-vertex box: the physical Lyapunov block `X11` (3x3, row-major, on\n\
             //! `[integral of slip error (s), slip error, brake torque deviation (N m)]`) and the gain block\n\
             //! `Y1` (1x3); at run time `X11(theta)` and `Y1(theta)` are interpolated with the multi-affine\n\
             //! vertex weights and the gain is `K = Y1 X11^-1`. Vertex `p`: bit `i` selects the upper end\n\
             //! of theta_(i+1).\n\
             #![allow(clippy::unreadable_literal, clippy::excessive_precision)]\n\n"
        );
    }

    /// Version, hash, gamma, the design constants abs_rt needs at run time, and the box.
    fn write_constants(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "/// Layout version of this table.\npub const FORMAT_VERSION: u32 = {};",
            self.format_version
        );
        let _ = writeln!(
            s,
            "/// Hash of the parsed synthesis inputs.\npub const CONFIG_HASH: &str = \"{}\";",
            self.config_hash
        );
        write_f64_const(
            s,
            "gamma = trace(W) of the scheduled design.",
            "GAMMA",
            self.gamma,
        );
        write_f64_const(
            s,
            "Target slip lambda*.",
            "TARGET_SLIP",
            self.config.polytope.target_slip,
        );
        let c = &self.model.constants;
        write_f64_array_const(
            s,
            "Constants of Eq. (17): C1, C3, C4.",
            "SLIP_CONSTANTS",
            &[c.c1, c.c3, c.c4],
        );
        write_f64_const(
            s,
            "Brake actuator rate c31 of the design model (1/s).",
            "ACTUATOR_RATE_PER_S",
            self.model.actuator_rate_per_s,
        );
        let r = &self.config.rig;
        write_f64_const(
            s,
            "Lever length of Eq. (8), (13) used by the design (m).",
            "LEVER_LENGTH_M",
            r.lever_length_m,
        );
        write_f64_const(
            s,
            "Lever angle phi used by the design (degrees).",
            "LEVER_ANGLE_DEG",
            r.lever_angle_deg,
        );
        let (sin_phi, cos_phi) = r.lever_sin_cos();
        write_f64_array_const(
            s,
            "`[sin phi, cos phi]` of the design's lever angle (libm, as on the target).",
            "LEVER_SIN_COS",
            &[sin_phi, cos_phi],
        );
        write_f64_array_const(
            s,
            "`[lo, hi]` of the friction coefficient mu covered by the box.",
            "MU_BOUNDS",
            &self.config.polytope.mu,
        );
        write_table_const(
            s,
            "`[lo, hi]` of theta1..theta6.",
            "BOUNDS",
            &self.model.bounds.intervals(),
        );
    }
}

/// `/// doc` and `pub const NAME: f64 = value;` (shortest round-trip exponent form).
fn write_f64_const(s: &mut String, doc: &str, name: &str, value: f64) {
    let _ = writeln!(s, "/// {doc}\npub const {name}: f64 = {value:e};");
}

/// `[a, b, ...]` in the exponent form of [`write_f64_const`].
fn f64_list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", items.join(", "))
}

/// `/// doc` and `pub const NAME: [f64; N] = [...];`.
fn write_f64_array_const(s: &mut String, doc: &str, name: &str, values: &[f64]) {
    let _ = writeln!(
        s,
        "/// {doc}\npub const {name}: [f64; {}] = {};",
        values.len(),
        f64_list(values)
    );
}

/// `/// doc` and `pub const NAME: [[f64; N]; rows] = [...];`, one row per line.
fn write_table_const<const N: usize>(s: &mut String, doc: &str, name: &str, rows: &[[f64; N]]) {
    let _ = writeln!(
        s,
        "/// {doc}\npub const {name}: [[f64; {N}]; {}] = [",
        rows.len()
    );
    for row in rows {
        let _ = writeln!(s, "    {},", f64_list(row));
    }
    let _ = writeln!(s, "];");
}
