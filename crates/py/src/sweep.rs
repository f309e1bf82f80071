//! `vdamp._vdamp.sweep` and `vdamp._vdamp.derive_limits`: the fleet sweep of `vdamp sweep`, with the same
//! options, crossings and numbers (the core's [`vdamp_core::sweep`] builds the spec, formats the CSV rows and
//! the limit file for both), parallel on rayon threads with the interpreter detached.
//!
//! The options travel as one dict (the keyword arguments of the pure-Python `vdamp.sweep`, which keeps it
//! with its `SweepResult` so that `derive_limits` and `concat` can rebuild the spec). `sweep` returns a dict:
//! `columns` (name → numpy array in `crossings.csv` order: int64 for `index`, `set_rank` and `draw`, lists of str for
//! the text columns, float64 with NaN for an empty cell otherwise), `csv` (the rows of `crossings.csv`
//! without its header), `limits` (the text of `limits.json`, `None` for a shard), `total`, `start`, `stop`
//! (the crossings of the whole sweep and of this part) and `registry` (the registry's name).

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use vdamp_core::combined::network::Network;
use vdamp_core::evaluator::MethodName;
use vdamp_core::fleet::ParameterSpace;
use vdamp_core::sweep::csv::{axle_results, floor_band_energies, Record, Status, HEADER, MEASURED, MEASURED_COLUMNS};
use vdamp_core::sweep::limits::LimitsFile;
use vdamp_core::sweep::{shard_range, FitRunner, LevelKind, LimitDerivation, Row, SweepOptions, SweepSpec, Worker};

use crate::errors::{core_error, parameter, parameter_named};

/// The options of a sweep, from the dict `vdamp.sweep` builds.
#[derive(Debug, FromPyObject)]
#[pyo3(from_item_all)]
struct Options {
    registry: Option<PathBuf>,
    top: i64,
    levels: Vec<String>,
    speeds_kmh: Vec<f64>,
    angles_deg: Vec<f64>,
    friction_factors: Vec<f64>,
    partial: Vec<f64>,
    single: bool,
    both: bool,
    bump: String,
    bump_height_mm: f64,
    bump_length_mm: f64,
    bump_ramp_mm: f64,
    noise_seed: Option<u64>,
    envelope_seed: Option<u64>,
    draws: Option<i64>,
    false_fail_weight: i64,
    method: String,
}

/// The spec of the options, with the registry's name.
fn spec(py: Python<'_>, o: &Options) -> PyResult<(SweepSpec, String)> {
    let top = crate::errors::count(py, "top", o.top)?;
    if top == 0 {
        return Err(parameter_named(py, "top must be at least 1".into(), "top", top));
    }
    let draws = o.draws.map(|d| crate::errors::count(py, "draws", d)).transpose()?;
    let mut levels = Vec::with_capacity(o.levels.len());
    for name in &o.levels {
        let level = LevelKind::ALL.into_iter().find(|l| l.name() == name).ok_or_else(|| {
            parameter_named(
                py,
                format!("unknown level {name:?} (known: minimum, average, maximum)"),
                "levels",
                name.as_str(),
            )
        })?;
        levels.push(level);
    }
    let bump =
        SweepOptions::bump_from(&o.bump, o.bump_height_mm, o.bump_length_mm, o.bump_ramp_mm).ok_or_else(|| {
            parameter_named(
                py,
                format!("unknown bump {:?} (known: circular, trapezoid, cosine)", o.bump),
                "bump",
                o.bump.as_str(),
            )
        })?;
    let options = SweepOptions {
        levels,
        speeds_kmh: o.speeds_kmh.clone(),
        angles_deg: o.angles_deg.clone(),
        friction_factors: o.friction_factors.clone(),
        partial: o.partial.clone(),
        single: o.single,
        both: o.both,
        bump,
        noise_seed: o.noise_seed,
        envelope_seed: o.envelope_seed,
        draws,
        false_fail_weight: usize::try_from(o.false_fail_weight).ok().filter(|&w| w >= 1).ok_or_else(|| {
            parameter_named(py, "false_fail_weight must be at least 1".into(), "false_fail_weight", o.false_fail_weight)
        })?,
    };
    crate::check::method_name(py, &o.method)?;
    let (name, registry) = crate::fleet::load_registry(py, o.registry.as_deref())?;
    let spec =
        py.detach(|| options.spec(ParameterSpace::new(&registry).top(top).to_vec())).map_err(|e| core_error(py, &e))?;
    Ok((spec, name))
}

