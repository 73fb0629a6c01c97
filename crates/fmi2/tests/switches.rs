//! Switches (Enumeration items in the Rust table) are Integer variables in
//! modelDescription.xml, so that every co-simulation master can set them
//! (libcosim and ecos refuse Enumeration variables); the items stay
//! discoverable in the description and an unreferenced SimpleType.

mod common;

use common::*;
use fmi2::{Causality, EnumItem, EnumType, Model, ModelDescription, ModelInfo, Variable};

#[test]
fn a_switch_is_an_integer_whose_range_spans_its_items() {
    let xml = Oscillator::description().xml();
    let line = xml
        .lines()
        .skip_while(|l| !l.contains(r#"name="integrator""#))
        .take(3)
        .collect::<String>();
    assert!(
        line.contains(r#"<Integer min="1" max="2" start="2"/>"#),
        "{line}"
    );
    assert!(!line.contains("<Enumeration"), "{line}");
    assert!(
        line.contains("Items (Integrator): 1 = explicit, 2 = semi_implicit"),
        "{line}"
    );
    // the item names are still declared, for tools that read them
    assert!(xml.contains(r#"<SimpleType name="Integrator""#), "{xml}");
    assert!(
        xml.contains(r#"<Item name="semi_implicit" value="2""#),
        "{xml}"
    );
    assert!(!xml.contains("declaredType"), "{xml}");
}

fn with_items(values: &[i32]) -> Result<ModelDescription, String> {
    ModelDescription::new(
        ModelInfo {
            model_name: "T",
            model_identifier: "t",
            description: "switch test",
            version: "1",
            author: "tests",
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
        },
        vec![EnumType {
            name: "Mode",
            description: "a mode",
            items: values
                .iter()
                .map(|v| EnumItem {
                    name: "m",
                    value: *v,
                    description: "a mode",
                })
                .collect(),
        }],
        vec![
            Variable::enumeration(0, "mode", Causality::Parameter, "Mode", values[0])
                .describe("the mode"),
        ],
    )
}

#[test]
fn items_with_a_gap_are_refused_so_the_declared_range_is_the_enforced_one() {
    assert!(with_items(&[0, 1, 2]).is_ok());
    let err = with_items(&[1, 3]).unwrap_err();
    assert!(err.contains("non-contiguous"), "{err}");
}
