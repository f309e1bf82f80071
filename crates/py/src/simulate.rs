//! `vdamp.simulate`: one bump crossing of the five-mass model as a `Log`, with the options of
//! `vdamp simulate`; and `vdamp.example_vehicle`, the vehicle `vdamp simulate --print-vehicle` prints.

use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyString;
use vdamp_core::{Bump, BumpShape, Scenario, SensorModel, Simulation, Vehicle};

use crate::convert::{f64_vec, float_array, from_json, json_text};
use crate::errors::{core_error, parameter, parameter_named};
use crate::log::PyLog;

pub(crate) use vdamp_core::sim::DAMPER_PRESETS as CONDITIONS;

// The signature's literal default step (ms) is the core's.
const _: () = assert!(vdamp_core::sim::DEFAULT_STEP_S == 5.0e-3);

/// The vehicle from `None` (the example VW Passat B8), a dict or JSON text, checked.
pub(crate) fn vehicle(py: Python<'_>, value: Option<&Bound<'_, PyAny>>) -> PyResult<Vehicle> {
    let Some(value) = value else { return Ok(vdamp_core::estimate::passat_b8()) };
    let text = json_text(value)?;
    let vehicle: Vehicle = serde_json::from_str(&text)
        .map_err(|e| parameter(format!("invalid vehicle (JSON line {}, column {}): {e}", e.line(), e.column())))?;
    vehicle.validate().map_err(|e| core_error(py, &e))?;
    Ok(vehicle)
}

/// The bump's shape from a name or a table of `(x_m, height_m)` points.
fn bump_shape(py: Python<'_>, bump: &Bound<'_, PyAny>, ramp_mm: f64) -> PyResult<BumpShape> {
    if let Ok(name) = bump.cast::<PyString>() {
        return match name.to_cow()?.as_ref() {
            "circular" => Ok(BumpShape::CircularSegment),
            "trapezoid" => Ok(BumpShape::Trapezoid { ramp_m: ramp_mm / 1e3 }),
            "cosine" => Ok(BumpShape::Cosine),
            other => Err(parameter_named(
                py,
                format!("unknown bump {other:?} (known: circular, trapezoid, cosine, or a table of (x_m, height_m))"),
                "bump",
                other,
            )),
        };
    }
    let table = float_array(bump, "bump")?;
    let shape = table.shape().to_vec();
    if shape.len() != 2 || shape[1] != 2 {
        return Err(parameter(format!("a bump table must have shape (n, 2) of (x_m, height_m), not {shape:?}")));
    }
    let flat = f64_vec(&table.call_method0("ravel")?, "bump")?;
    Ok(BumpShape::Table { points: flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect() })
}

/// Simulates one crossing.
#[pyfunction]
#[pyo3(signature = (
    vehicle = None, condition = "intact", speed_kmh = 8.7, bump = None, angle_deg = 90.0, seed = None, *,
    damper = None, bump_height_mm = 50.0, bump_length_mm = 500.0, bump_ramp_mm = 150.0, approach_s = 1.5,
    duration_s = None, step_ms = 5.0
))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    vehicle: Option<&Bound<'_, PyAny>>,
    condition: &str,
    speed_kmh: f64,
    bump: Option<&Bound<'_, PyAny>>,
    angle_deg: f64,
    seed: Option<u64>,
    damper: Option<&Bound<'_, PyAny>>,
    bump_height_mm: f64,
    bump_length_mm: f64,
    bump_ramp_mm: f64,
    approach_s: f64,
    duration_s: Option<f64>,
    step_ms: f64,
) -> PyResult<PyLog> {
    let vehicle = self::vehicle(py, vehicle)?;
    let preset = CONDITIONS.iter().find(|(name, _)| *name == condition).ok_or_else(|| {
        let known: Vec<&str> = CONDITIONS.iter().map(|c| c.0).collect();
        parameter_named(
            py,
            format!("unknown condition {condition:?} (known: {})", known.join(", ")),
            "condition",
            condition,
        )
    })?;
    let (damper_state, condition_text) = match damper {
        Some(d) => {
            if condition != "intact" {
                return Err(parameter("give either `condition` or `damper`, not both"));
            }
            let values = f64_vec(d, "damper")?;
            let state = <[f64; 4]>::try_from(values.as_slice())
                .map_err(|_| parameter("`damper` needs four values FL, FR, RL, RR"))?;
            let text = values.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
            (state, format!("damper {text}"))
        }
        None => (preset.1, condition.to_string()),
    };
    let shape = match bump {
        Some(b) => bump_shape(py, b, bump_ramp_mm)?,
        None => BumpShape::CircularSegment,
    };
    let scenario = Scenario {
        speed_kmh,
        angle_deg,
        bump: Bump { shape, height_m: bump_height_mm / 1e3, length_m: bump_length_mm / 1e3 },
        damper_state,
        approach_s,
        duration_s: duration_s.unwrap_or(0.0),
        step_s: step_ms / 1e3,
    };
    let sensor = seed.map_or_else(SensorModel::ideal, SensorModel::envelope);
    let run = py.detach(|| {
        let sim = Simulation::new(&vehicle, &scenario, &sensor)?;
        Ok::<_, vdamp_core::Error>((sim.run_to_vec()?, sim.truth()))
    });
    let (samples, truth) = run.map_err(|e| core_error(py, &e))?;
    let sensor_text = seed.map_or_else(|| "ideal".into(), |s| format!("envelope seed {s}"));
    let log = vdamp_core::sim::simulated_log(&vehicle, samples, &truth, condition_text, &scenario, sensor_text);
    Ok(PyLog { log, path: None })
}

/// The example vehicle (VW Passat B8) as a dict: the starting point for `simulate(vehicle=...)`.
#[pyfunction]
fn example_vehicle(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let text = serde_json::to_string(&vdamp_core::estimate::passat_b8()).map_err(|e| parameter(e.to_string()))?;
    from_json(py, &text)
}

/// Adds `simulate` and `example_vehicle`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(example_vehicle, m)?)?;
    Ok(())
}
