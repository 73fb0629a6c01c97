//! Bekker's closed forms: plate pressure–sinkage and the rigid-wheel static
//! sinkage and compaction resistance (Bekker 1956/1969 as given in Wong,
//! *Theory of Ground Vehicles*, §5.1; seed 003 eq. 21 for the track form).

use contact::Soil;

use crate::ParamError;

/// Bekker pressure under a plate of width `b` (m) sunk `z` (m):
/// `p = (kc/b + kphi)·z^n`, Pa. Zero for `z ≤ 0`.
pub fn bekker_pressure(soil: &Soil, width: f64, sinkage: f64) -> f64 {
    if sinkage <= 0.0 {
        0.0
    } else {
        soil.bekker_modulus(width) * sinkage.powf(soil.n)
    }
}

/// Sinkage of a plate of width `b` (m) under a uniform pressure `p` (Pa), the
/// inverse of [`bekker_pressure`]: `z = (p/k)^(1/n)`, `k = kc/b + kphi`
/// (seed 003 eq. 21 with `p = W/(b·l)` for a track).
pub fn bekker_plate_sinkage(soil: &Soil, width: f64, pressure: f64) -> Result<f64, ParamError> {
    check_geometry(soil, 1.0, width, pressure.max(0.0))?;
    ParamError::check("pressure", pressure, pressure >= 0.0, "finite and >= 0 Pa")?;
    Ok((pressure / soil.bekker_modulus(width)).powf(1.0 / soil.n))
}

fn check_geometry(soil: &Soil, radius: f64, width: f64, load: f64) -> Result<(), ParamError> {
    soil.validate()?;
    ParamError::check("radius", radius, radius > 0.0, "finite and > 0 m")?;
    ParamError::check("width", width, width > 0.0, "finite and > 0 m")?;
    ParamError::check("load", load, load >= 0.0, "finite and >= 0 N")?;
    let k = soil.bekker_modulus(width);
    ParamError::check(
        "kc/b + kphi",
        k,
        k > 0.0,
        "> 0 N/m^(n+2) (kc too negative for this width)",
    )
}

/// Bekker's static sinkage of a rigid wheel of radius `r` and width `b`
/// under a vertical load `W` (N), m:
///
/// `z0 = [3W / ((3 − n)(kc + b·kphi)·√D)]^(2/(2n+1))`, `D = 2r`.
///
/// It follows from `W = b∫p dx` over the front half of the contact with the
/// chord approximated by `x² ≈ D(z0 − z)`, so it is accurate only for
/// `z0 ≪ D`; it needs `n < 3`. With that chord the integral is exactly
/// `W = b·k·√D·z0^(n+½)·B(n+1, ½)/2`; Bekker's factor `(3 − n)/3` equals
/// `B(n+1, ½)/2` only at `n = 0` and `n = 1` (it is 2.4 % low at n = 1.1 and
/// 6 % high at n = 0.5), a further error of the closed form for other `n`.
pub fn bekker_static_sinkage(
    load: f64,
    soil: &Soil,
    radius: f64,
    width: f64,
) -> Result<f64, ParamError> {
    check_geometry(soil, radius, width, load)?;
    ParamError::check("n", soil.n, soil.n < 3.0, "n < 3 for Bekker's closed form")?;
    let n = soil.n;
    let kb = soil.kc + width * soil.kphi;
    let d = 2.0 * radius;
    Ok((3.0 * load / ((3.0 - n) * kb * d.sqrt())).powf(2.0 / (2.0 * n + 1.0)))
}

/// Bekker's compaction resistance of a rigid wheel, N: the work of pressing a
/// rut of depth `z0` per unit travel,
/// `Rc = b∫₀^z0 p dz = (kc + b·kphi)·z0^(n+1)/(n+1)`, with `z0` from
/// [`bekker_static_sinkage`]. For `n = 1` it reduces to
/// `Rc = 0.85854·(W/√D)^(4/3)/(kc + b·kphi)^(1/3)`.
pub fn bekker_compaction_resistance(
    load: f64,
    soil: &Soil,
    radius: f64,
    width: f64,
) -> Result<f64, ParamError> {
    let z0 = bekker_static_sinkage(load, soil, radius, width)?;
    let n = soil.n;
    Ok((soil.kc + width * soil.kphi) * z0.powf(n + 1.0) / (n + 1.0))
}
