//! The analytic profiles.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

use crate::{GroundBounds, Terrain, TerrainError, check};

/// Default horizontal width of the ramp that stands for a vertical face, m.
pub const DEFAULT_EDGE_WIDTH: f64 = 1.0e-3;

fn default_edge_width() -> f64 {
    DEFAULT_EDGE_WIDTH
}

/// A ground profile. All lengths in m, angles in rad. See the crate docs for
/// the equations. Deserialized values must be checked with
/// [`Profile::validate`]; the constructors do it themselves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Profile {
    /// Horizontal ground at height `height`.
    Flat {
        /// Ground height, m.
        height: f64,
    },
    /// Flat (z = 0) up to `start_x`, then a constant inclination `angle`.
    Slope {
        /// Inclination, rad, in (−π/2, π/2).
        angle: f64,
        /// Where the slope begins, m.
        start_x: f64,
    },
    /// A step of height `height` at `x` (negative: a step down), modelled as
    /// a ramp `edge_width` wide that ends at `x`.
    Step {
        /// Step height, m.
        height: f64,
        /// Position of the step face (top edge), m.
        x: f64,
        /// Horizontal width of the face ramp, m (> 0).
        #[serde(default = "default_edge_width")]
        edge_width: f64,
    },
    /// A vertical wall of height `height` whose face is at `x` (the ground is
    /// z = 0 for `x < x − edge_width`, z = height beyond `x`). The face is a
    /// ramp `edge_width` wide (default 1 mm).
    Wall {
        /// Wall height, m (> 0).
        height: f64,
        /// Position of the wall face, m.
        x: f64,
        /// Horizontal width of the face ramp, m (> 0).
        #[serde(default = "default_edge_width")]
        edge_width: f64,
    },
    /// A smooth round bump (rock): `z = h(1 + cos(2π(x − xc)/L))/2` on
    /// `|x − xc| < L/2`.
    Bump {
        /// Peak height, m (> 0).
        height: f64,
        /// Base length, m (> 0).
        length: f64,
        /// Centre, m.
        center_x: f64,
    },
    /// `z = amplitude · sin(2π x / wavelength)`.
    Sinusoid {
        /// Amplitude, m (≥ 0).
        amplitude: f64,
        /// Wavelength, m (> 0).
        wavelength: f64,
    },
    /// A slope whose inclination grows linearly with distance,
    /// `θ(x) = rate·(x − start_x)`, capped at `max_angle`.
    IncreasingSlope {
        /// Where the slope begins, m.
        start_x: f64,
        /// Growth of the inclination, rad/m (> 0).
        rate: f64,
        /// Largest inclination, rad, in (0, π/2).
        max_angle: f64,
    },
    /// Piecewise-linear `z = g(x)` through the points, constant beyond the
    /// ends. `x` strictly increasing, at least two points.
    Piecewise {
        /// Abscissae, m, strictly increasing.
        x: Vec<f64>,
        /// Heights, m.
        z: Vec<f64>,
    },
    /// `left` for `y ≥ 0`, `right` for `y < 0` (a one-sided obstacle).
    Split {
        /// Profile on the left side (y ≥ 0).
        left: Box<Profile>,
        /// Profile on the right side (y < 0).
        right: Box<Profile>,
    },
}

impl Profile {
    /// Flat ground at height `height`.
    pub fn flat(height: f64) -> Result<Self, TerrainError> {
        let p = Profile::Flat { height };
        p.validate()?;
        Ok(p)
    }

    /// A constant slope of `angle` (rad) beginning at `start_x`.
    pub fn slope(angle: f64, start_x: f64) -> Result<Self, TerrainError> {
        let p = Profile::Slope { angle, start_x };
        p.validate()?;
        Ok(p)
    }

    /// A step of `height` at `x` with the default 1 mm face ramp.
    pub fn step(height: f64, x: f64) -> Result<Self, TerrainError> {
        let p = Profile::Step {
            height,
            x,
            edge_width: DEFAULT_EDGE_WIDTH,
        };
        p.validate()?;
        Ok(p)
    }

