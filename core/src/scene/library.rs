//! Objects known to the server by id (`/evaluate`'s `{"object_id": ...}`): one JSON model file
//! per object in a directory (`models/objects/*.json`), loaded once at startup.
//!
//! The model file format, `graspd-object/1`:
//!
//! ```json
//! {"format": "graspd-object/1",
//!  "id": "test_box",
//!  "name": "6 x 4 x 10 cm box",
//!  "shape": {"kind": "box", "half_extents": [0.03, 0.02, 0.05]},
//!  "metadata": {"source": "hand-written test model"}}
//! ```
//!
//! - `id`: 1 to 64 characters of `a-z`, `0-9`, `_`, `-`, equal to the file name without `.json`
//!   (so ids are unique by construction and a model is found by its file name).
//! - `shape`: exactly the `shape` of a scene file object (`graspd-scene/1`, see
//!   [`crate::scene::json`]): `box {half_extents}`, `cylinder {radius, half_height}`,
//!   `sphere {radius}`, `capsule {radius, half_height}` (axes along local y), or
//!   `mesh {vertices: [[x, y, z], ...], faces: [[i, j, k], ...]}`, closed with outward
//!   (counter-clockwise from outside) faces; meters, in the object's own frame.
//! - `metadata` (optional): any JSON, kept verbatim for the callers that need more than the
//!   geometry (e.g. a functional object's task frame: rotation axis, force direction, lever arm).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::scene::json::{ShapeDto, parse_shape};
use crate::scene::shape::ObjectShape;

/// The value of a model file's `format` field.
pub const OBJECT_FORMAT: &str = "graspd-object/1";

/// Largest model file read (bytes): a mesh at the core's mesh limits (200 000 vertices, 400 000
/// faces) is about 30 MB of JSON.
pub const MAX_MODEL_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Longest object id.
const MAX_ID_LEN: usize = 64;

#[derive(Debug, Clone)]
pub struct LibraryObject {
    pub id: String,
    pub name: String,
    /// In the object's own frame; a request's pose places it.
    pub shape: ObjectShape,
    pub metadata: serde_json::Value,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    format: String,
    id: String,
    name: String,
    shape: ShapeDto,
    #[serde(default)]
    metadata: serde_json::Value,
}

/// The objects a server knows, by id.
#[derive(Debug, Clone, Default)]
pub struct ObjectLibrary {
    objects: BTreeMap<String, LibraryObject>,
}

impl ObjectLibrary {
    /// Loads every `*.json` file of `dir` (not recursive). Any malformed file is an error naming
    /// it: a server should not start with half its objects.
    pub fn load_dir(dir: &Path) -> Result<Self> {
        let entries = std::fs::read_dir(dir).map_err(|e| {
            Error::invalid("objects dir", format!("cannot read {}: {e}", dir.display()))
        })?;
        let mut paths = Vec::new();
        for entry in entries {
            let path = entry
                .map_err(|e| Error::invalid("objects dir", format!("{}: {e}", dir.display())))?
                .path();
            if path.extension().is_some_and(|e| e == "json") && path.is_file() {
                paths.push(path);
            }
        }
        paths.sort();
        let mut library = Self::default();
        for path in paths {
            let object = load_file(&path)?;
            library.insert(object)?;
        }
        Ok(library)
    }

    /// Adds an object; an id already present is an error.
    pub fn insert(&mut self, object: LibraryObject) -> Result<()> {
        check_id(&object.id)?;
        if self.objects.contains_key(&object.id) {
            return Err(Error::invalid(
                "object library",
                format!("object id `{}` is defined twice", object.id),
            ));
        }
        self.objects.insert(object.id.clone(), object);
        Ok(())
    }

    /// The object `id`, or [`Error::NotFound`].
    pub fn get(&self, id: &str) -> Result<&LibraryObject> {
        self.objects.get(id).ok_or_else(|| Error::NotFound {
            what: "object",
            id: id.to_owned(),
        })
    }

    /// Ids in sorted order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.objects.keys().map(String::as_str)
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }
}

/// Parses one model file's text.
pub fn parse_model(text: &str) -> Result<LibraryObject> {
    let file: ModelFile =
        serde_json::from_str(text).map_err(|e| Error::parse("object model", e.to_string()))?;
    let ModelFile {
        format,
        id,
        name,
        shape,
        metadata,
    } = file;
    if format != OBJECT_FORMAT {
        return Err(Error::parse(
            "object model",
            format!("format is `{format}`, expected `{OBJECT_FORMAT}`"),
        ));
    }
    check_id(&id)?;
    Ok(LibraryObject {
        id,
        name,
        shape: parse_shape(shape)?,
        metadata,
    })
}

fn load_file(path: &Path) -> Result<LibraryObject> {
    let context =
        |reason: String| Error::invalid("object model", format!("{}: {reason}", path.display()));
    let size = std::fs::metadata(path)
        .map_err(|e| context(e.to_string()))?
        .len();
    if size > MAX_MODEL_FILE_BYTES {
        return Err(context(format!(
            "{size} bytes, more than the limit of {MAX_MODEL_FILE_BYTES}"
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| context(e.to_string()))?;
    let object = parse_model(&text).map_err(|e| context(e.to_string()))?;
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default();
    if stem != object.id {
        return Err(context(format!(
            "id `{}` differs from the file name `{stem}`",
            object.id
        )));
    }
    Ok(object)
}

fn check_id(id: &str) -> Result<()> {
    let ok = !id.is_empty()
        && id.len() <= MAX_ID_LEN
        && id
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_' || b == b'-');
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            "object id",
            format!("`{id}` must be 1 to {MAX_ID_LEN} characters of a-z, 0-9, _ and -"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOX: &str = r#"{"format": "graspd-object/1", "id": "test_box", "name": "box",
        "shape": {"kind": "box", "half_extents": [0.03, 0.02, 0.05]}, "metadata": {"k": 1}}"#;

    #[test]
    fn a_model_parses_and_is_found_by_id() {
        let object = parse_model(BOX).unwrap();
        assert_eq!(object.shape.kind(), "box");
        assert_eq!(object.metadata["k"], 1);
        let mut library = ObjectLibrary::default();
        library.insert(object.clone()).unwrap();
        assert!(library.insert(object).is_err(), "duplicate id");
        assert_eq!(library.get("test_box").unwrap().name, "box");
        let e = library.get("kettle").unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::NotFound);
        assert!(e.to_string().contains("kettle"), "{e}");
    }

    #[test]
    fn malformed_models_are_errors() {
        assert!(parse_model("{").is_err());
        assert!(parse_model(&BOX.replace("graspd-object/1", "graspd-object/2")).is_err());
        assert!(parse_model(&BOX.replace("test_box", "Test Box")).is_err());
        assert!(parse_model(&BOX.replace("0.03", "-0.03")).is_err());
        assert!(parse_model(&BOX.replace("\"name\"", "\"nmae\"")).is_err());
    }

    #[test]
    fn the_shipped_models_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/objects");
        let library = ObjectLibrary::load_dir(&dir).unwrap();
        assert!(
            library.get("test_box").is_ok(),
            "{:?}",
            library.ids().collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_file_whose_name_is_not_its_id_is_refused() {
        let dir = std::env::temp_dir().join(format!("graspd-library-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("other.json"), BOX).unwrap();
        let e = ObjectLibrary::load_dir(&dir).unwrap_err();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(e.to_string().contains("other"), "{e}");
    }
}
