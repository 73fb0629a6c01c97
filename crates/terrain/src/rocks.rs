//! Rock fields: seeded random rocks with the size–frequency distribution
//! of Golombek & Rapp (1997), and a terrain that puts them on any ground.
//!
//! # Size–frequency model
//! Golombek & Rapp (1997, "Size-frequency distributions of rocks on Mars
//! and Earth analog sites: implications for future landed missions",
//! J. Geophys. Res. 102(E2), 4117–4129) fit the rocks of the Viking landing
//! sites and of terrestrial analogues with the cumulative fractional area
//!
//! `F_k(D) = k·exp(−q(k)·D)`,  `q(k) = 1.79 + 0.152/k`  (D in m),
//!
//! the fraction of the ground covered by rocks of diameter `D` or larger,
//! `k` the total fraction covered by rocks (the same equation and `q(k)` are
//! restated by Golombek et al. 2003, J. Geophys. Res. 108(E12), 8086, for
//! the MER landing sites, and used up to k ≈ 0.3–0.4). From it the number
//! of rocks per m² with diameter in `[D, D + dD]` is the area density
//! `−F_k'(D) dD` over the area of one rock, `πD²/4`:
//!
//! `n(D) = 4·k·q·exp(−q·D) / (π·D²)`.
//!
//! A field on the rectangle `[x_min, x_max] × [y_min, y_max]` holds the rocks
//! with `d_min ≤ D ≤ d_max`: their number is Poisson with mean
//! `A·∫n(D)dD` (A the rectangle's area; the integral by Simpson's rule on
//! `ln D`), centres uniform on the rectangle (rocks may overlap, as the
//! model counts area covered per rock), diameters drawn from `n(D)` by
//! rejection (proposal ∝ 1/D², acceptance `exp(−q(D − d_min))`). The
//! expected area fraction of rocks ≥ D is then `F_k(D) − F_k(d_max)`; a test
//! checks a large field against it.
//!
//! # Heights and shape
//! Height `h = height_ratio·D` with `height_ratio = 0.5` by default:
//! **assumed**, after the rule of thumb that Martian rocks stand about half
//! as high as they are wide, used with the exponential model for MER
//! landing-hazard estimates (Golombek et al. 2003; Golombek & Rapp 1997
//! derived site-specific linear height–diameter fits at the Viking sites,
//! which are not reproduced here). Each rock is a smooth dome of radius
//! `R = D/2`,
//!
//! `z(r) = h·(1 − r²/R²)²` for `r < R`, 0 beyond,
//!
//! (our choice: C¹ — its slope is zero at the rim and at the top, largest
//! `8h/(3√3·R)` at `r = R/√3`, i.e. 57° for `h = R` — and cheap: no root).
//! Where rocks overlap the ground is the tallest of them at that point (a
//! union of rocks, not a pile: heights do not add), so the surface has a
//! crease where two domes cross.
//!
//! # Random numbers
//! SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014): the generator is integer arithmetic only, so
//! its stream is the same on every platform. The draws also use `exp` (the
//! acceptance test) and `ln` (the Poisson gaps) of the platform's maths
//! library, so the field is bit-identical wherever those agree (Linux
//! x86-64 is pinned by a test); a last-bit difference elsewhere could, rarely,
//! flip one acceptance or the count.
//!
//! # Speed
//! The rocks are binned in a uniform grid of square buckets (each rock in
//! every bucket its disc touches; the bucket side is chosen for about two
//! rock centres per bucket); a query reads the rocks of one bucket, O(1)
//! whatever the field's size.

use std::f64::consts::PI;

use crate::{GroundBounds, Terrain, TerrainError, check};

/// `q(k) = 1.79 + 0.152/k` (1/m) of Golombek & Rapp (1997).
pub fn golombek_rapp_q(k: f64) -> f64 {
    1.79 + 0.152 / k
}

/// `F_k(D) = k·exp(−q(k)·D)`: the fraction of the ground covered by rocks of
/// diameter `D` (m) or larger, Golombek & Rapp (1997).
pub fn golombek_rapp_area(k: f64, d: f64) -> f64 {
    k * (-golombek_rapp_q(k) * d).exp()
}