    /// A vertical wall of `height` with its face at `x` (1 mm face ramp).
    pub fn wall(height: f64, x: f64) -> Result<Self, TerrainError> {
        let p = Profile::Wall {
            height,
            x,
            edge_width: DEFAULT_EDGE_WIDTH,
        };
        p.validate()?;
        Ok(p)
    }

    /// A round bump of peak `height` and base `length` centred at `center_x`.
    pub fn bump(height: f64, length: f64, center_x: f64) -> Result<Self, TerrainError> {
        let p = Profile::Bump {
            height,
            length,
            center_x,
        };
        p.validate()?;
        Ok(p)
    }

    /// A sinusoid of `amplitude` and `wavelength`.
    pub fn sinusoid(amplitude: f64, wavelength: f64) -> Result<Self, TerrainError> {
        let p = Profile::Sinusoid {
            amplitude,
            wavelength,
        };
        p.validate()?;
        Ok(p)
    }

    /// An increasing slope (seed 004 EXP-1).
    pub fn increasing_slope(start_x: f64, rate: f64, max_angle: f64) -> Result<Self, TerrainError> {
        let p = Profile::IncreasingSlope {
            start_x,
            rate,
            max_angle,
        };
        p.validate()?;
        Ok(p)
    }

    /// A piecewise-linear profile through `(x[i], z[i])`.
    pub fn piecewise(x: Vec<f64>, z: Vec<f64>) -> Result<Self, TerrainError> {
        let p = Profile::Piecewise { x, z };
        p.validate()?;
        Ok(p)
    }

