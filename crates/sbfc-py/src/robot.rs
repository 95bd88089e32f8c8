//! `sbfc.Robot`: a manipulator model — a URDF serial chain or a two-link preset — and its
//! rigid-body dynamics (docs/model.md): `M(q)` (CRBA), `C(q, q̇) q̇ + G(q)`, `G(q)`, RNEA and
//! ABA, for one state `(n,)` or a batch `(N, n)` per call. A batch is evaluated with the GIL
//! released, state after state into one output array, with no allocation per state.

use std::hint::black_box;
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict};

use sbfc::dynamics::{ChainOptions, Manipulator, SerialChain, TwoLink};
use sbfc_scenario::Robot as Model;

use crate::arrays::{self, output, slice, slice_mut, states};
use crate::errors;

/// Robot dynamics: `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` (N·m for revolute joints, N for prismatic).
#[pyclass(module = "sbfc", frozen)]
pub struct Robot {
    pub model: Model,
    /// Scratch for calls on this robot; a call that finds it in use (another thread) makes
    /// its own.
    scratch: Mutex<Scratch>,
    i_min_inv: OnceLock<f64>,
}

/// A workspace of either model.
// One per robot, made once: its size does not matter.
#[allow(clippy::large_enum_variant)]
enum Workspace {
    TwoLink(<TwoLink as Manipulator>::Workspace),
    Chain(<SerialChain as Manipulator>::Workspace),
}

impl Workspace {
    fn of(model: &Model) -> Self {
        match model {
            Model::TwoLink(r) => Self::TwoLink(r.workspace()),
            Model::Chain(r) => Self::Chain(r.workspace()),
        }
    }
}

/// A workspace, and the buffer a batch's inputs are copied into. The buffer is kept for the
/// next batch: a fresh one each call cost more in page faults than the copy itself (UR5 rnea,
/// 10 000 states: +18 % per state).
struct Scratch {
    ws: Workspace,
    inputs: Vec<f64>,
}

impl Scratch {
    fn of(model: &Model) -> Self {
        Self {
            ws: Workspace::of(model),
            inputs: Vec::new(),
        }
    }
}

/// The largest input buffer a robot keeps between batches (f64s: 8 MiB).
const KEEP_INPUTS: usize = 1 << 20;

/// What a dynamics call evaluates.
#[derive(Clone, Copy)]
enum Op {
    MassMatrix,
    NonlinearEffects,
    Gravity,
    Rnea,
    Aba,
}

impl Op {
    /// The op of the method `name`, and the names of its arguments.
    fn of_name(name: &str) -> Option<(Self, &'static [&'static str])> {
        Some(match name {
            "mass_matrix" => (Self::MassMatrix, &["q"]),
            "nonlinear_effects" => (Self::NonlinearEffects, &["q", "qd"]),
            "gravity" => (Self::Gravity, &["q"]),
            "rnea" => (Self::Rnea, &["q", "qd", "qdd"]),
            "aba" => (Self::Aba, &["q", "qd", "tau"]),
            _ => return None,
        })
    }

    /// The output's shape for `n` joints, one state (`batch` None) or a batch: `dims[..rank]`.
    fn out_shape(self, n: usize, batch: Option<usize>) -> ([usize; 3], usize) {
        let per_state = match self {
            Self::MassMatrix => 2,
            _ => 1,
        };
        match batch {
            Some(rows) => ([rows, n, n], 1 + per_state),
            None => ([n, n, 0], per_state),
        }
    }
}