/// What a [`RockField`] is drawn from. Lengths in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RockFieldParams {
    /// Total fractional area covered by rocks, `k` of Golombek & Rapp, in
    /// (0, 1) (their fits cover about 0.05–0.4).
    pub k: f64,
    /// Seed of the random numbers.
    pub seed: u64,
    /// Smallest rock diameter, m (> 0).
    pub d_min: f64,
    /// Largest rock diameter, m (> d_min, ≤ 10).
    pub d_max: f64,
    /// Rectangle holding the rock centres, m.
    pub x_min: f64,
    /// Rectangle holding the rock centres, m.
    pub x_max: f64,
    /// Rectangle holding the rock centres, m.
    pub y_min: f64,
    /// Rectangle holding the rock centres, m.
    pub y_max: f64,
    /// Rock height over diameter (0.5: assumed, see the module docs).
    pub height_ratio: f64,
}

impl Default for RockFieldParams {
    /// k = 0.1, seed 1, rocks 5 cm – 0.5 m on x ∈ [0, 10] m, y ∈ [−2, 2] m,
    /// height half the diameter.
    fn default() -> Self {
        Self {
            k: 0.1,
            seed: 1,
            d_min: 0.05,
            d_max: 0.5,
            x_min: 0.0,
            x_max: 10.0,
            y_min: -2.0,
            y_max: 2.0,
            height_ratio: 0.5,
        }
    }
}

/// Most rocks a field may hold (memory: 32 bytes a rock and bucket entry).
pub const MAX_ROCKS: f64 = 1.0e7;

impl RockFieldParams {
    /// Checks every parameter against its range and the expected number of
    /// rocks against [`MAX_ROCKS`].
    pub fn validate(&self) -> Result<(), TerrainError> {
        check("rocks.k", self.k, self.k > 0.0 && self.k < 1.0, "0 < k < 1")?;
        check(
            "rocks.d_min",
            self.d_min,
            self.d_min > 0.0 && self.d_min <= 10.0,
            "0 < d_min <= 10 m",
        )?;
        check(
            "rocks.d_max",
            self.d_max,
            self.d_max > self.d_min && self.d_max <= 10.0,
            "d_min < d_max <= 10 m",
        )?;
        check(
            "rocks.x_min",
            self.x_min,
            self.x_min.abs() <= 1e5,
            "|x_min| <= 1e5 m",
        )?;
        check(
            "rocks.x_max",
            self.x_max,
            self.x_max > self.x_min && self.x_max.abs() <= 1e5,
            "x_min < x_max, |x_max| <= 1e5 m",
        )?;
        check(
            "rocks.y_min",
            self.y_min,
            self.y_min.abs() <= 1e5,
            "|y_min| <= 1e5 m",
        )?;
        check(
            "rocks.y_max",
            self.y_max,
            self.y_max > self.y_min && self.y_max.abs() <= 1e5,
            "y_min < y_max, |y_max| <= 1e5 m",
        )?;
        check(
            "rocks.height_ratio",
            self.height_ratio,
            self.height_ratio > 0.0 && self.height_ratio <= 2.0,
            "0 < height_ratio <= 2",
        )?;
        let n = self.expected_count();
        check(
            "rocks: expected number of rocks (k, d_min and the rectangle)",
            n,
            n <= MAX_ROCKS,
            "<= 1e7 rocks: raise d_min or shrink the rectangle",
        )
    }

    /// Area of the rectangle, m².
    pub fn area(&self) -> f64 {
        (self.x_max - self.x_min) * (self.y_max - self.y_min)
    }

    /// Expected number of rocks per m² with `d_min ≤ D ≤ d_max`,
    /// `∫ n(D) dD` (module docs), by Simpson's rule on `ln D`.
    pub fn density(&self) -> f64 {
        let q = golombek_rapp_q(self.k);
        let c = 4.0 * self.k * q / PI;
        // ∫ c e^{-qD}/D² dD = ∫ c e^{-q e^u} e^{-u} du, u = ln D
        let (a, b) = (self.d_min.ln(), self.d_max.ln());
        let n = 2000;
        let h = (b - a) / n as f64;
        let f = |u: f64| c * (-q * u.exp()).exp() * (-u).exp();
        let mut s = f(a) + f(b);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            s += w * f(a + i as f64 * h);
        }
        s * h / 3.0
    }

    /// Expected number of rocks in the rectangle.
    pub fn expected_count(&self) -> f64 {
        self.density() * self.area()
    }
}