    /// Different profiles on the left (y ≥ 0) and right (y < 0) sides.
    pub fn split(left: Profile, right: Profile) -> Result<Self, TerrainError> {
        let p = Profile::Split {
            left: Box::new(left),
            right: Box::new(right),
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), TerrainError> {
        match self {
            Profile::Flat { height } => check("height", *height, true, "finite"),
            Profile::Slope { angle, start_x } => {
                check(
                    "angle",
                    *angle,
                    angle.abs() < FRAC_PI_2,
                    "-pi/2 < angle < pi/2 rad",
                )?;
                check("start_x", *start_x, true, "finite")
            }
            Profile::Step {
                height,
                x,
                edge_width,
            } => {
                check("height", *height, true, "finite")?;
                check("x", *x, true, "finite")?;
                check("edge_width", *edge_width, *edge_width > 0.0, "> 0 m")
            }
            Profile::Wall {
                height,
                x,
                edge_width,
            } => {
                check("height", *height, *height > 0.0, "> 0 m")?;
                check("x", *x, true, "finite")?;
                check("edge_width", *edge_width, *edge_width > 0.0, "> 0 m")
            }
            Profile::Bump {
                height,
                length,
                center_x,
            } => {
                check("height", *height, *height > 0.0, "> 0 m")?;
                check("length", *length, *length > 0.0, "> 0 m")?;
                check("center_x", *center_x, true, "finite")
            }
            Profile::Sinusoid {
                amplitude,
                wavelength,
            } => {
                check("amplitude", *amplitude, *amplitude >= 0.0, ">= 0 m")?;
                check("wavelength", *wavelength, *wavelength > 0.0, "> 0 m")
            }
            Profile::IncreasingSlope {
                start_x,
                rate,
                max_angle,
            } => {
                check("start_x", *start_x, true, "finite")?;
                check("rate", *rate, *rate > 0.0, "> 0 rad/m")?;
                check(
                    "max_angle",
                    *max_angle,
                    *max_angle > 0.0 && *max_angle < FRAC_PI_2,
                    "0 < max_angle < pi/2 rad",
                )
            }
            Profile::Piecewise { x, z } => {
                if x.len() != z.len() {
                    return Err(TerrainError::Parameter {
                        name: "z (number of points)",
                        value: z.len() as f64,
                        rule: "as many heights as abscissae",
                    });
                }
                check(
                    "x (number of points)",
                    x.len() as f64,
                    x.len() >= 2,
                    ">= 2 points",
                )?;
                for (i, (&xi, &zi)) in x.iter().zip(z).enumerate() {
                    check("x", xi, true, "finite")?;
                    check("z", zi, true, "finite")?;
                    if i > 0 && xi <= x[i - 1] {
                        return Err(TerrainError::Parameter {
                            name: "x",
                            value: xi,
                            rule: "strictly increasing",
                        });
                    }
                }
                Ok(())
            }
            Profile::Split { left, right } => {
                left.validate()?;
                right.validate()
            }
        }
    }

    /// Height and slope `(g, dg/dx)` of a profile that depends on `x` only;
    /// for [`Profile::Split`] the side is chosen by `y`.
    fn eval(&self, x: f64, y: f64) -> (f64, f64) {
        match self {
            Profile::Flat { height } => (*height, 0.0),
            Profile::Slope { angle, start_x } => {
                if x <= *start_x {
                    (0.0, 0.0)
                } else {
                    let t = angle.tan();
                    (t * (x - start_x), t)
                }
            }
            Profile::Step {
                height,
                x: x_face,
                edge_width,
            }
            | Profile::Wall {
                height,
                x: x_face,
                edge_width,
            } => ramp(x, *x_face - *edge_width, *x_face, *height),
            Profile::Bump {
                height,
                length,
                center_x,
            } => {
                let u = x - center_x;
                if u.abs() >= 0.5 * length {
                    (0.0, 0.0)
                } else {
                    let k = 2.0 * PI / length;
                    (
                        0.5 * height * (1.0 + (k * u).cos()),
                        -0.5 * height * k * (k * u).sin(),
                    )
                }
            }
            Profile::Sinusoid {
                amplitude,
                wavelength,
            } => {
                let k = 2.0 * PI / wavelength;
                (amplitude * (k * x).sin(), amplitude * k * (k * x).cos())
            }
            Profile::IncreasingSlope {
                start_x,
                rate,
                max_angle,
            } => {
                let s = x - start_x;
                if s <= 0.0 {
                    return (0.0, 0.0);
                }
                let s_cap = max_angle / rate;
                let z_of = |s: f64| -(rate * s).cos().ln() / rate;
                if s <= s_cap {
                    (z_of(s), (rate * s).tan())
                } else {
                    let t = max_angle.tan();
                    (z_of(s_cap) + t * (s - s_cap), t)
                }
            }
            Profile::Piecewise { x: xs, z: zs } => piecewise(xs, zs, x),
            Profile::Split { left, right } => {
                if y >= 0.0 {
                    left.eval(x, y)
                } else {
                    right.eval(x, y)
                }
            }
        }
    }
}

/// Linear ramp from 0 at `x0` to `h` at `x1`.
fn ramp(x: f64, x0: f64, x1: f64, h: f64) -> (f64, f64) {
    if x <= x0 {
        (0.0, 0.0)
    } else if x >= x1 {
        (h, 0.0)
    } else {
        let slope = h / (x1 - x0);
        (slope * (x - x0), slope)
    }
}

fn piecewise(xs: &[f64], zs: &[f64], x: f64) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    if x.is_nan() {
        // (no piece holds it: the search below would index before the
        // first node)
        return (f64::NAN, f64::NAN);
    }
    if x <= xs[0] {
        return (zs[0], 0.0);
    }
    if x >= xs[n - 1] {
        return (zs[n - 1], 0.0);
    }
    // first index with xs[i] > x; 1 <= i <= n-1
    let i = xs.partition_point(|&xi| xi <= x);
    let (x0, x1, z0, z1) = (xs[i - 1], xs[i], zs[i - 1], zs[i]);
    let slope = (z1 - z0) / (x1 - x0);
    (z0 + slope * (x - x0), slope)
}