/// `op` on `rows` states (inputs `args`, each `rows × n`, row after row) into `out`.
fn evaluate<M: Manipulator>(
    m: &M,
    ws: &mut M::Workspace,
    op: Op,
    args: &[&[f64]],
    out: &mut [f64],
) {
    let n = m.dof();
    let arg = |i: usize, k: usize| &args[i][k * n..(k + 1) * n];
    match op {
        Op::MassMatrix => {
            // M is symmetric: its column-major layout is also the row-major one numpy wants.
            for (k, o) in out.chunks_exact_mut(n * n).enumerate() {
                m.mass_matrix(ws, arg(0, k), o);
            }
        }
        Op::NonlinearEffects => {
            for (k, o) in out.chunks_exact_mut(n).enumerate() {
                m.nonlinear_effects(ws, arg(0, k), arg(1, k), o);
            }
        }
        Op::Gravity => {
            for (k, o) in out.chunks_exact_mut(n).enumerate() {
                m.gravity_torque(ws, arg(0, k), o);
            }
        }
        Op::Rnea => {
            for (k, o) in out.chunks_exact_mut(n).enumerate() {
                m.inverse_dynamics(ws, arg(0, k), arg(1, k), arg(2, k), o);
            }
        }
        Op::Aba => {
            for (k, o) in out.chunks_exact_mut(n).enumerate() {
                m.forward_dynamics(ws, arg(0, k), arg(1, k), arg(2, k), o);
            }
        }
    }
}

/// `iterations` × `op` on all the states of `args`, timed; `out` warm already.
fn time_loop<M: Manipulator>(
    m: &M,
    ws: &mut M::Workspace,
    op: Op,
    args: &[&[f64]],
    out: &mut [f64],
    iterations: u64,
) -> std::time::Duration {
    evaluate(m, ws, op, args, out); // warm: caches and branch predictors as in a call loop
    let start = Instant::now();
    for _ in 0..iterations {
        // black_box: the inputs could have changed, the outputs are used
        evaluate(m, ws, op, black_box(args), black_box(&mut *out));
    }
    start.elapsed()
}

impl Robot {
    pub fn new(model: Model) -> Self {
        Self {
            scratch: Mutex::new(Scratch::of(&model)),
            model,
            i_min_inv: OnceLock::new(),
        }
    }

    fn dispatch(&self, ws: &mut Workspace, op: Op, args: &[&[f64]], out: &mut [f64]) {
        match (&self.model, ws) {
            (Model::TwoLink(r), Workspace::TwoLink(w)) => evaluate(r, w, op, args, out),
            (Model::Chain(r), Workspace::Chain(w)) => evaluate(r, w, op, args, out),
            _ => unreachable!("a workspace is made for its own model"),
        }
    }

