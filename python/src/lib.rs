//! The `tractrix` Python module: plan, check and list presets through the same library
//! functions as the command line (scenario loading and validation, `pipeline::run`,
//! `output::Report`, `output::path_csv`, `scenario::check_plan_text`). Every error of the
//! library becomes a `ValueError` with the message the CLI prints.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use tractrix::output::{path_csv, Report};
use tractrix::pipeline;
use tractrix::scenario::{builtin_names, check_plan_text, PlannerOverrides, Scenario};
use tractrix::sqp::Settings;
use tractrix::vehicle::PRESETS;

fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// A loaded scenario, its name and how errors name where it came from.
struct Loaded {
    name: String,
    origin: String,
    scenario: Scenario,
}

/// `scenario` as a path (`str` naming an existing file, or `os.PathLike`), TOML text (`str`)
/// or a dict of the TOML schema.
fn load(scenario: &Bound<'_, PyAny>) -> PyResult<Loaded> {
    if scenario.is_instance_of::<PyDict>() {
        let table: toml::Table = pythonize::depythonize(scenario)
            .map_err(|e| value_error(format!("<dict>: not a scenario table: {e}")))?;
        let text = toml::to_string(&table).map_err(|e| value_error(format!("<dict>: {e}")))?;
        let sc = Scenario::from_toml(&text, "<dict>").map_err(value_error)?;
        return Ok(named(sc, "<dict>".into(), None));
    }
    let is_str = scenario.is_instance_of::<PyString>();
    let os = scenario.py().import("os")?;
    let fspath = os.getattr("fspath")?.call1((scenario,)).map_err(|_| {
        value_error("scenario: give a TOML file path, TOML text or a dict of the scenario schema")
    })?;
    let text: String = fspath
        .extract()
        .map_err(|_| value_error("scenario: a path must be text, not bytes"))?;
    let looks_like_toml =
        text.contains('\n') || text.contains('=') || text.trim_start().starts_with('[');
    if is_str && looks_like_toml && !Path::new(&text).is_file() {
        let sc = Scenario::from_toml(&text, "<string>").map_err(value_error)?;
        return Ok(named(sc, "<string>".into(), None));
    }
    let path = PathBuf::from(&text);
    let sc = Scenario::from_file(&path).map_err(value_error)?;
    Ok(named(sc, path.display().to_string(), Some(&path)))
}

fn named(scenario: Scenario, origin: String, path: Option<&Path>) -> Loaded {
    let name = scenario.name.clone().unwrap_or_else(|| {
        path.and_then(|p| p.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into())
    });
    Loaded {
        name,
        origin,
        scenario,
    }
}

impl Loaded {
    /// The validated problem; errors carry the origin as in the CLI.
    fn problem(&self) -> PyResult<tractrix::ocp::Problem> {
        self.scenario
            .problem()
            .map_err(|e| value_error(format!("{}: {e}", self.origin)))
    }
}

/// The result of :func:`plan`.
#[pyclass(frozen, module = "tractrix")]
struct Plan {
    name: String,
    status: String,
    verified: bool,
    report: serde_json::Value,
    csv: String,
}

#[pymethods]
impl Plan {
    /// Scenario name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// ``"optimal"``, ``"infeasible"``, ``"max_iterations"``, ... (report.json ``status``).
    #[getter]
    fn status(&self) -> &str {
        &self.status
    }

    /// True only when every constraint was re-checked on the returned plan and holds.
    #[getter]
    fn verified(&self) -> bool {
        self.verified
    }

    /// The report.json content as a dict.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.report).map_err(value_error)
    }

    /// The plan as a dict of numpy arrays keyed by the path.csv columns.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (columns, data) = parse_csv(&self.csv).map_err(value_error)?;
        let out = PyDict::new(py);
        for (c, v) in columns.into_iter().zip(data) {
            out.set_item(c, PyArray1::from_vec(py, v))?;
        }
        Ok(out)
    }

    /// The plan as path.csv text, exactly as ``tractrix plan`` writes it.
    #[getter]
    fn path_csv(&self) -> &str {
        &self.csv
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(name={:?}, status={:?}, verified={}, n_samples={})",
            self.name,
            self.status,
            if self.verified { "True" } else { "False" },
            self.report["n_samples"]
        )
    }
}

