//! JSON patches of `MissionParams` for the example programs (sweep, trace, fidelity).

use serde_json::Value;
use tetherfly_core::mission::MissionParams;

pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

fn merge(base: &mut Value, patch: &Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                merge(b.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
        (b, p) => *b = p.clone(),
    }
}

/// The mission of the wind preset `preset` with `patch` merged into it. A top-level key
/// `"wind_at_50m_m_s"` rescales the preset's mean wind so that its log-law profile gives that
/// speed (m/s) at 50 m; a preset without mean wind stays calm.
pub fn preset_with_patch(preset: &str, patch: &Value) -> Result<MissionParams, BoxError> {
    let mut base = serde_json::to_value(MissionParams::preset(preset)?)?;
    let mut patch = patch.clone();
    let wind_at_50m = patch
        .as_object_mut()
        .and_then(|o| o.remove("wind_at_50m_m_s"))
        .and_then(|v| v.as_f64());
    merge(&mut base, &patch);
    let mut params: MissionParams = serde_json::from_value(base)?;
    if let Some(target_m_s) = wind_at_50m {
        let wind = &mut params.sim.wind;
        if wind.mean_speed_m_s > 0.0 {
            wind.mean_speed_m_s *= target_m_s / wind.mean_speed_at_m_s(50.0);
        }
    }
    Ok(params)
}