    /// Checks the arguments (one state or a batch, all alike), evaluates `op`.
    fn call<'py>(
        &self,
        py: Python<'py>,
        op: Op,
        inputs: &[(&Bound<'py, PyAny>, &str)],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let k = inputs.len();
        // At most three inputs: on the stack, so that one state allocates nothing but its
        // result (the Vecs here were a tenth of the bindings' overhead).
        let mut arrays: [Option<Bound<'py, PyArrayDyn<f64>>>; 3] = [None, None, None];
        let mut batch = None;
        for (i, (x, name)) in inputs.iter().enumerate() {
            let (a, b) = states(x, name, n)?;
            if i == 0 {
                batch = b;
            } else if b != batch {
                let first = inputs[0].1;
                let expected = match batch {
                    None => format!("({n},) like {first}"),
                    Some(rows) => format!("({rows}, {n}) like {first}"),
                };
                return Err(arrays::shape_error(
                    name,
                    &expected,
                    numpy::PyUntypedArrayMethods::shape(&a),
                ));
            }
            arrays[i] = Some(a);
        }
        let (dims, rank) = op.out_shape(n, batch);
        let out = output(py, &dims[..rank]);
        let dst = slice_mut(&out);
        let mut own;
        let mut guard = self.scratch.try_lock();
        let scratch = match guard.as_deref_mut() {
            Ok(s) => s,
            Err(_) => {
                own = Scratch::of(&self.model);
                &mut own
            }
        };
        let mut args: [&[f64]; 3] = [&[]; 3];
        match batch {
            None => {
                for (arg, a) in args.iter_mut().zip(arrays.iter().flatten()) {
                    *arg = slice(a);
                }
                self.dispatch(&mut scratch.ws, op, &args[..k], dst);
            }
            Some(rows) => {
                // Without the GIL another thread could write the inputs: work on copies.
                let Scratch { ws, inputs: copies } = scratch;
                copies.clear();
                for a in arrays.iter().flatten() {
                    copies.extend_from_slice(slice(a));
                }
                let len = rows * n;
                py.detach(|| {
                    for (i, arg) in args[..k].iter_mut().enumerate() {
                        *arg = &copies[i * len..(i + 1) * len];
                    }
                    self.dispatch(ws, op, &args[..k], dst);
                });
                if copies.capacity() > KEEP_INPUTS {
                    *copies = Vec::new();
                }
            }
        }
        Ok(out)
    }
}

#[pymethods]
impl Robot {
    /// A robot from a URDF file: revolute, continuous, prismatic and fixed joints; fixed and
    /// `locked` joints (name → position, rad or m) are merged into their parent body.
    /// `gravity` is a vector (m/s², in the root link's frame) or a magnitude g for (0, 0, −g);
    /// default (0, 0, −9.81).
    #[staticmethod]
    #[pyo3(signature = (path, locked = None, gravity = None))]
    fn from_urdf(
        path: std::path::PathBuf,
        locked: Option<&Bound<'_, PyDict>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut options = ChainOptions::default();
        if let Some(g) = gravity {
            options.gravity = match g.extract::<f64>() {
                Ok(magnitude) => [0.0, 0.0, -magnitude],
                Err(_) => {
                    let v = arrays::vector(g, "gravity", 3)?;
                    [v[0], v[1], v[2]]
                }
            };
        }
        if let Some(locked) = locked {
            for (k, v) in locked.iter() {
                let name: String = k
                    .extract()
                    .map_err(|_| errors::value("locked", "keys are joint names"))?;
                let value: f64 = v.extract().map_err(|_| {
                    errors::value("locked", format!("{name}: expected a position (float)"))
                })?;
                options.locked_joints.push((name, value));
            }
        }
        let chain = sbfc_scenario::read_urdf(&path, &options).map_err(errors::library)?;
        Ok(Self::new(Model::Chain(chain)))
    }

    /// A two-link vertical arm preset: `"cdc2024"` (the paper's case study) or
    /// `"humaloja2021"`.
    #[staticmethod]
    #[pyo3(signature = (name = "cdc2024"))]
    fn preset(name: &str) -> PyResult<Self> {
        let arm = match name {
            "cdc2024" => TwoLink::cdc2024(),
            "humaloja2021" => TwoLink::humaloja2021(),
            other => {
                return Err(errors::value(
                    "name",
                    format!("unknown preset {other:?}; expected \"cdc2024\" or \"humaloja2021\""),
                ));
            }
        };
        Ok(Self::new(Model::TwoLink(arm)))
    }

    /// Number of moving joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The moving joints' names, in chain order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names()
    }

    /// The moving joints' kinds: "revolute", "continuous" or "prismatic".
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        use sbfc::dynamics::JointKind::*;
        self.model
            .joints()
            .iter()
            .map(|j| match j.kind {
                Revolute => "revolute",
                Continuous => "continuous",
                Prismatic => "prismatic",
            })
            .collect()
    }