/// The limit file's text, as `vdamp sweep` writes it, of `method` (`combined` or `paper_esd`, checked by
/// [`spec`]). The combined method's network fits are the long part: they run on `pool` with the interpreter
/// detached.
fn limits_text(
    py: Python<'_>,
    spec: &SweepSpec,
    registry: &str,
    derivation: &LimitDerivation,
    method: MethodName,
    pool: &rayon::ThreadPool,
) -> PyResult<String> {
    let limits = derivation.derive().map_err(|e| parameter(format!("cannot derive limits: {e}")))?;
    let combined = if method == MethodName::Combined {
        Some(
            py.detach(|| pool.install(|| derivation.fit_combined_with(&OnAllCores, spec.false_fail_weight)))
                .map_err(|e| parameter(format!("cannot fit the combined method: {e}")))?,
        )
    } else {
        None
    };
    let file = LimitsFile::new(spec, registry, derivation, &limits, combined.as_ref());
    file.to_json().map_err(|e| parameter(e.to_string()))
}

/// The columns of the records, by name, in CSV order.
fn columns<'py>(py: Python<'py>, records: &[Record<'_>]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let ints = |f: fn(&Record<'_>) -> usize| records.iter().map(|r| f(r) as i64).collect::<Vec<_>>();
    let floats = |f: &dyn Fn(&Record<'_>) -> f64| records.iter().map(f).collect::<Vec<_>>();
    let texts = |f: for<'r> fn(&'r Record<'_>) -> &'r str| PyList::new(py, records.iter().map(f));
    let names: Vec<&str> = HEADER.split(',').collect();
    for name in &names[..names.len() - MEASURED] {
        let name = *name;
        let value: Bound<'py, PyAny> = match name {
            "index" => PyArray1::from_vec(py, ints(|r| r.index)).into_any(),
            "set_rank" => PyArray1::from_vec(py, ints(|r| r.set_rank)).into_any(),
            "set_share" => PyArray1::from_vec(py, floats(&|r| r.set_share)).into_any(),
            "mass_kg" => PyArray1::from_vec(py, floats(&|r| r.mass_kg)).into_any(),
            "wheelbase_m" => PyArray1::from_vec(py, floats(&|r| r.wheelbase_m)).into_any(),
            "front_axle" => texts(|r| r.front_axle)?.into_any(),
            "rear_axle" => texts(|r| r.rear_axle)?.into_any(),
            "level" => texts(|r| r.level.name())?.into_any(),
            "draw" => PyArray1::from_vec(py, ints(|r| r.draw)).into_any(),
            "case" => texts(|r| r.case)?.into_any(),
            "damper_fl" => PyArray1::from_vec(py, floats(&|r| r.dampers[0])).into_any(),
            "damper_fr" => PyArray1::from_vec(py, floats(&|r| r.dampers[1])).into_any(),
            "damper_rl" => PyArray1::from_vec(py, floats(&|r| r.dampers[2])).into_any(),
            "damper_rr" => PyArray1::from_vec(py, floats(&|r| r.dampers[3])).into_any(),
            "speed_kmh" => PyArray1::from_vec(py, floats(&|r| r.speed_kmh)).into_any(),
            "angle_deg" => PyArray1::from_vec(py, floats(&|r| r.angle_deg)).into_any(),
            "friction_factor" => PyArray1::from_vec(py, floats(&|r| r.friction_factor)).into_any(),
            "status" => texts(|r| r.status.name())?.into_any(),
            "reason" => texts(|r| r.reason.as_str())?.into_any(),
            other => return Err(parameter(format!("internal: unknown column {other}"))),
        };
        d.set_item(name, value)?;
    }
    for (i, name) in MEASURED_COLUMNS.iter().enumerate() {
        let values = floats(&|r| r.measured.map_or(f64::NAN, |m| m[i]));
        d.set_item(*name, PyArray1::from_vec(py, values))?;
    }
    Ok(d)
}