/// One rock: centre, diameter and height, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rock {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Diameter, m.
    pub diameter: f64,
    /// Height of the top above the ground, m.
    pub height: f64,
}

/// SplitMix64 (Steele, Lea & Flood 2014).
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1].
    fn uniform_open0(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Poisson with mean `lambda`, by counting exponential gaps (O(λ)).
    fn poisson(&mut self, lambda: f64) -> usize {
        let mut t = 0.0;
        let mut n = 0;
        loop {
            t -= self.uniform_open0().ln();
            if t > lambda {
                return n;
            }
            n += 1;
        }
    }
}

/// One bucket entry: centre, 1/R², height.
#[derive(Debug, Clone, Copy)]
struct Entry {
    x: f64,
    y: f64,
    inv_r2: f64,
    h: f64,
}

/// A set of rocks with a spatial index (module docs). Its [`Terrain`]
/// height is the rocks alone on z = 0; [`WithRocks`] puts them on a ground.
#[derive(Clone)]
pub struct RockField {
    rocks: Vec<Rock>,
    bx0: f64,
    by0: f64,
    inv_bucket: f64,
    nbx: usize,
    nby: usize,
    /// Bucket `b`'s entries are `entries[start[b]..start[b + 1]]`.
    start: Vec<u32>,
    entries: Vec<Entry>,
}

impl std::fmt::Debug for RockField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RockField")
            .field("rocks", &self.rocks.len())
            .field("buckets", &(self.nbx, self.nby))
            .field("bucket", &(1.0 / self.inv_bucket))
            .finish_non_exhaustive()
    }
}

impl RockField {
    /// Draws a field from `params` (module docs): the same parameters give
    /// the same rocks (bit for bit where the maths library agrees).
    pub fn generate(params: &RockFieldParams) -> Result<Self, TerrainError> {
        params.validate()?;
        let p = params;
        let mut rng = SplitMix64(p.seed);
        let count = rng.poisson(p.expected_count());
        let q = golombek_rapp_q(p.k);
        let (inv_min, inv_max) = (1.0 / p.d_min, 1.0 / p.d_max);
        let mut rocks = Vec::with_capacity(count);
        for _ in 0..count {
            let x = p.x_min + (p.x_max - p.x_min) * rng.uniform();
            let y = p.y_min + (p.y_max - p.y_min) * rng.uniform();
            let d = loop {
                let d = 1.0 / (inv_min - rng.uniform() * (inv_min - inv_max));
                if rng.uniform() < (-q * (d - p.d_min)).exp() {
                    break d.clamp(p.d_min, p.d_max);
                }
            };
            rocks.push(Rock {
                x,
                y,
                diameter: d,
                height: p.height_ratio * d,
            });
        }
        Self::from_rocks(rocks)
    }