    /// The URDF limits: `position` (n, 2) lower/upper (rad or m), `velocity` (n,) and
    /// `effort` (n,) (N·m or N); NaN where the file sets none.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let joints = self.model.joints();
        let nan = f64::NAN;
        let position: Vec<Vec<f64>> = joints
            .iter()
            .map(|j| {
                let (lo, hi) = j.position.unwrap_or((nan, nan));
                vec![lo, hi]
            })
            .collect();
        let d = PyDict::new(py);
        let position = if joints.is_empty() {
            PyArray2::<f64>::zeros(py, [0, 2], false)
        } else {
            PyArray2::from_vec2(py, &position).expect("rows of 2")
        };
        d.set_item("position", position)?;
        let velocity: Vec<f64> = joints.iter().map(|j| j.velocity.unwrap_or(nan)).collect();
        let effort: Vec<f64> = joints.iter().map(|j| j.effort.unwrap_or(nan)).collect();
        d.set_item("velocity", PyArray1::from_vec(py, velocity))?;
        d.set_item("effort", PyArray1::from_vec(py, effort))?;
        Ok(d)
    }

    /// The bound `I_min⁻¹ = max_q λmax(M(q))` SBFC uses (eq. 2, 24; `I_min = "auto"`): the
    /// closed form for the two-link arm, 1.1 × the largest of 10 000 seeded samples for a URDF
    /// chain (docs/controller.md). Computed once, on first use.
    #[getter]
    pub fn i_min_inv(&self, py: Python<'_>) -> f64 {
        *self
            .i_min_inv
            .get_or_init(|| py.detach(|| self.model.inverse_inertia_bound()))
    }

    /// Joint-space inertia `M(q)` (CRBA): q (n,) → (n, n), or (N, n) → (N, n, n). kg·m².
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Op::MassMatrix, &[(q, "q")])
    }

    /// Nonlinear effects `C(q, q̇) q̇ + G(q)` (RNEA with q̈ = 0): (n,) or (N, n) each.
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Op::NonlinearEffects, &[(q, "q"), (qd, "qd")])
    }

    /// Gravity torques `G(q)`: (n,) or (N, n).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Op::Gravity, &[(q, "q")])
    }

    /// Inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` (RNEA): (n,) or (N, n) each.
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Op::Rnea, &[(q, "q"), (qd, "qd"), (qdd, "qdd")])
    }

    /// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` (ABA): (n,) or (N, n) each.
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Op::Aba, &[(q, "q"), (qd, "qd"), (tau, "tau")])
    }

    /// For `benches/bench_bindings.py` only, not part of the API: ns per state of `op` (a
    /// method's name: "rnea", "mass_matrix", …) evaluated by Rust alone, `iterations` times
    /// over the given states (its arguments as the method takes them, `x` the third), inputs
    /// and output in Rust memory, one workspace, the GIL released. This is the "Rust call"
    /// that a method's call from Python is compared with.
    #[pyo3(name = "_time", signature = (op, q, qd = None, x = None, iterations = 1000))]
    fn time_rust(
        &self,
        py: Python<'_>,
        op: &str,
        q: &Bound<'_, PyAny>,
        qd: Option<&Bound<'_, PyAny>>,
        x: Option<&Bound<'_, PyAny>>,
        iterations: u64,
    ) -> PyResult<f64> {
        let (op, names) = Op::of_name(op)
            .ok_or_else(|| errors::value("op", format!("no dynamics method {op:?}")))?;
        let given = [Some(q), qd, x];
        if given.iter().flatten().count() != names.len() {
            return Err(errors::value(
                "op",
                format!("{names:?} are the arguments of this method"),
            ));
        }
        let n = self.model.dof();
        let mut owned = Vec::with_capacity(names.len());
        let mut rows = None;
        for (x, name) in given.into_iter().flatten().zip(names) {
            let (a, b) = states(x, name, n)?;
            let b = b.unwrap_or(1);
            if let Some(r) = rows.filter(|&r| r != b) {
                return Err(errors::value(name, format!("expected {r} states like q")));
            }
            rows = Some(b);
            owned.push(slice(&a).to_vec());
        }
        let rows = rows.unwrap_or(1);
        let (dims, rank) = op.out_shape(n, None);
        let per_state = dims[..rank].iter().product::<usize>();
        let mut out = vec![0.0; rows * per_state];
        let took = py.detach(|| {
            let args: Vec<&[f64]> = owned.iter().map(Vec::as_slice).collect();
            let mut ws = Workspace::of(&self.model);
            match (&self.model, &mut ws) {
                (Model::TwoLink(r), Workspace::TwoLink(w)) => {
                    time_loop(r, w, op, &args, &mut out, iterations)
                }
                (Model::Chain(r), Workspace::Chain(w)) => {
                    time_loop(r, w, op, &args, &mut out, iterations)
                }
                _ => unreachable!("a workspace is made for its own model"),
            }
        });
        Ok(took.as_nanos() as f64 / (iterations.max(1) as f64 * rows as f64))
    }

    fn __repr__(&self) -> String {
        let kind = match &self.model {
            Model::TwoLink(_) => "two-link arm",
            Model::Chain(_) => "URDF chain",
        };
        format!(
            "Robot({kind}, dof={}, joints={:?})",
            self.model.dof(),
            self.model.joint_names()
        )
    }
}