/// Runs a sweep (or one shard of it).
#[pyfunction]
#[pyo3(signature = (options, shard = None, threads = None, progress = None))]
#[allow(clippy::needless_pass_by_value)] // pyo3 passes extracted arguments by value
fn sweep<'py>(
    py: Python<'py>,
    options: Options,
    shard: Option<(i64, i64)>,
    threads: Option<i64>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (spec, registry) = spec(py, &options)?;
    let shard = shard
        .map(|(i, n)| {
            let negative = || parameter_named(py, format!("shard {i}/{n}: needs 0 <= i < n"), "shard", (i, n));
            Ok::<_, PyErr>((usize::try_from(i).map_err(|_| negative())?, usize::try_from(n).map_err(|_| negative())?))
        })
        .transpose()?;
    let threads = threads.map(|t| crate::errors::count(py, "threads", t)).transpose()?;
    if let Some(t) = threads.filter(|&t| t > vdamp_core::sweep::MAX_THREADS) {
        let message = format!("threads {t}: at most {}", vdamp_core::sweep::MAX_THREADS);
        return Err(parameter_named(py, message, "threads", t));
    }
    let range = match shard {
        Some(s) => shard_range(spec.len(), s)
            .map_err(|_| parameter_named(py, format!("shard {}/{}: needs 0 <= i < n", s.0, s.1), "shard", s))?,
        None => 0..spec.len(),
    };
    let threads = threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| parameter_named(py, format!("threads {threads}: {e}"), "threads", threads))?;
    let mut blocks = spec.blocks(range.clone());
    // Blocks per detached stretch: enough to keep every thread busy, few enough for progress calls and
    // Ctrl-C to come through about every second.
    let chunk = 4 * pool.current_num_threads().max(1);
    let mut rows: Vec<(usize, vdamp_core::Result<Row>)> = Vec::with_capacity(range.len());
    let mut group: Vec<std::ops::Range<usize>> = Vec::with_capacity(chunk);
    loop {
        group.clear();
        group.extend(blocks.by_ref().take(chunk));
        if group.is_empty() {
            break;
        }
        let done: Vec<Vec<(usize, vdamp_core::Result<Row>)>> = py.detach(|| {
            pool.install(|| {
                group
                    .par_iter()
                    .map_init(
                        || Worker::new(&spec),
                        |worker, r| worker.rows(&spec, r.clone(), &vdamp_core::sweep::NoProgress),
                    )
                    .collect()
            })
        });
        rows.extend(done.into_iter().flatten());
        if let Some(callback) = &progress {
            callback.call1((rows.len(), range.len()))?;
        }
        py.check_signals()?;
    }
    let mut derivation = LimitDerivation::default();
    let mut csv = String::new();
    let records: Vec<Record<'_>> = rows
        .iter()
        .map(|(index, row)| {
            if let Ok(row) = row {
                derivation.add(&spec, row);
            }
            let record = Record::new(&spec, *index, row.as_ref());
            record.write(&mut csv);
            record
        })
        .collect();
    let limits = if shard.is_none() {
        Some(limits_text(py, &spec, &registry, &derivation, crate::check::method_name(py, &options.method)?, &pool)?)
    } else {
        None
    };
    let out = PyDict::new(py);
    out.set_item("columns", columns(py, &records)?)?;
    out.set_item("csv", csv)?;
    out.set_item("limits", limits)?;
    out.set_item("total", spec.len())?;
    out.set_item("start", range.start)?;
    out.set_item("stop", range.end)?;
    out.set_item("registry", registry)?;
    Ok(out)
}