impl Profile {
    /// Height only, without the slope (cheaper for the transcendental
    /// profiles, which the vehicles call most).
    fn eval_height(&self, x: f64, y: f64) -> f64 {
        match self {
            Profile::Flat { height } => *height,
            Profile::Sinusoid {
                amplitude,
                wavelength,
            } => amplitude * (2.0 * PI / wavelength * x).sin(),
            Profile::Bump {
                height,
                length,
                center_x,
            } => {
                let u = x - center_x;
                if u.abs() >= 0.5 * length {
                    0.0
                } else {
                    0.5 * height * (1.0 + (2.0 * PI / length * u).cos())
                }
            }
            Profile::Split { left, right } => {
                if y >= 0.0 {
                    left.eval_height(x, y)
                } else {
                    right.eval_height(x, y)
                }
            }
            _ => self.eval(x, y).0,
        }
    }
}

impl Terrain for Profile {
    fn height(&self, x: f64, y: f64) -> f64 {
        self.eval_height(x, y)
    }

    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        (self.eval(x, y).1, 0.0)
    }

    /// A plane: `(h, 0, 0)`. A sinusoid `g = A sin(kx)`, `k = 2π/λ`:
    /// `g_x = A k cos(kx)`, `g_xx = −A k² sin(kx)`, so along `d`
    /// `g_ss = g_xx d_x²` (the height and gradient as `height_and_gradient`'s,
    /// bit for bit). Other profiles (kinks, steps, piecewise and composed
    /// profiles): `None`.
    fn height_with_curvature(
        &self,
        x: f64,
        _y: f64,
        dx: f64,
        _dy: f64,
    ) -> Option<(f64, (f64, f64), f64)> {
        match self {
            Profile::Flat { height } => Some((*height, (0.0, 0.0), 0.0)),
            Profile::Sinusoid {
                amplitude,
                wavelength,
            } => {
                let k = 2.0 * PI / wavelength;
                let (sin, cos) = (k * x).sin_cos();
                Some((
                    amplitude * sin,
                    (amplitude * k * cos, 0.0),
                    -amplitude * k * k * sin * dx * dx,
                ))
            }
            _ => None,
        }
    }

    /// One evaluation for both (the height of `eval` is `eval_height`'s
    /// expression for every profile, so the values are `height` and
    /// `gradient`'s bit for bit: unit test).
    fn height_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        let (z, slope) = self.eval(x, y);
        (z, (slope, 0.0))
    }

    fn flat_height(&self) -> Option<f64> {
        match self {
            Profile::Flat { height } => Some(*height),
            Profile::Split { left, right } => match (left.flat_height(), right.flat_height()) {
                (Some(a), Some(b)) if a == b => Some(a),
                _ => None,
            },
            _ => None,
        }
    }

    fn varies_across_wheel(&self) -> bool {
        false
    }

    /// A horizontal plane (as [`Terrain::flat_height`]) is its own bounds:
    /// one height, no slope, no curvature. A sinusoid `g = A sin(kx)`,
    /// `k = 2π/λ`, has `|g| ≤ |A|`, `|g'| ≤ |A| k` and `|g''| ≤ |A| k²`
    /// everywhere (along a horizontal line of unit speed at angle `φ` to `x`
    /// the second derivative is `g''·cos²φ`, no larger), widened by one part
    /// in 10⁹ for the rounding of `k`, `A k` and `A k²`; the rectangle does
    /// not narrow them (the contact search needs them only to be true).
    /// Other profiles (steps, walls, kinks between pieces) give none.
    fn bounds_in(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<GroundBounds> {
        if !(x0 <= x1 && y0 <= y1) {
            return None;
        }
        if let Profile::Sinusoid {
            amplitude,
            wavelength,
        } = self
        {
            let a = amplitude.abs();
            let k = 2.0 * PI / wavelength;
            let widen = 1.0 + 1e-9;
            return Some(GroundBounds {
                z_min: -a * widen,
                z_max: a * widen,
                slope_max: a * k * widen,
                curvature_max: a * k * k * widen,
            });
        }
        let z = self.flat_height()?;
        Some(GroundBounds {
            z_min: z,
            z_max: z,
            slope_max: 0.0,
            curvature_max: 0.0,
        })
    }
}