/// Columns and values of path.csv text.
fn parse_csv(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines();
    let header = lines.next().ok_or("empty plan")?;
    let columns: Vec<String> = header.split(',').map(str::to_string).collect();
    let mut data = vec![Vec::new(); columns.len()];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        for (c, f) in line.split(',').enumerate() {
            let v: f64 = f.trim().parse().map_err(|_| format!("bad number `{f}`"))?;
            data.get_mut(c).ok_or("row longer than the header")?.push(v);
        }
    }
    Ok((columns, data))
}

/// Plans a scenario.
///
/// ``scenario`` is a TOML file path, TOML text or a dict of the scenario schema;
/// ``objective`` (a name or alias ``j1`` .. ``j5``), ``k`` and ``ds`` override the
/// scenario's ``[planner]`` values as ``tractrix plan --objective --k --ds`` do. Raises
/// ``ValueError`` on bad input with the CLI's message.
#[pyfunction]
#[pyo3(signature = (scenario, objective=None, k=None, ds=None))]
fn plan(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    objective: Option<String>,
    k: Option<f64>,
    ds: Option<f64>,
) -> PyResult<Plan> {
    let mut loaded = load(scenario)?;
    loaded
        .scenario
        .apply(
            &PlannerOverrides {
                objective,
                k,
                ds,
                max_time: None,
            },
            "",
        )
        .map_err(value_error)?;
    let problem = loaded.problem()?;
    let outcome = py.detach(|| pipeline::run(&problem, &Settings::default()));
    let report = Report::new(&loaded.name, &problem, &outcome);
    Ok(Plan {
        name: loaded.name,
        status: outcome.checked.status.name().to_string(),
        verified: outcome.checked.verified,
        report: serde_json::to_value(&report).map_err(value_error)?,
        csv: path_csv(&outcome.checked.plan),
    })
}

/// Checks a plan independently against a scenario, as ``tractrix check``.
///
/// ``path_csv`` is a path to a path.csv file, its text, or a :class:`Plan`. Returns the
/// check as a dict (``ok``, ``max_position_error``, ``max_heading_error``,
/// ``min_clearance``, ``instants``, ``failures`` and ``summary``: one line per failed
/// stretch). Raises ``ValueError`` when the scenario or the file cannot be read.
#[pyfunction]
fn check<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    path_csv: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let loaded = load(scenario)?;
    let problem = loaded.problem()?;
    let (text, origin) = if let Ok(p) = path_csv.cast::<Plan>() {
        (p.get().csv.clone(), format!("<plan {}>", p.get().name))
    } else {
        let s: String = py
            .import("os")?
            .getattr("fspath")?
            .call1((path_csv,))
            .and_then(|v| v.extract())
            .map_err(|_| value_error("path_csv: give a path, path.csv text or a Plan"))?;
        if s.contains('\n') {
            (s, "<string>".to_string())
        } else {
            let text = std::fs::read_to_string(&s)
                .map_err(|e| value_error(format!("cannot read {s}: {e}")))?;
            (text, s)
        }
    };
    let (_, report) = py
        .detach(|| check_plan_text(&problem, &text, &origin))
        .map_err(value_error)?;
    let mut value = serde_json::to_value(&report).map_err(value_error)?;
    if let Some(obj) = value.as_object_mut() {
        obj.insert("summary".into(), report.summary().into());
    }
    pythonize::pythonize(py, &value).map_err(value_error)
}

/// The vehicle presets (names for ``[vehicle] preset``).
#[pyfunction]
fn presets(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    PyList::new(py, PRESETS.iter().map(|p| p.name))
}

/// The built-in scenarios (names for :func:`builtin`).
#[pyfunction]
fn builtins(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    PyList::new(py, builtin_names())
}

/// The TOML text of a built-in scenario (as ``tractrix scenarios export``).
#[pyfunction]
fn builtin(name: &str) -> PyResult<String> {
    tractrix::scenario::builtin(name)
        .map(|sc| sc.to_toml())
        .ok_or_else(|| {
            value_error(format!(
                "unknown scenario \"{name}\" (known: {})",
                builtin_names().join(", ")
            ))
        })
}

/// Optimisation-based on-road path planning for articulated vehicles.
#[pymodule]
#[pyo3(name = "tractrix")]
fn tractrix_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(builtins, m)?)?;
    m.add_function(wrap_pyfunction!(builtin, m)?)?;
    m.add_class::<Plan>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
