//! Shared test helpers: a small regularised-Coulomb contact model (test-only,
//! so the rover crate stays independent of the contact crates) and loaders.
#![allow(dead_code)]

use contact::{ContactError, ContactInput, ContactModel, ContactOutput, NormalCompliance};
use rover::{Rover, RoverParams};
use terrain::{MapOptions, Profile, Terrain, read_height_map};

/// Regularised Coulomb friction on a linear spring–damper normal law
/// (seed 004 eq. 3): `F_t = −μ F_n v_s / √(|v_s|² + v_reg²)`, with the slip
/// velocity of the contact point `v_s = (v_x − rω, v_y)`; the resistance torque
/// is the moment `r F_x` of the traction about the axle.
#[derive(Debug, Clone)]
pub struct TestCoulomb {
    pub compliance: NormalCompliance,
    pub mu: f64,
    pub v_reg: f64,
}

impl TestCoulomb {
    pub fn from_params(p: &RoverParams) -> TestCoulomb {
        TestCoulomb {
            compliance: NormalCompliance {
                stiffness: p.contact.stiffness,
                damping: p.contact.damping,
            },
            mu: p.contact.friction,
            v_reg: 0.01,
        }
    }
}

impl ContactModel for TestCoulomb {
    fn name(&self) -> &str {
        "test-coulomb"
    }
    fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError> {
        input.validate()?;
        let fn_ = self.compliance.normal_force(input.support);
        let sx = input.v_x - input.radius * input.omega;
        let sy = input.v_y;
        let k = self.mu * fn_ / (sx * sx + sy * sy + self.v_reg * self.v_reg).sqrt();
        let fx = -k * sx;
        let fy = -k * sy;
        ContactOutput::on_rigid_ground(fn_, fx, fy, input.radius).check_finite("test-coulomb")
    }
}

pub fn params(name: &str) -> RoverParams {
    let text = match name {
        "tohoku" => include_str!("../../../../models/rover/tohoku.toml"),
        "ed4060" => include_str!("../../../../models/rover/ed4060.toml"),
        "mer" => include_str!("../../../../models/rover/mer.toml"),
        "mtv" => include_str!("../../../../models/rover/mtv.toml"),
        _ => panic!("unknown parameter set {name}"),
    };
    RoverParams::from_toml_str(text).expect("parameter file is valid")
}

pub fn rover(p: RoverParams, terrain: Profile) -> Rover {
    let c = TestCoulomb::from_params(&p);
    Rover::new(p, Box::new(c), Box::new(terrain)).expect("valid rover")
}

/// The shipped 20 m × 5 m map at 2 cm (`models/terrain/traverse_20x5.png`),
/// placed as in the README's issue-12 runner benchmark
/// (`tools/bench/runner_cases_ab.sh`; the placement is
/// `tools/terrain/make_maps.py`'s): shared by the map tests and the
/// `map_rtf` / `rut_control` examples (`#[path]` module).
pub fn traverse_map() -> Box<dyn Terrain> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/terrain/traverse_20x5.png"
    );
    let options = MapOptions {
        cell: 0.02,
        z_scale: 1e-5,
        z_offset: -0.3,
        x0: -2.0,
        y0: -2.5,
    };
    Box::new(read_height_map(std::path::Path::new(path), &options).unwrap())
}

/// The rover of `p` on Bekker/Wong–Reece over LLL dry sand in one of the
/// README's issue-12 runner cases: `flat` (a level profile), `map`
/// ([`traverse_map`]) or `ruts` (the map with 2 cm rut cells); shared by
/// the `map_rtf` and `rut_control` examples.
pub fn dry_sand_case(case: &str, p: RoverParams) -> Rover {
    let law = contact_bekker::BekkerWong::new(contact_bekker::BekkerWongParams::with_soil(
        soil::by_key("dry_sand").unwrap().soil,
    ))
    .unwrap();
    let ground: Box<dyn Terrain> = if case == "flat" {
        Box::new(Profile::flat(0.0).unwrap())
    } else {
        traverse_map()
    };
    let r = Rover::new(p, Box::new(law), ground).unwrap();
    if case == "ruts" {
        r.with_ruts(0.02).unwrap()
    } else {
        r
    }
}
