//! The command line from Python (`python -m ocv …`, `ocv.sweep`, `ocv.reference`) and
//! its passes on Ray: [`cli`] runs any `ocv` command through [`ocv_cli::run`]; a command
//! given `--ray ADDRESS` gets a [`Remote`] whose executor hands every pass, as a JSON
//! job with its chain, to the Python function `ocv._ray.connect(address, threads)`
//! returned (it sends them to Ray actors, a chain always to the same one, and yields
//! their answers in order), and each actor renders its jobs with [`run_job`]. The passes are added in the order they were planned, so the
//! numbers are those of a local run of the same passes.

use clap::Parser;
use ocv_cli::{Cli, Remote};
use ocv_eval::exec::{Event, Executor, Job, PassOutput};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// Connects to Ray: the Python callable `connect(address, threads) -> submit`.
struct PyRemote {
    connect: Py<PyAny>,
}

/// Sends jobs through the Python callable `submit(jobs: list[(chain, str)]) -> iterator
/// of bytes` (`chain`: `None` or the int of [`Job::chain`]).
struct PyExecutor {
    submit: Py<PyAny>,
    context: Vec<String>,
    scene_hash: u64,
    threads: usize,
}

impl Remote for PyRemote {
    fn executor(
        &self,
        address: &str,
        context: Vec<String>,
        scene_hash: u64,
        threads: usize,
    ) -> Result<Box<dyn Executor + '_>, String> {
        let submit = Python::attach(|py| {
            self.connect
                .bind(py)
                .call1((address, threads))
                .map(Bound::unbind)
                .map_err(|e| format!("cannot connect to the Ray cluster at {address}: {e}"))
        })?;
        Ok(Box::new(PyExecutor {
            submit,
            context,
            scene_hash,
            threads,
        }))
    }
}

/// A Python error from a Ray task as a message (Ctrl-C as "interrupted").
fn task_error(py: Python<'_>, e: &PyErr) -> String {
    if e.is_instance_of::<PyKeyboardInterrupt>(py) {
        "interrupted".into()
    } else {
        format!("a Ray task failed: {e}")
    }
}

impl Executor for PyExecutor {
    fn run(
        &self,
        jobs: &[Job],
        _tiles: &(dyn Fn(usize, usize) + Sync),
        on: &mut dyn FnMut(Event) -> Result<(), String>,
    ) -> Result<bool, String> {
        if jobs.is_empty() {
            return Ok(true);
        }
        let wire: Vec<(Option<u64>, String)> = jobs
            .iter()
            .map(|j| {
                (
                    j.chain,
                    j.to_json(&self.context, self.scene_hash, self.threads),
                )
            })
            .collect();
        Python::attach(|py| {
            let results = self
                .submit
                .bind(py)
                .call1((wire,))
                .and_then(|r| r.try_iter())
                .map_err(|e| task_error(py, &e))?;
            let mut results = results.into_iter();
            for i in 0..jobs.len() {
                on(Event::Started(i))?;
                let item = results
                    .next()
                    .ok_or("the Ray executor answered fewer passes than it was given")?
                    .map_err(|e| task_error(py, &e))?;
                let bytes = item
                    .cast::<PyBytes>()
                    .map_err(|_| "a Ray task answered something other than bytes".to_string())?;
                on(Event::Done(i, PassOutput::from_bytes(bytes.as_bytes())?))?;
            }
            Ok(true)
        })
    }
}

/// Runs the `ocv` command line `argv` (without the program name); `connect` is the
/// Python function a `--ray` command connects with.
#[pyfunction]
#[pyo3(signature = (argv, connect=None))]
pub fn cli(py: Python<'_>, argv: Vec<String>, connect: Option<Py<PyAny>>) -> PyResult<()> {
    let parsed = match Cli::try_parse_from(std::iter::once("ocv".to_string()).chain(argv)) {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help, --version.
            println!("{e}");
            return Ok(());
        }
        Err(e) => return Err(PyValueError::new_err(e.render().to_string())),
    };
    ocv_cli::cancel::leave_to_caller();
    py.detach(move || {
        let remote = connect.map(|connect| PyRemote { connect });
        ocv_cli::run(&parsed, remote.as_ref().map(|r| r as &dyn Remote))
    })
    .map_err(|e| {
        if e == "interrupted" {
            PyKeyboardInterrupt::new_err(e)
        } else {
            PyValueError::new_err(e)
        }
    })
}

/// Renders one job (a Ray task's work): its answer's bytes.
#[pyfunction]
pub fn run_job<'py>(py: Python<'py>, job: String) -> PyResult<Bound<'py, PyBytes>> {
    let out = py
        .detach(move || ocv_cli::worker::run_job(&job))
        .map_err(PyValueError::new_err)?;
    Ok(PyBytes::new(py, &out))
}
