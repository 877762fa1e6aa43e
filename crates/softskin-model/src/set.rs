//! `--set key=value`: one field of a model file changed by its path, e.g.
//! `features.strain_stiffening=true`, `body.yeoh=[36e3, 18e3, 0]`,
//! `paths[2].interface_stiffness=300` (0-based) or
//! `paths[*].interface_stiffness=300` (every path); on a chain, the same
//! under its segments' inline models (`segments[1].model.body.mass=0.03`,
//! `segments[*].model.features.gravity=true`) or the chain's own tables
//! (`payload.mass=0.05`, `segments[0].top_cap_mass=0.02`).

use crate::chain::{ChainFile, ChainModel};
use crate::error::ModelError;
use crate::file::ModelFile;
use toml::Value;

/// The assignment `key=value` split, the value parsed as TOML (a bare
/// word is a string).
fn parse_assignment(assignment: &str) -> Result<(&str, Value), ModelError> {
    let (key, value) = assignment.split_once('=').ok_or_else(|| {
        ModelError::invalid("--set", format!("expected key=value, got {assignment:?}"))
    })?;
    let (key, value) = (key.trim(), value.trim());
    let parsed: Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").unwrap_or(Value::String(value.into())),
        Err(_) => Value::String(value.into()),
    };
    Ok((key, parsed))
}

/// `file` (any serialisable model or chain file) as TOML text with the
/// field at the dotted `key` set to `value`.
fn text_with_value<T: serde::Serialize>(
    file: &T,
    key: &str,
    value: Value,
) -> Result<String, ModelError> {
    let mut root = Value::try_from(file).map_err(|e| ModelError::Serialize {
        format: "TOML",
        message: e.to_string(),
    })?;
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(ModelError::invalid(key, "empty part in the key"));
    }
    set_at(&mut root, &parts, &value, key)?;
    toml::to_string(&root).map_err(|e| ModelError::Serialize {
        format: "TOML",
        message: e.to_string(),
    })
}

/// A parse error of the changed text as an error of `key`.
fn of_key(key: &str) -> impl Fn(ModelError) -> ModelError + '_ {
    move |e| match e {
        ModelError::Parse { message, .. } => ModelError::invalid(key, message),
        other => other,
    }
}

impl ChainModel {
    /// The chain with one assignment `key=value` applied (as
    /// [`ModelFile::with_set`], on the chain file with every segment's
    /// model inline, [`ChainModel::inlined`]), then built and checked
    /// whole.
    pub fn with_set(&self, assignment: &str) -> Result<ChainModel, ModelError> {
        let (key, value) = parse_assignment(assignment)?;
        let text = text_with_value(&self.inlined(), key, value)?;
        let mut c = ChainFile::from_toml_str(&text).map_err(of_key(key))?;
        c.from_chain_file = self.from_chain_file;
        Ok(c)
    }
}

impl ModelFile {
    /// The model with one assignment `key=value` applied (the value in TOML
    /// syntax: `true`, `1.5e3`, `[1, 2, 3]`, `"name"`; a bare word is taken
    /// as a string), then checked whole. Errors name the key: an unknown
    /// key, a path index out of range, a value of the wrong type or out of
    /// range.
    pub fn with_set(&self, assignment: &str) -> Result<ModelFile, ModelError> {
        let (key, value) = parse_assignment(assignment)?;
        self.with_value(key, value)
    }

    /// The model with the field at `key` (dotted, `name[i]` or `name[*]`
    /// for arrays) set to `value`, checked whole.
    pub fn with_value(&self, key: &str, value: Value) -> Result<ModelFile, ModelError> {
        let text = text_with_value(self, key, value)?;
        ModelFile::from_toml_str(&text).map_err(of_key(key))
    }
}

fn set_at(node: &mut Value, parts: &[&str], value: &Value, key: &str) -> Result<(), ModelError> {
    let Some((head, rest)) = parts.split_first() else {
        *node = value.clone();
        return Ok(());
    };
    let (name, index) = match head.split_once('[') {
        Some((n, i)) => {
            let i = i
                .strip_suffix(']')
                .ok_or_else(|| ModelError::invalid(key, format!("unclosed index in {head:?}")))?;
            (n, Some(i))
        }
        None => (*head, None),
    };
    let table = node.as_table_mut().ok_or_else(|| {
        ModelError::invalid(key, format!("{name:?} is inside a value, not a table"))
    })?;
    if index.is_none() && rest.is_empty() {
        table.insert(name.to_string(), value.clone());
        return Ok(());
    }
    let child = table
        .get_mut(name)
        .ok_or_else(|| ModelError::invalid(key, format!("no table {name:?} in the model file")))?;
    match index {
        None => set_at(child, rest, value, key),
        Some(i) => {
            let arr = child
                .as_array_mut()
                .ok_or_else(|| ModelError::invalid(key, format!("{name:?} is not an array")))?;
            if i == "*" {
                for item in arr.iter_mut() {
                    set_at(item, rest, value, key)?;
                }
                Ok(())
            } else {
                let k: usize = i
                    .parse()
                    .map_err(|_| ModelError::invalid(key, format!("bad index {i:?}")))?;
                let n = arr.len();
                let item = arr.get_mut(k).ok_or_else(|| {
                    ModelError::invalid(key, format!("index {k} out of range ({n} entries)"))
                })?;
                set_at(item, rest, value, key)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::preset;

    #[test]
    fn sets_features_arrays_and_every_path() {
        let m = preset("parallel-dragonskin10").unwrap();
        let s = m.with_set("features.strain_stiffening=true").unwrap();
        assert!(s.features.strain_stiffening);
        let s = s.with_set("body.yeoh = [36e3, 18e3, 0.0]").unwrap();
        assert_eq!(s.body.yeoh, Some([36e3, 18e3, 0.0]));
        let s = s.with_set("paths[2].interface_stiffness=300").unwrap();
        assert_eq!(s.paths[2].interface_stiffness, Some(300.0));
        assert_eq!(
            s.paths[1].interface_stiffness,
            m.paths[1].interface_stiffness
        );
        let s = s.with_set("paths[*].interface_stiffness=250.0").unwrap();
        assert!(s.paths.iter().all(|p| p.interface_stiffness == Some(250.0)));
        let s = s.with_set("body.torsional_stiffness=0.002").unwrap();
        assert_eq!(s.body.torsional_stiffness, Some(0.002));
        let s = s.with_set("body.material=dragonskin30").unwrap();
        assert_eq!(s.body.material.as_deref(), Some("dragonskin30"));
    }

    #[test]
    fn bad_assignments_name_the_key() {
        let m = preset("parallel-dragonskin10").unwrap();
        for (a, key) in [
            ("features.nonsense=true", "features.nonsense"),
            ("body.mass=-1", "body.mass"),
            (
                "paths[9].interface_stiffness=1",
                "paths[9].interface_stiffness",
            ),
            ("features.gravity=3", "features.gravity"),
            ("nothing", "--set"),
            ("body..mass=1", "body..mass"),
        ] {
            let e = m.with_set(a).unwrap_err().to_string();
            assert!(e.contains(key), "{a}: {e}");
        }
    }
}
