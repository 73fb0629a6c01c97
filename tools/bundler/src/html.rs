//! `documentation/index.html`: a self-contained page generated from the
//! parsed model description.

use std::fmt::Write as _;

use fmu_runner::model_description::{ModelDescription, ScalarVariable, SimpleTypeKind};

/// Escapes text for HTML element content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn opt(v: Option<&str>) -> String {
    v.map(escape).unwrap_or_default()
}

fn num(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_else(|| "—".to_owned())
}

/// min/max of a variable, falling back to its declared type.
fn bounds<'a>(
    md: &'a ModelDescription,
    v: &'a ScalarVariable,
) -> (Option<&'a str>, Option<&'a str>) {
    let (tmin, tmax) = match md.declared_type(v).map(|t| &t.kind) {
        Some(SimpleTypeKind::Real { min, max, .. } | SimpleTypeKind::Integer { min, max, .. }) => {
            (min.as_deref(), max.as_deref())
        }
        _ => (None, None),
    };
    (v.min.as_deref().or(tmin), v.max.as_deref().or(tmax))
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:80em}\
table{border-collapse:collapse;margin:1em 0}\
th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:left;vertical-align:top}\
th{background:#eee}code{font-family:monospace}";

/// The whole page.
pub fn documentation_page(md: &ModelDescription) -> String {
    let mut h = String::new();
    let title = escape(&md.model_name);
    // Writing into a String cannot fail; the results are ignored deliberately.
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>"
    );
    if let Some(d) = &md.description {
        let _ = writeln!(h, "<p>{}</p>", escape(d));
    }
    let _ = writeln!(h, "<h2>Model</h2>\n<table>");
    let mut row = |k: &str, v: String| {
        let _ = writeln!(h, "<tr><th>{}</th><td>{v}</td></tr>", escape(k));
    };
    row("FMI version", escape(&md.fmi_version));
    row("GUID", format!("<code>{}</code>", escape(&md.guid)));
    if let Some(cs) = &md.co_simulation {
        row(
            "Co-Simulation model identifier",
            format!("<code>{}</code>", escape(&cs.model_identifier)),
        );
        let flags = [
            (
                "canHandleVariableCommunicationStepSize",
                cs.can_handle_variable_communication_step_size,
            ),
            ("canInterpolateInputs", cs.can_interpolate_inputs),
            ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
            ("canSerializeFMUstate", cs.can_serialize_fmu_state),
            (
                "canNotUseMemoryManagementFunctions",
                cs.can_not_use_memory_management_functions,
            ),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                cs.can_be_instantiated_only_once_per_process,
            ),
            (
                "providesDirectionalDerivative",
                cs.provides_directional_derivative,
            ),
        ];
        let list: Vec<String> = flags.iter().map(|(n, b)| format!("{n}={b}")).collect();
        row("Capabilities", escape(&list.join(", ")));
    }
    for (k, v) in [
        ("Version", &md.version),
        ("Author", &md.author),
        ("Copyright", &md.copyright),
        ("License", &md.license),
        ("Generation tool", &md.generation_tool),
        ("Generated", &md.generation_date_and_time),
    ] {
        if let Some(v) = v {
            row(k, escape(v));
        }
    }
    let _ = writeln!(h, "</table>");

    let _ = writeln!(h, "<h2>Default experiment</h2>");
    match &md.default_experiment {
        Some(de) => {
            let _ = writeln!(
                h,
                "<table>\n<tr><th>Start time [s]</th><th>Stop time [s]</th><th>Tolerance</th><th>Step size [s]</th></tr>\n<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n</table>",
                num(de.start_time),
                num(de.stop_time),
                num(de.tolerance),
                num(de.step_size)
            );
        }
        None => {
            let _ = writeln!(h, "<p>None given.</p>");
        }
    }

    let _ = writeln!(h, "<h2>Variables ({})</h2>", md.model_variables.len());
    let _ = writeln!(
        h,
        "<table>\n<tr><th>Name</th><th>Causality</th><th>Variability</th><th>Type</th><th>Unit</th><th>Start</th><th>Min</th><th>Max</th><th>Enumeration items</th><th>Description</th></tr>"
    );
    for v in &md.model_variables {
        let ty = match &v.declared_type {
            Some(t) => format!("{} ({})", v.var_type.as_str(), t),
            None => v.var_type.as_str().to_owned(),
        };
        let (min, max) = bounds(md, v);
        let items: Vec<String> = md
            .enumeration_items(v)
            .iter()
            .map(|i| format!("{} = {}", i.value, i.name))
            .collect();
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.causality.as_str(),
            v.variability.as_str(),
            escape(&ty),
            opt(md.unit_of(v)),
            opt(v.start.as_deref()),
            opt(min),
            opt(max),
            escape(&items.join(", ")),
            opt(v.description.as_deref()),
        );
    }
    let _ = writeln!(h, "</table>");

    if !md.unit_definitions.is_empty() {
        let _ = writeln!(
            h,
            "<h2>Units</h2>\n<table>\n<tr><th>Unit</th><th>SI base</th></tr>"
        );
        for u in &md.unit_definitions {
            let base = u.base_unit.as_ref().map(|b| {
                let parts: Vec<String> = [
                    ("kg", b.kg),
                    ("m", b.m),
                    ("s", b.s),
                    ("A", b.a),
                    ("K", b.k),
                    ("mol", b.mol),
                    ("cd", b.cd),
                    ("rad", b.rad),
                ]
                .iter()
                .filter(|(_, e)| *e != 0)
                .map(|(n, e)| {
                    if *e == 1 {
                        (*n).to_owned()
                    } else {
                        format!("{n}^{e}")
                    }
                })
                .collect();
                let mut s = if parts.is_empty() {
                    "1".to_owned()
                } else {
                    parts.join("·")
                };
                if b.factor != 1.0 {
                    s = format!("{} {s}", b.factor);
                }
                if b.offset != 0.0 {
                    s = format!("{s} + {}", b.offset);
                }
                s
            });
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td></tr>",
                escape(&u.name),
                opt(base.as_deref())
            );
        }
        let _ = writeln!(h, "</table>");
    }
    if !md.log_categories.is_empty() {
        let _ = writeln!(h, "<h2>Log categories</h2>\n<ul>");
        for c in &md.log_categories {
            let _ = writeln!(
                h,
                "<li><code>{}</code>{}</li>",
                escape(&c.name),
                c.description
                    .as_deref()
                    .map(|d| format!(": {}", escape(d)))
                    .unwrap_or_default()
            );
        }
        let _ = writeln!(h, "</ul>");
    }
    let _ = writeln!(h, "</body>\n</html>");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_characters() {
        assert_eq!(
            escape("a<b>&\"c\"'d'"),
            "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;"
        );
        assert_eq!(escape("plain ünïcode"), "plain ünïcode");
    }

    #[test]
    fn page_lists_every_variable_with_escaped_text() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="Rig &lt;1&gt;" guid="{g}" description="A &amp; B">
