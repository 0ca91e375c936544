//! Numbers out of parsed JSON, the one place the checker's readers share.

use serde_json::Value;

pub(crate) fn num(v: &Value, what: &str) -> Result<f64, String> {
    v.as_f64().ok_or_else(|| format!("{what}: not a number"))
}

pub(crate) fn nums<const K: usize>(v: &Value, what: &str) -> Result<[f64; K], String> {
    let a = v.as_array().filter(|a| a.len() == K).ok_or_else(|| format!("{what}: not {K} numbers"))?;
    let mut out = [0.0; K];
    for (k, x) in a.iter().enumerate() {
        out[k] = num(x, what)?;
    }
    Ok(out)
}
