//! Helping with names: "did you mean" suggestions for misspelled variable
//! names, and the `N = name` items of Integer switches.

use crate::model_description::{ModelDescription, ScalarVariable, VariableType};

/// Edit distance with adjacent transpositions (optimal string alignment):
/// insertions, deletions, substitutions and swaps of two neighbours count 1.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // d[i][j]: distance between a[..i] and b[..j].
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[a.len()][b.len()]
}

/// Up to `max` of `candidates` closest to `name`: those within an edit
/// distance of a third of the name's length (at least 1), closest first; when
/// none is that close, the names whose last dotted component is `name` or
/// that contain it (e.g. `cohesion` → `soil.cohesion`).
pub fn closest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    max: usize,
) -> Vec<String> {
    let candidates: Vec<&str> = candidates.into_iter().collect();
    let limit = (name.chars().count() / 3).max(1);
    let mut scored: Vec<(usize, &str)> = candidates
        .iter()
        .map(|c| (edit_distance(name, c), *c))
        .filter(|&(d, _)| d <= limit)
        .collect();
    if scored.is_empty() && !name.is_empty() {
        scored = candidates
            .iter()
            .filter(|c| c.rsplit('.').next() == Some(name) || c.contains(name))
            .map(|c| (c.len() - name.len(), *c))
            .collect();
    }
    scored.sort();
    scored.dedup();
    scored
        .into_iter()
        .take(max)
        .map(|(_, c)| c.to_owned())
        .collect()
}

/// Up to three variable names of the model closest to `name`.
pub fn similar_variables(md: &ModelDescription, name: &str) -> Vec<String> {
    closest(name, md.model_variables.iter().map(|v| v.name.as_str()), 3)
}

/// " (did you mean 'a', 'b' or 'c'?)", or "" without suggestions.
pub fn did_you_mean(suggestions: &[String]) -> String {
    let quoted: Vec<String> = suggestions.iter().map(|s| format!("'{s}'")).collect();
    match quoted.as_slice() {
        [] => String::new(),
        [one] => format!("; did you mean {one}?"),
        [init @ .., last] => format!("; did you mean {} or {last}?", init.join(", ")),
    }
}

/// The items `N = name` (or `N: name`) an Integer switch lists in its
/// description or in its declared type's description, in order of appearance.
/// A name starts with a letter and continues with letters, digits, `_`, `-`
/// or `.`. Empty for non-Integer variables or descriptions without items.
pub fn integer_items(md: &ModelDescription, var: &ScalarVariable) -> Vec<(i32, String)> {
    if var.var_type != VariableType::Integer {
        return Vec::new();
    }
    let mut items = Vec::new();
    let texts = [
        var.description.as_deref(),
        md.declared_type(var).and_then(|t| t.description.as_deref()),
    ];
    for text in texts.into_iter().flatten() {
        for item in parse_items(text) {
            if !items
                .iter()
                .any(|(v, n): &(i32, String)| *v == item.0 || *n == item.1)
            {
                items.push(item);
            }
        }
    }
    items
}

/// Parses `N = name` / `N: name` pairs out of free text.
pub fn parse_items(text: &str) -> Vec<(i32, String)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        // A number that does not continue a word or another number.
        let starts = (chars[i].is_ascii_digit()
            || (chars[i] == '-' && chars.get(i + 1).is_some_and(char::is_ascii_digit)))
            && (i == 0
                || !(chars[i - 1].is_alphanumeric() || matches!(chars[i - 1], '_' | '.' | '-')));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        while j < chars.len() && chars[j].is_ascii_digit() {
            j += 1;
        }
        let number: String = chars[i..j].iter().collect();
        let mut k = j;
        while k < chars.len() && chars[k] == ' ' {
            k += 1;
        }
        if k < chars.len() && matches!(chars[k], '=' | ':') {
            k += 1;
            while k < chars.len() && chars[k] == ' ' {
                k += 1;
            }
            let name_start = k;
            if k < chars.len() && chars[k].is_alphabetic() {
                while k < chars.len()
                    && (chars[k].is_alphanumeric() || matches!(chars[k], '_' | '-' | '.'))
                {
                    k += 1;
                }
                let name: String = chars[name_start..k].iter().collect();
                let name = name.trim_end_matches(['.', '-']).to_owned();
                if let Ok(v) = number.parse::<i32>() {
                    out.push((v, name));
                }
                i = k;
                continue;
            }
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("soil.name", "soil.name"), 0);
        assert_eq!(edit_distance("cmd.slp", "cmd.slip"), 1);
        assert_eq!(edit_distance("stpes", "steps"), 1, "a swap counts once");
        assert_eq!(edit_distance("ca", "abc"), 3);
    }

    #[test]
    fn closest_names_first_and_at_most_max() {
        let names = [
            "cmd.slip",
            "cmd.speed",
            "soil.cohesion",
            "soil.name",
            "contact.model",
        ];
        assert_eq!(closest("cmd.slp", names, 3), ["cmd.slip"]);
        assert_eq!(closest("soil.nmae", names, 3), ["soil.name"]);
        assert_eq!(closest("cohesion", names, 3), ["soil.cohesion"]);
        assert!(closest("zzzzzzzzzz", names, 3).is_empty());
        assert_eq!(closest("cmd.sp", names, 1).len(), 1);
    }

    #[test]
    fn did_you_mean_wording() {
        assert_eq!(did_you_mean(&[]), "");
        assert_eq!(did_you_mean(&["a".into()]), "; did you mean 'a'?");
        assert_eq!(
            did_you_mean(&["a".into(), "b".into(), "c".into()]),
            "; did you mean 'a', 'b' or 'c'?"
        );
    }

    #[test]
    fn items_of_an_integer_switch_in_the_fmi2_layers_form() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables>
    <ScalarVariable name="contact.model" valueReference="0" causality="parameter" variability="fixed" initial="exact"
      description="Contact law of every wheel: coulomb, pacejka or plugin; contact.* configures them. Items (ContactModel): 1 = coulomb, 2 = pacejka, 5 = plugin">
      <Integer start="1" min="1" max="5"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="not a switch: 1 = one"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        let items = integer_items(&md, md.variable("contact.model").unwrap());
        assert_eq!(
            items,
            [
                (1, "coulomb".into()),
                (2, "pacejka".into()),
                (5, "plugin".into())
            ]
        );
        assert!(integer_items(&md, md.variable("k").unwrap()).is_empty());
        let var = md.variable("contact.model").unwrap();
        assert_eq!(
            crate::value::parse_value(&md, var, "pacejka").unwrap(),
            crate::value::Value::Integer(2)
        );
        let err = crate::value::parse_value(&md, var, "pacjeka")
            .unwrap_err()
            .to_string();
        assert!(err.contains("did you mean 'pacejka'?"), "{err}");
    }

    #[test]
    fn items_from_descriptions() {
        assert_eq!(
            parse_items(
                "contact model: 1 = coulomb, 2 = pacejka (magic formula), 3=yoshida, 4: bekker_wong."
            ),
            [
                (1, "coulomb".into()),
                (2, "pacejka".into()),
                (3, "yoshida".into()),
                (4, "bekker_wong".into())
            ]
        );
        assert_eq!(
            parse_items("-1 = left, 0 = both"),
            [(-1, "left".into()), (0, "both".into())]
        );
        assert!(parse_items("x2 = y, 1.5 = z, 3 = 4, no items").is_empty());
    }
}