/// A column as a numpy array of `dtype`.
fn column<'py, T: numpy::Element>(
    columns: &Bound<'py, PyDict>,
    name: &str,
    dtype: &str,
) -> PyResult<PyReadonlyArray1<'py, T>> {
    let value = columns.get_item(name)?.ok_or_else(|| parameter(format!("the rows have no column `{name}`")))?;
    let numpy = columns.py().import("numpy")?;
    let array = numpy.call_method1("ascontiguousarray", (value, dtype))?;
    Ok(array.cast_into::<PyArray1<T>>().map_err(|e| parameter(format!("column `{name}`: {e}")))?.readonly())
}

/// The limit file's text derived from the rows of a whole sweep (`columns` as `sweep` returns them, e.g.
/// shards joined in order): the same as the whole sweep's `limits`.
#[pyfunction]
#[allow(clippy::needless_pass_by_value)] // pyo3 passes extracted arguments by value
fn derive_limits(py: Python<'_>, options: Options, columns: Bound<'_, PyDict>) -> PyResult<String> {
    let (spec, registry) = spec(py, &options)?;
    let index = column::<i64>(&columns, "index", "int64")?;
    let index = index.as_slice()?;
    if index.len() != spec.len() || index.iter().enumerate().any(|(i, &j)| j != i as i64) {
        return Err(parameter(format!(
            "limits need the rows of the whole sweep in order: {} rows for a sweep of {} crossings",
            index.len(),
            spec.len()
        )));
    }
    let status: Vec<String> = columns.get_item("status")?.ok_or_else(|| parameter("no column `status`"))?.extract()?;
    let measured: Vec<PyReadonlyArray1<'_, f64>> =
        MEASURED_COLUMNS.iter().map(|name| column::<f64>(&columns, name, "float64")).collect::<PyResult<_>>()?;
    let measured: Vec<&[f64]> = measured.iter().map(PyReadonlyArray1::as_slice).collect::<Result<_, _>>()?;
    if status.len() != index.len() || measured.iter().any(|m| m.len() != index.len()) {
        return Err(parameter("the columns differ in length"));
    }
    let mut derivation = LimitDerivation::default();
    for (i, s) in status.iter().enumerate() {
        match Status::from_name(s) {
            Some(Status::Judged) => {
                let mut values = [0.0; MEASURED];
                for (v, m) in values.iter_mut().zip(&measured) {
                    *v = m[i];
                }
                let [front, rear] = axle_results(&values);
                let job = spec.job(i);
                let state = spec.scenario(&job).damper_state;
                derivation.add_judged(
                    &spec.cases[job.case],
                    state,
                    [job.set, spec.car_of(&job)],
                    &front,
                    &rear,
                    &floor_band_energies(&values),
                );
            }
            Some(Status::Refused) => derivation.add_refused(),
            Some(Status::NotSimulated) => {}
            None => return Err(parameter(format!("row {i}: unknown status {s:?}"))),
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().build().map_err(|e| parameter(e.to_string()))?;
    limits_text(py, &spec, &registry, &derivation, crate::check::method_name(py, &options.method)?, &pool)
}

/// The combined method's fits on the rayon pool in use; they come back in fold order.
struct OnAllCores;

impl FitRunner for OnAllCores {
    fn run(&self, fits: usize, fit: &(dyn Fn(usize) -> Network + Sync)) -> Vec<Network> {
        (0..fits).into_par_iter().map(fit).collect()
    }
}

/// Adds `SWEEP_CSV_HEADER`, `sweep` and `derive_limits`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SWEEP_CSV_HEADER", HEADER)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(derive_limits, m)?)?;
    Ok(())
}