    /// A field of the given rocks (diameters and heights > 0, finite).
    pub fn from_rocks(rocks: Vec<Rock>) -> Result<Self, TerrainError> {
        for r in &rocks {
            check("rock x", r.x, true, "finite")?;
            check("rock y", r.y, true, "finite")?;
            check("rock diameter", r.diameter, r.diameter > 0.0, "> 0 m")?;
            check("rock height", r.height, r.height > 0.0, "> 0 m")?;
        }
        if rocks.is_empty() {
            return Ok(Self {
                rocks,
                bx0: 0.0,
                by0: 0.0,
                inv_bucket: 1.0,
                nbx: 0,
                nby: 0,
                start: vec![0],
                entries: Vec::new(),
            });
        }
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let (mut n, mut d_max) = (0.0, 0.0_f64);
        for r in &rocks {
            let rad = 0.5 * r.diameter;
            lo = (lo.0.min(r.x - rad), lo.1.min(r.y - rad));
            hi = (hi.0.max(r.x + rad), hi.1.max(r.y + rad));
            d_max = d_max.max(r.diameter);
            n += 1.0;
        }
        let extent = ((hi.0 - lo.0) * (hi.1 - lo.1)).max(1e-12);
        // About two rock centres per bucket, not smaller than needed to keep
        // the bucket count below 2^24.
        let mut bucket = (2.0 * extent / n).sqrt().min(d_max.max(1e-3));
        bucket = bucket.max((extent / (1u64 << 24) as f64).sqrt());
        let nbx = ((hi.0 - lo.0) / bucket).floor() as usize + 1;
        let nby = ((hi.1 - lo.1) / bucket).floor() as usize + 1;
        let inv_bucket = 1.0 / bucket;
        let span = |r: &Rock| {
            let rad = 0.5 * r.diameter;
            let cell = |v: f64, v0: f64, n: usize| {
                (((v - v0) * inv_bucket).floor().max(0.0) as usize).min(n - 1)
            };
            (
                cell(r.x - rad, lo.0, nbx),
                cell(r.x + rad, lo.0, nbx),
                cell(r.y - rad, lo.1, nby),
                cell(r.y + rad, lo.1, nby),
            )
        };
        let mut counts = vec![0u32; nbx * nby + 1];
        for r in &rocks {
            let (i0, i1, j0, j1) = span(r);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    counts[j * nbx + i + 1] += 1;
                }
            }
        }
        for b in 1..counts.len() {
            counts[b] += counts[b - 1];
        }
        let start = counts;
        let total = start[nbx * nby] as usize;
        let mut fill = start.clone();
        let mut entries = vec![
            Entry {
                x: 0.0,
                y: 0.0,
                inv_r2: 0.0,
                h: 0.0
            };
            total
        ];
        for r in &rocks {
            let (i0, i1, j0, j1) = span(r);
            let rad = 0.5 * r.diameter;
            let e = Entry {
                x: r.x,
                y: r.y,
                inv_r2: 1.0 / (rad * rad),
                h: r.height,
            };
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let b = j * nbx + i;
                    entries[fill[b] as usize] = e;
                    fill[b] += 1;
                }
            }
        }
        Ok(Self {
            rocks,
            bx0: lo.0,
            by0: lo.1,
            inv_bucket,
            nbx,
            nby,
            start,
            entries,
        })
    }

    /// The rocks, in the order drawn.
    pub fn rocks(&self) -> &[Rock] {
        &self.rocks
    }

    /// Bytes of heap memory the field holds.
    pub fn heap_bytes(&self) -> usize {
        self.rocks.capacity() * std::mem::size_of::<Rock>()
            + self.start.capacity() * 4
            + self.entries.capacity() * std::mem::size_of::<Entry>()
    }

    #[inline(always)]
    fn bucket(&self, x: f64, y: f64) -> &[Entry] {
        let u = (x - self.bx0) * self.inv_bucket;
        let v = (y - self.by0) * self.inv_bucket;
        // NaN compares false: no rocks
        if !(u >= 0.0 && v >= 0.0) {
            return &[];
        }
        let (i, j) = (u as usize, v as usize);
        if i >= self.nbx || j >= self.nby {
            return &[];
        }
        let b = j * self.nbx + i;
        &self.entries[self.start[b] as usize..self.start[b + 1] as usize]
    }

    /// Whether a rock may stand anywhere on the rectangle `[x0, x1] × [y0, y1]`
    /// (`false`: [`RockField::rock_height`] is 0 at every point of it, and
    /// the gradient too). Every bucket a point of the rectangle can read
    /// is searched for a disc that comes within `R·(1 + 10⁻⁶)` of the
    /// rectangle (a margin over the rounding of the points' own test);
    /// `true` for a rectangle not finite or empty.
    pub fn may_touch(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> bool {
        if self.rocks.is_empty() {
            return false;
        }
        if !(x0 <= x1
            && y0 <= y1
            && x0.is_finite()
            && y0.is_finite()
            && x1.is_finite()
            && y1.is_finite())
        {
            return true;
        }
        // the buckets of the rectangle's corners, clamped to the grid (a
        // point off the grid reads no bucket): the floors of the points'
        // bucket coordinates lie between the corners'
        let index = |v: f64, v0: f64, n: usize| {
            let u = (v - v0) * self.inv_bucket;
            if u > 0.0 { (u as usize).min(n - 1) } else { 0 }
        };
        let (i0, i1) = (index(x0, self.bx0, self.nbx), index(x1, self.bx0, self.nbx));
        let (j0, j1) = (index(y0, self.by0, self.nby), index(y1, self.by0, self.nby));
        for j in j0..=j1 {
            for i in i0..=i1 {
                let b = j * self.nbx + i;
                for e in &self.entries[self.start[b] as usize..self.start[b + 1] as usize] {
                    // squared distance from the centre to the rectangle
                    let dx = (x0 - e.x).max(e.x - x1).max(0.0);
                    let dy = (y0 - e.y).max(e.y - y1).max(0.0);
                    if (dx * dx + dy * dy) * e.inv_r2 < 1.0 + 1e-6 {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Height of the tallest rock at `(x, y)` above the ground (0 off rocks), m.
    #[inline]
    pub fn rock_height(&self, x: f64, y: f64) -> f64 {
        let mut best = 0.0;
        for e in self.bucket(x, y) {
            let (dx, dy) = (x - e.x, y - e.y);
            let s = 1.0 - (dx * dx + dy * dy) * e.inv_r2;
            if s > 0.0 {
                let z = e.h * s * s;
                if z > best {
                    best = z;
                }
            }
        }
        best
    }

    /// Height of the tallest rock at `(x, y)` and its gradient.
    #[inline]
    pub fn rock_height_gradient(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let mut best = (0.0, 0.0, 0.0);
        for e in self.bucket(x, y) {
            let (dx, dy) = (x - e.x, y - e.y);
            let s = 1.0 - (dx * dx + dy * dy) * e.inv_r2;
            if s > 0.0 {
                let z = e.h * s * s;
                if z > best.0 {
                    let c = -4.0 * e.h * s * e.inv_r2;
                    best = (z, c * dx, c * dy);
                }
            }
        }
        best
    }
}

impl Terrain for RockField {
    fn height(&self, x: f64, y: f64) -> f64 {
        self.rock_height(x, y)
    }

    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        let (_, gx, gy) = self.rock_height_gradient(x, y);
        (gx, gy)
    }
}

/// A base terrain with a rock field on it: `g(x, y) = base(x, y) + rock(x, y)`,
/// the tallest rock at the point standing on the local ground (the rock
/// follows the base's slope).
#[derive(Debug)]
pub struct WithRocks {
    base: Box<dyn Terrain>,
    rocks: RockField,
}

impl WithRocks {
    /// `rocks` on `base`.
    pub fn new(base: Box<dyn Terrain>, rocks: RockField) -> Self {
        Self { base, rocks }
    }

    /// The ground under the rocks.
    pub fn base(&self) -> &dyn Terrain {
        self.base.as_ref()
    }

    /// The rocks.
    pub fn rocks(&self) -> &RockField {
        &self.rocks
    }
}

impl Terrain for WithRocks {
    fn height(&self, x: f64, y: f64) -> f64 {
        self.base.height(x, y) + self.rocks.rock_height(x, y)
    }

    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        let (gx, gy) = self.base.gradient(x, y);
        let (_, rx, ry) = self.rocks.rock_height_gradient(x, y);
        (gx + rx, gy + ry)
    }

    fn flat_height(&self) -> Option<f64> {
        if self.rocks.rocks.is_empty() {
            self.base.flat_height()
        } else {
            None
        }
    }

    fn varies_across_wheel(&self) -> bool {
        !self.rocks.rocks.is_empty() || self.base.varies_across_wheel()
    }

    /// The base's bounds where no rock stands on the rectangle (there the
    /// ground is the base plus 0, [`RockField::may_touch`]); none where one
    /// may (the rocks' domes are left to the full search).
    fn bounds_in(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<GroundBounds> {
        if self.rocks.may_touch(x0, y0, x1, y1) {
            None
        } else {
            self.base.bounds_in(x0, y0, x1, y1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn splitmix64_gives_the_reference_outputs() {
        // Seed 0: the first outputs of the reference implementation
        // (Vigna's splitmix64.c, as used to seed xoshiro generators).
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn uniforms_stay_in_their_intervals_and_poisson_has_its_mean() {
        let mut r = SplitMix64(9);
        let (mut lo, mut hi) = (1.0f64, 0.0f64);
        for _ in 0..100_000 {
            let u = r.uniform();
            let v = r.uniform_open0();
            assert!((0.0..1.0).contains(&u) && v > 0.0 && v <= 1.0);
            lo = lo.min(u);
            hi = hi.max(u);
        }
        assert!(lo < 1e-3 && hi > 1.0 - 1e-3);
        // mean of 400 Poisson(50) draws: 50 ± 4·sqrt(50/400)
        let m = (0..400).map(|_| r.poisson(50.0) as f64).sum::<f64>() / 400.0;
        assert!((m - 50.0).abs() < 4.0 * (50.0f64 / 400.0).sqrt(), "{m}");
    }
}