<CoSimulation modelIdentifier="rig"/>
<UnitDefinitions><Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit></UnitDefinitions>
<TypeDefinitions><SimpleType name="Soil"><Enumeration><Item name="sand" value="1"/><Item name="clay" value="2"/></Enumeration></SimpleType>
<SimpleType name="Speed"><Real unit="m/s" min="0" max="5"/></SimpleType></TypeDefinitions>
<LogCategories><Category name="logAll" description="all &lt;messages&gt;"/></LogCategories>
<DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
<ModelVariables>
<ScalarVariable name="v" valueReference="0" causality="input" description="speed &lt;x&gt;"><Real declaredType="Speed" start="1"/></ScalarVariable>
<ScalarVariable name="soil" valueReference="1" causality="parameter" variability="fixed"><Enumeration declaredType="Soil" start="2"/></ScalarVariable>
</ModelVariables><ModelStructure/></fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        let page = documentation_page(&md);
        assert!(page.starts_with("<!DOCTYPE html>"));
        assert!(page.contains("<title>Rig &lt;1&gt;</title>"));
        assert!(page.contains("<p>A &amp; B</p>"));
        assert!(page.contains("<code>{g}</code>"));
        assert!(
            page.contains("<td>10</td><td>—</td><td>0.001</td>"),
            "{page}"
        );
        assert!(page.contains(
            "<tr><td><code>v</code></td><td>input</td><td>continuous</td><td>Real (Speed)</td><td>m/s</td><td>1</td><td>0</td><td>5</td><td></td><td>speed &lt;x&gt;</td></tr>"
        ), "{page}");
        assert!(page.contains("<td>1 = sand, 2 = clay</td>"), "{page}");
        assert!(page.contains("all &lt;messages&gt;"));
        assert!(page.contains("<td>m·s^-1</td>"), "{page}");
        assert!(page.trim_end().ends_with("</html>"));
        // Every opened row is closed.
        assert_eq!(page.matches("<tr>").count(), page.matches("</tr>").count());
        assert!(!page.contains("<x>") && !page.contains("<messages>"));
    }
}
