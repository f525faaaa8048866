//! The JSON document of `proxygi tables --json`: the unclamped curves behind the tables,
//! PG07's fit of `D(theta)` beside the exact one, and the solved expansion factors.

use proxygi_core::eta::{solve_eta, solve_eta_indirect};
use proxygi_core::indirect::{d_exact, d_paper_fit_f64};
use proxygi_core::log::log_visibility_zh;
use proxygi_core::ol::OlTable;
use proxygi_core::zonal::sphere_visibility_zh;
use serde_json::{json, Value};

use crate::TableSpec;

/// The tolerance of the expansion factors: one 8-bit step of a unit shade (PG07 section 4.1).
pub const ETA_TOLERANCE: f64 = 1.0 / 256.0;

/// The SH convention, stated once for readers of the document.
const CONVENTION: &str = "real orthonormal SH with the Condon-Shortley phase, coefficient (l, m) at index \
    l*l + l + m, basis evaluated on world-space unit vectors (x, y, z) with polar axis +Z; ZH vectors hold the \
    m = 0 coefficients of a function symmetric about +z and are rotated to an axis with PG07 eq. 8; order n = \
    bands 0..n-1";

/// The document (module doc), computed from `proxygi-core` at the table grid's abscissae
/// `sin(theta) = k / (len - 1)`, `k = 1..len` (0 is left out: every curve is 0 or its limit
/// there), so it lists exactly the values the unclamped tables hold, in f64. Solves both
/// expansion factors (well under a second in release builds).
#[must_use]
pub fn tables_json(spec: &TableSpec) -> Value {
    let last = spec.sin_theta_len.max(2) - 1;
    let sin_theta: Vec<f64> = (1..=last).map(|k| k as f64 / last as f64).collect();
    let log: Vec<Vec<f64>> = sin_theta.iter().map(|&a| log_visibility_zh(4, a)).collect();
    let vis: Vec<Vec<f64>> = sin_theta.iter().map(|&a| sphere_visibility_zh(3, a)).collect();
    let d_ex: Vec<[f64; 3]> = sin_theta.iter().map(|&a| d_exact(a)).collect();
    let d_fit: Vec<[f64; 3]> = sin_theta.iter().map(|&a| d_paper_fit_f64(a)).collect();
    let ol = OlTable::fit(4, spec.ol_len);
    let norm: Vec<f64> = (0..ol.lut.len()).map(|k| f64::from(ol.lut.x(k))).collect();
    let a: Vec<f32> = ol.lut.values.iter().map(|v| v[0]).collect();
    let b: Vec<f32> = ol.lut.values.iter().map(|v| v[1]).collect();
    let shadow = solve_eta(4, ETA_TOLERANCE);
    let indirect = solve_eta_indirect(3, ETA_TOLERANCE);
    json!({
        "convention": CONVENTION,
        "log_visibility": {
            "description": "ZH of SHEXP's clamped SH log of the environment visibility 1 - cap of one blocker along +z (unclamped by eta)",
            "order": 4,
            "sin_theta": sin_theta,
            "zh": log,
        },
        "visibility": {
            "description": "ZH of the blocker's cap indicator (PG07's V_i) along +z (unclamped by eta)",
            "order": 3,
            "sin_theta": sin_theta,
            "zh": vis,
        },
        "ol": {
            "description": "SHEXP optimal-linear exp: exp*(fhat) ~= a 1 + b fhat against |fhat|, order 4",
            "norm": norm,
            "a": a,
            "b": b,
        },
        "d": {
            "description": "PG07 eq. 14's averaged-normal ZH D(theta), exact and the paper's polynomial fit",
            "sin_theta": sin_theta,
            "exact": d_ex,
            "paper_fit": d_fit,
        },
        "eta": {
            "tolerance": ETA_TOLERANCE,
            "shadow_order4_tol_1_256": shadow.eta,
            "shadow_order4_log_exp": shadow.log_exp.eta,
            "indirect_order3": indirect.eta,
            "indirect_order3_exact_operator": indirect.exact.eta,
            "shadow": shadow,
            "indirect": indirect,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn document_has_the_curves_and_the_expansion_factors() {
        let spec = TableSpec { sin_theta_len: 33, ol_len: 17 };
        let doc = tables_json(&spec);
        let len = |path: &str| doc.pointer(path).and_then(Value::as_array).map_or(0, Vec::len);
        for path in
            ["/log_visibility/sin_theta", "/log_visibility/zh", "/visibility/zh", "/d/exact", "/d/paper_fit"]
        {
            assert_eq!(len(path), 32, "{path}");
        }
        for path in ["/ol/norm", "/ol/a", "/ol/b"] {
            assert_eq!(len(path), 17, "{path}");
        }
        assert_eq!(doc.pointer("/log_visibility/order").and_then(Value::as_u64), Some(4));
        assert_eq!(doc.pointer("/log_visibility/zh/0").and_then(Value::as_array).map(Vec::len), Some(4));
        assert_eq!(doc.pointer("/visibility/zh/31").and_then(Value::as_array).map(Vec::len), Some(3));
        assert_eq!(doc.pointer("/log_visibility/sin_theta/31").and_then(Value::as_f64), Some(1.0));
        let eta = |key: &str| doc.pointer(&format!("/eta/{key}")).and_then(Value::as_f64).unwrap_or(f64::NAN);
        // proxygi_core::eta's tests check these values against direct integration.
        assert!((27.5..29.0).contains(&eta("shadow_order4_tol_1_256")));
        assert!((12.5..14.5).contains(&eta("indirect_order3")));
        assert!(doc["convention"].as_str().is_some_and(|s| s.contains("Condon-Shortley")));
        // PG07's fit of D tracks the exact D (relative error below 1% everywhere).
        let ex = doc["d"]["exact"].as_array().cloned().unwrap_or_default();
        let fit = doc["d"]["paper_fit"].as_array().cloned().unwrap_or_default();
        for (e, f) in ex.iter().zip(&fit) {
            for l in 0..3 {
                let (e, f) = (e[l].as_f64().unwrap_or(f64::NAN), f[l].as_f64().unwrap_or(f64::NAN));
                assert!((e - f).abs() < 1e-2 * e.abs(), "{e} vs {f}");
            }
        }
    }
}
